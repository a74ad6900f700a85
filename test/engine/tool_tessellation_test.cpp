// A sphere against tessellated surfaces of a dilated mesh feels one contact per smooth piece of
// surface (docs/tool-contact.md): flat plates meshed as vertex fans and as an irregular
// triangulation give the analytic plane force wherever the sphere sits (on the hub, within a
// contact radius of it, on an edge, inside a face); a sphere sliding over a tessellated cylinder,
// outside (convex folds) or inside (concave folds), at constant depth feels a constant force; a
// box corner and a sharp convex edge still push along the closest-point direction.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/tool/tool_body.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

constexpr double kR = 0.01;    // m, sphere radius
constexpr double kRs = 0.002;  // m, sphero-radius of the tool

// Frictionless Hertz sphere against a steel tool, no gravity, nothing else in the scene.
scene::SceneConfig hertz_scene(Vec3 centre) {
  scene::SceneConfig s;
  s.source = "tool_tessellation_test";
  s.materials.push_back(test_scenes::material("sand", 2600.0, 1e8, 0.3));
  s.materials.push_back(test_scenes::material("steel", 7800.0, 2e11, 0.3));
  for (const char* other : {"sand", "steel"}) s.interactions.push_back(test_scenes::hertz("sand", other, 0.5));
  s.domain.min = {-1, -1, -1};
  s.domain.max = {1, 1, 1};
  s.simulation.gravity = {0, 0, 0};
  s.simulation.time_step.fraction_of_critical = 0.1;
  s.simulation.duration = 1;
  scene::ExplicitParticles ex;
  ex.material = "sand";
  scene::ExplicitSphere sp;
  sp.position = {centre.x(), centre.y(), centre.z()};
  sp.radius = kR;
  ex.spheres.push_back(sp);
  s.particles.push_back(ex);
  return s;
}

ToolDriver still() {
  return [](double) { return ToolState{}; };
}

RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  return o;
}

// The tool force on a sphere at rest at `centre`, evaluated without advancing time (add_tool
// evaluates the forces of the current state), and the number of contacts.
struct Probe {
  Vec3 force = Vec3::Zero();  // N, on the sphere
  std::size_t contacts = 0;
  double e_star = 0;
};
Probe probe(const tool::TriangleMesh& mesh, Vec3 centre, const ToolContactModel& model = {}) {
  Simulation sim(hertz_scene(centre), one_thread());
  ToolBody body("tool", mesh, kRs, 1);
  body.set_contact_model(model);
  sim.add_tool(std::move(body), still());
  Probe p;
  p.force = -sim.tools()[0].force_world;
  p.contacts = sim.tools()[0].contacts.size();
  p.e_star = sim.pairs()(0, 1).get<contact::HertzNormal>().e_star;
  return p;
}

// Hertz against a plane (R* = r): f = 4/3 E* sqrt(r) delta^1.5.
double plane_force(double e_star, double delta) { return 4.0 / 3.0 * e_star * std::sqrt(kR) * std::pow(delta, 1.5); }

// A flat disk of radius L at z = 0 meshed as a fan of n triangles around the hub at the origin;
// `jitter` > 0 moves the rim vertices irregularly (angles and radii), keeping the fan flat.
tool::TriangleMesh fan(int n, double L, double jitter = 0, unsigned seed = 1) {
  tool::TriangleMesh m;
  m.vertices.push_back(Vec3::Zero());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * (k + 0.4 * jitter * u(rng)) / n;
    const double rho = L * (1 + 0.3 * jitter * u(rng));
    m.vertices.push_back(Vec3(rho * std::cos(a), rho * std::sin(a), 0));
  }
  for (int k = 0; k < n; ++k)
    m.triangles.push_back({0u, static_cast<std::uint32_t>(1 + k), static_cast<std::uint32_t>(1 + (k + 1) % n)});
  return m;
}

// The square [-L, L]^2 at z = 0 as a jittered grid whose cells are split along random
// diagonals: vertices of valence 3 to 8, triangles of all shapes.
tool::TriangleMesh irregular_plate(double L, int cells, unsigned seed) {
  tool::TriangleMesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double h = 2 * L / cells;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      const bool inner = i > 0 && j > 0 && i < cells && j < cells;
      const double jx = inner ? 0.35 * h * u(rng) : 0, jy = inner ? 0.35 * h * u(rng) : 0;
      m.vertices.push_back(Vec3(-L + i * h + jx, -L + j * h + jy, 0));
    }
  auto id = [cells](int i, int j) { return static_cast<std::uint32_t>(j * (cells + 1) + i); };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (u(rng) > 0) {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      } else {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      }
    }
  return m;
}

// Points of the plane to put the sphere above: the given vertices, points within one and two
// contact radii a of them in several directions, the middle of edges and faces.
std::vector<Vec3> probe_points(const tool::TriangleMesh& m, const std::vector<std::uint32_t>& vertices, double a) {
  std::vector<Vec3> pts;
  for (std::uint32_t v : vertices) {
    const Vec3 p = m.vertices[v];
    pts.push_back(p);
    // Along each edge leaving the hub (on the edge), and across the faces around it.
    for (const auto& tri : m.triangles)
      for (int k = 0; k < 3; ++k)
        if (tri[k] == v) {
          const Vec3 e = (m.vertices[tri[(k + 1) % 3]] - p).normalized();
          const Vec3 f = (m.vertices[tri[(k + 2) % 3]] - p).normalized();
          for (double s : {0.3 * a, a, 2 * a, 0.006}) {
            pts.push_back(p + s * e);
            pts.push_back(p + s * (e + f).normalized());
          }
        }
    for (double rad : {0.3 * a, a, 2 * a})
      for (int k = 0; k < 7; ++k) {
        const double ang = 0.37 + 2 * M_PI * k / 7;
        pts.push_back(p + rad * Vec3(std::cos(ang), std::sin(ang), 0));
      }
  }
  for (std::size_t t = 0; t < m.triangles.size(); t += std::max<std::size_t>(1, m.triangles.size() / 12)) {
    const auto& tri = m.triangles[t];
    const Vec3 A = m.vertices[tri[0]], B = m.vertices[tri[1]], C = m.vertices[tri[2]];
    pts.push_back((A + B + C) / 3);  // inside a face
    pts.push_back(0.5 * (A + B));    // on an edge
    pts.push_back(0.5 * (B + C));
    pts.push_back(0.3 * B + 0.7 * C);
  }
  return pts;
}

// `interior(p)`: p is farther than the contact reach from the plate's boundary.
template <class Interior>
void expect_plane_force_everywhere(const tool::TriangleMesh& m, const std::vector<std::uint32_t>& hubs,
                                   const char* what, Interior interior) {
  // A small overlap (contact radius a = sqrt(r delta) = 0.45 mm) and a large one (delta = 0.15 r:
  // edges up to 30 degrees off the normal are within reach, beyond the merge angle).
  for (double delta : {2e-5, 0.15 * kR}) {
    const double a = std::sqrt(kR * delta);
    int probed = 0;
    for (const Vec3& p : probe_points(m, hubs, a)) {
      if (!interior(p)) continue;
      ++probed;
      for (double side : {1.0, -1.0}) {  // a dilated plate has two faces
        const Vec3 centre = p + side * (kR + kRs - delta) * Vec3::UnitZ();
        const Probe pr = probe(m, centre);
        const double f = plane_force(pr.e_star, delta);
        ASSERT_EQ(pr.contacts, 1u) << what << ": at " << p.transpose() << " side " << side << " delta " << delta;
        EXPECT_NEAR(pr.force.z(), side * f, 0.005 * f) << what << ": at " << p.transpose() << " delta " << delta;
        EXPECT_LT(pr.force.head<2>().norm(), 0.005 * f) << what << ": at " << p.transpose();
      }
    }
    EXPECT_GT(probed, 30) << what;
  }
}

TEST(ToolTessellation, FlatVertexFansGiveThePlaneForceWithOneContact) {
  // Rim vertices at 0.1 m (0.07 m at least when jittered): the probes stay inside 0.05 m.
  const auto interior = [](const Vec3& p) { return p.head<2>().norm() < 0.05; };
  for (int n : {6, 12, 24, 74}) {
    const tool::TriangleMesh m = fan(n, 0.1);
    const std::string what = "fan of " + std::to_string(n);
    expect_plane_force_everywhere(m, {0u}, what.c_str(), interior);
  }
  expect_plane_force_everywhere(fan(17, 0.1, 1.0, 7), {0u}, "jittered fan of 17", interior);
}

TEST(ToolTessellation, IrregularTriangulationGivesThePlaneForceWithOneContact) {
  const tool::TriangleMesh m = irregular_plate(0.05, 8, 3);
  // The inner vertices (the ones with the most triangles around them) as hubs.
  std::vector<std::uint32_t> hubs;
  for (std::uint32_t v = 0; v < m.vertices.size(); v += 5)
    if (m.vertices[v].head<2>().cwiseAbs().maxCoeff() < 0.04) hubs.push_back(v);
  ASSERT_GE(hubs.size(), 8u);
  expect_plane_force_everywhere(m, hubs, "irregular plate", [](const Vec3& p) {
    return p.head<2>().cwiseAbs().maxCoeff() < 0.05 - 1.2 * (kR + kRs);
  });
}

// A cylinder of radius Rc about the y axis, from y = -H to H, tessellated with facets of
// `facet_deg` degrees (each a quad split into two triangles), vertices on the circle.
tool::TriangleMesh tessellated_cylinder(double Rc, double H, double facet_deg) {
  tool::TriangleMesh m;
  const int n = static_cast<int>(std::lround(360.0 / facet_deg));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    m.vertices.push_back(Vec3(Rc * std::cos(a), -H, Rc * std::sin(a)));
    m.vertices.push_back(Vec3(Rc * std::cos(a), H, Rc * std::sin(a)));
  }
  for (int k = 0; k < n; ++k) {
    const std::uint32_t a0 = 2 * k, a1 = 2 * k + 1, b0 = 2 * ((k + 1) % n), b1 = b0 + 1;
    m.triangles.push_back({a0, b0, b1});
    m.triangles.push_back({a0, b1, a1});
  }
  return m;
}

// Distance in the x-z plane from p to the polygon of the cylinder's cross-section.
double polygon_distance(const std::vector<Vec3>& ring, const Vec3& p) {
  double best = 1e300;
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const Vec3 a = ring[k], b = ring[(k + 1) % ring.size()];
    const Vec3 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - (a + t * ab)).norm());
  }
  return best;
}

// The sphere slides around the cylinder at angle phi with its centre at distance h from the
// tessellated surface (constant overlap delta), outside or inside it; the force magnitude must
// stay at the plane value, within 2 %, through every fold it crosses.
void expect_smooth_around_cylinder(double facet_deg, bool inside) {
  const double Rc = 0.08, H = 0.05, delta = 4e-5;
  const tool::TriangleMesh m = tessellated_cylinder(Rc, H, facet_deg);
  std::vector<Vec3> ring;
  for (std::size_t v = 0; v < m.vertices.size(); v += 2) ring.push_back(Vec3(m.vertices[v].x(), 0, m.vertices[v].z()));
  const double h = kR + kRs - delta;
  double fmin = 1e300, fmax = 0, f_plane = 0;
  // Two facets' worth of path, in steps of a fiftieth of a facet.
  const double step = facet_deg / 50 * M_PI / 180;
  for (int k = 0; k <= 100; ++k) {
    const double phi = 0.3 + k * step;
    const Vec3 dir(std::cos(phi), 0, std::sin(phi));
    // Bisection on the distance from the axis for the point at distance h from the polygon.
    double lo = inside ? 0.0 : Rc, hi = inside ? Rc : Rc + 2 * h;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      const bool too_close = polygon_distance(ring, mid * dir) < h;
      if (inside == too_close) hi = mid;
      else lo = mid;
    }
    const Probe pr = probe(m, 0.5 * (lo + hi) * dir);
    f_plane = plane_force(pr.e_star, delta);
    ASSERT_EQ(pr.contacts, 1u) << facet_deg << " deg, " << (inside ? "inside" : "outside") << ", phi " << phi;
    fmin = std::min(fmin, pr.force.norm());
    fmax = std::max(fmax, pr.force.norm());
  }
  EXPECT_GT(fmin, 0.98 * f_plane) << facet_deg << " deg, " << (inside ? "inside" : "outside");
  EXPECT_LT(fmax, 1.02 * f_plane) << facet_deg << " deg, " << (inside ? "inside" : "outside");
}

TEST(ToolTessellation, SlidingOverATessellatedCylinderFeelsASmoothForce) {
  for (double facet : {5.0, 10.0}) {
    expect_smooth_around_cylinder(facet, false);  // convex folds
    expect_smooth_around_cylinder(facet, true);   // concave folds
  }
}

TEST(ToolTessellation, ConcaveFoldsSharperThanTheMergeAngleGiveOneContactPerFace) {
  // Inside a cylinder of 30-degree facets the folds are sharper than the 20-degree merge angle:
  // at the fold the sphere presses on both faces, each with its own plane force.
  const double Rc = 0.08, delta = 4e-5, h = kR + kRs - delta;
  const tool::TriangleMesh m = tessellated_cylinder(Rc, 0.05, 30);
  // Vertex 0 is at angle 0 (x = Rc); its faces are at +-15 degrees from the fold's bisector.
  const Vec3 centre = (Rc - h / std::cos(15 * M_PI / 180)) * Vec3::UnitX();
  const Probe pr = probe(m, centre);
  ASSERT_EQ(pr.contacts, 2u);
  EXPECT_NEAR(pr.force.norm(), 2 * plane_force(pr.e_star, delta) * std::cos(15 * M_PI / 180),
              1e-6 * pr.force.norm());
  // With a merge angle above the fold the same point is one contact.
  ToolContactModel wide;
  wide.merge_angle = 40 * M_PI / 180;
  EXPECT_EQ(probe(m, centre, wide).contacts, 1u);
}

// A closed box [-L, L]^3, two triangles a face, wound outwards.
tool::TriangleMesh box(double L) {
  tool::TriangleMesh m;
  for (int k = 0; k < 8; ++k) m.vertices.push_back(Vec3(k & 1 ? L : -L, k & 2 ? L : -L, k & 4 ? L : -L));
  const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

TEST(ToolTessellation, BoxCornerAndSharpEdgePushAlongTheClosestPoint) {
  const double L = 0.03, delta = 5e-5, d = kR + kRs - delta;
  const tool::TriangleMesh m = box(L);
  struct Case {
    Vec3 feature_point, dir;
  };
  const Case cases[] = {
      {Vec3(L, L, L), Vec3(1, 1, 1).normalized()},             // the corner, along its diagonal
      {Vec3(L, L, L), Vec3(0.2, 0.9, 0.5).normalized()},       // the corner, off the diagonal
      {Vec3(L, 0.01, L), Vec3(1, 0, 1).normalized()},          // a sharp edge, on its bisector
      {Vec3(L, -0.01, L), Vec3(0.95, 0, 0.3).normalized()},    // the same edge, near one face
      {Vec3(L, 0.0, L - 0.001), Vec3(1, 0, 0)},                // just inside a face near the edge
  };
  for (const Case& c : cases) {
    const Probe pr = probe(m, c.feature_point + d * c.dir);
    ASSERT_EQ(pr.contacts, 1u) << c.dir.transpose();
    EXPECT_GT(pr.force.normalized().dot(c.dir), 1 - 1e-9) << c.dir.transpose();
    EXPECT_NEAR(pr.force.norm(), plane_force(pr.e_star, delta), 1e-9 * pr.force.norm());
  }
}

TEST(ToolTessellation, RoundedCurvatureUsesTheSpheroRadiusAtEdgesAndVertices) {
  const double L = 0.03, delta = 5e-5, d = kR + kRs - delta;
  const tool::TriangleMesh m = box(L);
  ToolContactModel rounded;
  rounded.curvature = ToolContactModel::Curvature::rounded;
  const double r_star = kR * kRs / (kR + kRs);
  // Vertex: sphere against sphere, R* = r rs / (r + rs).
  Probe pr = probe(m, Vec3(L, L, L) + d * Vec3(1, 1, 1).normalized(), rounded);
  EXPECT_NEAR(pr.force.norm(), 4.0 / 3.0 * pr.e_star * std::sqrt(r_star) * std::pow(delta, 1.5), 1e-9 * pr.force.norm());
  // Edge: sphere against cylinder, the geometric mean of R* and r.
  pr = probe(m, Vec3(L, 0.01, L) + d * Vec3(1, 0, 1).normalized(), rounded);
  EXPECT_NEAR(pr.force.norm(), 4.0 / 3.0 * pr.e_star * std::sqrt(std::sqrt(kR * r_star)) * std::pow(delta, 1.5),
              1e-9 * pr.force.norm());
  // A face is flat either way, also over the diagonal between its two triangles, where the
  // closest point lies on an edge (or not) as the rounding falls.
  pr = probe(m, Vec3(L + d, 0.0, 0.0), rounded);
  EXPECT_NEAR(pr.force.norm(), plane_force(pr.e_star, delta), 1e-9 * pr.force.norm());
  // So is the hub of a flat fan, a vertex all of whose edges join coplanar triangles.
  pr = probe(fan(7, 0.03), Vec3(0, 0, d), rounded);
  ASSERT_EQ(pr.contacts, 1u);
  EXPECT_NEAR(pr.force.norm(), plane_force(pr.e_star, delta), 1e-9 * pr.force.norm());
}

}  // namespace
}  // namespace soil_dem
