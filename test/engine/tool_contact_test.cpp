// Sphere against a dilated triangle mesh (spheropolyhedral tool): equivalence with an analytic
// plane, no double counting across shared edges, edge and vertex geometry, history across
// triangles, and the wrench identity.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem {
namespace {

using scene::SceneConfig;

SceneConfig base_scene(double friction, double restitution, bool with_plane, double plane_z) {
  SceneConfig s;
  s.source = "tool_contact_test";
  s.materials.push_back({"sand", 2600.0, 1e7, 0.3});
  s.materials.push_back({"steel", 7800.0, 2e11, 0.3});
  for (const char* other : {"sand", "steel"}) {
    scene::InteractionConfig ic;
    ic.material_a = "sand";
    ic.material_b = other;
    ic.normal = scene::NormalLaw::hertz;
    ic.friction = friction;
    ic.restitution = restitution;
    s.interactions.push_back(ic);
  }
  s.domain.min = {-1, -1, -1};
  s.domain.max = {1, 1, 1};
  s.simulation.gravity = {0, 0, -9.81};
  s.simulation.time_step.fraction_of_critical = 0.05;
  s.simulation.duration = 1;
  if (with_plane) {
    scene::WallConfig w;
    w.name = "plane";
    w.material = "steel";
    w.geometry = scene::PlaneWall{{0, 0, plane_z}, {0, 0, 1}};
    s.walls.push_back(w);
  }
  return s;
}

void add_sphere(SceneConfig& s, Vec3 x, double r, Vec3 v = Vec3::Zero()) {
  scene::ExplicitParticles ex;
  ex.material = "sand";
  scene::ExplicitSphere sp;
  sp.position = {x.x(), x.y(), x.z()};
  sp.radius = r;
  sp.velocity = {v.x(), v.y(), v.z()};
  ex.spheres.push_back(sp);
  s.particles.push_back(ex);
}

// Two coplanar triangles forming the square [-L, L]^2 at z = 0, shared edge along x = y.
tool::TriangleMesh plate(double L) {
  tool::TriangleMesh m;
  m.vertices = {Vec3(-L, -L, 0), Vec3(L, -L, 0), Vec3(L, L, 0), Vec3(-L, L, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

ToolDriver still(Eigen::Isometry3d T = Eigen::Isometry3d::Identity()) {
  return [T](double) {
    ToolState st;
    st.T_world_body = T;
    return st;
  };
}

RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  return o;
}

TEST(ClosestPoint, FeaturesOfATriangle) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  auto cp = closest_point_on_triangle(Vec3(0.2, 0.2, 1), a, b, c);
  EXPECT_EQ(cp.feature, MeshFeature::face);
  EXPECT_NEAR((cp.point - Vec3(0.2, 0.2, 0)).norm(), 0, 1e-15);
  cp = closest_point_on_triangle(Vec3(0.5, -1, 0.3), a, b, c);
  EXPECT_EQ(cp.feature, MeshFeature::edge_ab);
  EXPECT_NEAR((cp.point - Vec3(0.5, 0, 0)).norm(), 0, 1e-15);
  cp = closest_point_on_triangle(Vec3(1, 1, 0), a, b, c);
  EXPECT_EQ(cp.feature, MeshFeature::edge_bc);
  EXPECT_NEAR((cp.point - Vec3(0.5, 0.5, 0)).norm(), 0, 1e-15);
  cp = closest_point_on_triangle(Vec3(-1, -1, 2), a, b, c);
  EXPECT_EQ(cp.feature, MeshFeature::vertex_a);
  cp = closest_point_on_triangle(Vec3(2, -0.5, 0), a, b, c);
  EXPECT_EQ(cp.feature, MeshFeature::vertex_b);
}

TEST(ToolContact, MeshedPlateGivesTheForceOfTheAnalyticPlane) {
  // A sphere dropped on a plate at z = 0 with sphero-radius rs behaves as on a plane at z = rs.
  const double r = 0.005, rs = 0.01;
  SceneConfig a = base_scene(0.5, 0.5, true, rs);
  add_sphere(a, Vec3(0.003, -0.002, rs + r + 0.001), r, Vec3(0.05, 0.02, -0.3));
  SceneConfig b = base_scene(0.5, 0.5, false, 0);
  add_sphere(b, Vec3(0.003, -0.002, rs + r + 0.001), r, Vec3(0.05, 0.02, -0.3));
  // The time step is set by the plane scene's wall pair; use the same dt in both.
  Simulation sa(a, one_thread());
  b.simulation.time_step.fraction_of_critical.reset();
  b.simulation.time_step.dt = sa.dt();
  Simulation sb(b, one_thread());
  sb.add_tool(ToolBody("plate", plate(0.1), rs, 1), still());
  double max_force = 0, max_diff = 0;
  int touching = 0;
  for (int k = 0; k < 4000; ++k) {
    sa.step();
    sb.step();
    const Vec3 fa = sa.walls()[0].force, fb = sb.tools()[0].force_world;
    max_force = std::max(max_force, fa.norm());
    max_diff = std::max(max_diff, (fa - fb).norm());
    touching += sb.tools()[0].contacts.size() == 1 ? 1 : 0;
    ASSERT_LE(sb.tools()[0].contacts.size(), 1u);
  }
  EXPECT_GT(touching, 100);
  EXPECT_GT(max_force, 0.01);
  EXPECT_LT(max_diff, 1e-9 * max_force);
  EXPECT_LT((sa.particles().position[0] - sb.particles().position[0]).norm(), 1e-12);
  EXPECT_LT((sa.particles().angular_velocity[0] - sb.particles().angular_velocity[0]).norm(), 1e-8);
}

TEST(ToolContact, SlidingAcrossASharedEdgeIsContinuousAndKeepsHistory) {
  // The sphere slides (pushed sideways) over the diagonal edge shared by the two triangles.
  const double r = 0.005, rs = 0.01;
  SceneConfig s = base_scene(0.3, 0.5, false, 0);
  // Gravity tilted toward +x -y (tan = 0.5 > mu): the sphere keeps sliding across x = y.
  add_sphere(s, Vec3(-0.001, 0.001, rs + r - 2e-6), r, Vec3(0.02, -0.02, 0));
  s.simulation.gravity = {3.5, -3.5, -9.81};
  Simulation sim(s, one_thread());
  sim.add_tool(ToolBody("plate", plate(0.1), rs, 1), still());
  double prev_fz = -1, max_jump = 0, max_fz = 0;
  double prev_ft = -1, max_ft_jump = 0;
  int crossings = 0, prev_tri = -1, contact_steps = 0;
  for (int k = 0; k < 3000; ++k) {
    sim.step();
    const auto& tool = sim.tools()[0];
    ASSERT_LE(tool.contacts.size(), 1u) << "double contact at step " << k;
    if (tool.contacts.empty()) continue;
    ++contact_steps;
    const Vec3 f = tool.contacts[0].force_world;
    const double ft = std::hypot(f.x(), f.y());
    const int tri = static_cast<int>(tool.contacts[0].triangle);
    if (tool.contacts[0].feature == MeshFeature::face) {
      if (prev_tri >= 0 && tri != prev_tri) ++crossings;
      prev_tri = tri;
    }
    if (prev_fz >= 0 && k > 200) {
      max_jump = std::max(max_jump, std::abs(f.z() - prev_fz));
      max_ft_jump = std::max(max_ft_jump, std::abs(ft - prev_ft));
    }
    prev_fz = f.z();
    prev_ft = ft;
    max_fz = std::max(max_fz, f.z());
  }
  EXPECT_GT(contact_steps, 2900);
  EXPECT_EQ(crossings, 1) << "the sphere should cross the shared edge once";
  // After the landing transient the force changes smoothly: no spike where the triangles meet.
  EXPECT_LT(max_jump, 0.02 * max_fz);
  EXPECT_LT(max_ft_jump, 0.02 * max_fz);
}

TEST(ToolContact, EdgeAndVertexForcesFollowTheClosestPoint) {
  // A single triangle; spheres resting (no gravity) beside an edge and beyond a vertex, with a
  // small overlap. The force points from the closest point to the centre with the Hertz value.
  const double r = 0.005, rs = 0.002;
  tool::TriangleMesh tri;
  tri.vertices = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0)};
  tri.triangles = {{0, 1, 2}};
  const double overlap = 1e-5;
  const double d = r + rs - overlap;
  struct Case {
    Vec3 centre;
    MeshFeature feature;
  };
  const Vec3 edge_dir = Vec3(0.3, -1, 0.4).normalized();     // beside edge ab (y < 0)
  const Vec3 vertex_dir = Vec3(-1, -0.7, 0.5).normalized();  // beyond vertex a
  for (const Case& c : {Case{Vec3(0.05, 0, 0) + d * edge_dir, MeshFeature::edge_ab},
                        Case{d * vertex_dir, MeshFeature::vertex_a}}) {
    SceneConfig s = base_scene(0.0, 1.0, false, 0);
    s.simulation.gravity = {0, 0, 0};
    add_sphere(s, c.centre, r);
    Simulation sim(s, one_thread());
    sim.add_tool(ToolBody("tri", tri, rs, 1), still());
    sim.step();
    const auto& tool = sim.tools()[0];
    ASSERT_EQ(tool.contacts.size(), 1u);
    EXPECT_EQ(tool.contacts[0].feature, c.feature);
    const Vec3 x = sim.particles().position[0];
    const ClosestPoint cp = closest_point_on_triangle(x, tri.vertices[0], tri.vertices[1], tri.vertices[2]);
    const Vec3 dir = (x - cp.point).normalized();
    const Vec3 f = tool.contacts[0].force_world;
    EXPECT_GT(f.normalized().dot(dir), 1 - 1e-12);
    // Hertz against a locally flat body (R* = r): f = 4/3 E* sqrt(r) delta^1.5.
    const auto& p = sim.pairs()(0, 1);
    const double delta = r + rs - (x - cp.point).norm();
    EXPECT_NEAR(f.norm(), 4.0 / 3.0 * p.get<contact::HertzNormal>().e_star * std::sqrt(r) * std::pow(delta, 1.5), 1e-9 * f.norm());
  }
}

TEST(ToolContact, ConcaveCornerGivesOneContactPerWall) {
  // An L-shaped trough: floor z = 0 and wall x = 0 meeting at a concave edge.
  const double r = 0.005, rs = 0.002;
  tool::TriangleMesh m;
  m.vertices = {Vec3(0, -0.1, 0), Vec3(0.1, -0.1, 0), Vec3(0.1, 0.1, 0), Vec3(0, 0.1, 0),
                Vec3(0, -0.1, 0.1), Vec3(0, 0.1, 0.1)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
  SceneConfig s = base_scene(0.0, 1.0, false, 0);
  s.simulation.gravity = {0, 0, 0};
  add_sphere(s, Vec3(r + rs - 1e-5, 0.01, r + rs - 1e-5), r);
  Simulation sim(s, one_thread());
  sim.add_tool(ToolBody("trough", m, rs, 1), still());
  sim.step();
  const auto& tool = sim.tools()[0];
  ASSERT_EQ(tool.contacts.size(), 2u);
  const Vec3 f = tool.contacts[0].force_world + tool.contacts[1].force_world;
  EXPECT_NEAR(f.x(), f.z(), 1e-9 * f.norm());  // symmetric corner: equal push from both walls
  EXPECT_GT(f.x(), 0);
}

TEST(ToolContact, WrenchIsMinusTheSumOfContactForcesAndTheirMoments) {
  const double r = 0.005, rs = 0.01;
  SceneConfig s = base_scene(0.5, 0.5, false, 0);
  for (int k = 0; k < 12; ++k)
    add_sphere(s, Vec3(-0.04 + 0.008 * k, 0.01 * std::sin(k), rs + r + 0.0005 * k), r,
               Vec3(0.01 * k, 0, -0.2));
  Simulation sim(s, one_thread());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Vec3(0.01, -0.02, 0.0));
  // A tool moving and turning slowly, so torques about its (moving) origin are not trivial.
  sim.add_tool(ToolBody("plate", plate(0.1), rs, 1), [T](double t) {
    ToolState st;
    st.T_world_body = T;
    st.T_world_body.translate(Vec3(0.02 * t, 0, 0));
    st.T_world_body.rotate(Eigen::AngleAxisd(0.05 * t, Vec3::UnitZ()));
    st.v_world = Vec3(0.02, 0, 0);
    st.w_world = Vec3(0, 0, 0.05);
    return st;
  });
  int checked = 0;
  for (int k = 0; k < 3000; ++k) {
    sim.step();
    const auto& tool = sim.tools()[0];
    if (tool.contacts.size() < 3) continue;
    Vec3 f = Vec3::Zero(), tq = Vec3::Zero();
    const Vec3 o = tool.state().T_world_body.translation();
    for (const auto& c : tool.contacts) {
      f -= c.force_world;
      tq -= (c.point_world - o).cross(c.force_world);
    }
    EXPECT_LT((f - tool.force_world).norm(), 1e-12 * (1 + f.norm()));
    EXPECT_LT((tq - tool.torque_world).norm(), 1e-12 * (1 + tq.norm()));
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(ToolContact, CupHeldStillCarriesTheWeightOfItsContents) {
  // An open box (cup) meshed from triangles, held still; spheres settle in it with damping.
  const double r = 0.004, rs = 0.002, L = 0.03, H = 0.04;
  tool::TriangleMesh m;
  auto quad = [&m](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
    const std::uint32_t o = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, b, c, d});
    m.triangles.push_back({o, o + 1, o + 2});
    m.triangles.push_back({o, o + 2, o + 3});
  };
  quad(Vec3(-L, -L, 0), Vec3(L, -L, 0), Vec3(L, L, 0), Vec3(-L, L, 0));
  quad(Vec3(-L, -L, 0), Vec3(-L, L, 0), Vec3(-L, L, H), Vec3(-L, -L, H));
  quad(Vec3(L, -L, 0), Vec3(L, -L, H), Vec3(L, L, H), Vec3(L, L, 0));
  quad(Vec3(-L, -L, 0), Vec3(-L, -L, H), Vec3(L, -L, H), Vec3(L, -L, 0));
  quad(Vec3(-L, L, 0), Vec3(L, L, 0), Vec3(L, L, H), Vec3(-L, L, H));
  SceneConfig s = base_scene(0.5, 0.3, false, 0);
  scene::LatticeParticles lat;
  lat.material = "sand";
  lat.radius = r;
  lat.spacing = 2.2 * r;
  lat.jitter = 0.1 * r;
  lat.region.min = {-L + rs + 0.0005, -L + rs + 0.0005, rs + 0.0005};
  lat.region.max = {L - rs - 0.0005, L - rs - 0.0005, H};
  s.particles.push_back(lat);
  s.simulation.global_damping = 0.3;
  Simulation sim(s, one_thread());
  sim.add_tool(ToolBody("cup", m, rs, 1), still());
  sim.run_until(0.4);
  double mass = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    if (sim.particles().active(i)) mass += sim.particles().mass[i];
  EXPECT_EQ(sim.removed_particles(), 0);
  EXPECT_GT(sim.particles().size(), 40u);
  const double weight = mass * 9.81;
  EXPECT_NEAR(sim.tools()[0].force_world.z(), -weight, 0.02 * weight);
  EXPECT_LT(std::hypot(sim.tools()[0].force_world.x(), sim.tools()[0].force_world.y()), 0.02 * weight);
}

}  // namespace
}  // namespace soil_dem
