#include "soil_dem/tool/tool_body.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace soil_dem {

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Voronoi-region walk of Ericson (2005), sec. 5.1.5.
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, MeshFeature::vertex_a};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, MeshFeature::vertex_b};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {Vec3(a + d1 / (d1 - d3) * ab), MeshFeature::edge_ab};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, MeshFeature::vertex_c};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {Vec3(a + d2 / (d2 - d6) * ac), MeshFeature::edge_ca};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return {Vec3(b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)), MeshFeature::edge_bc};
  const double denom = 1.0 / (va + vb + vc);
  return {Vec3(a + ab * (vb * denom) + ac * (vc * denom)), MeshFeature::face};
}

void SurfaceLoad::reset(std::size_t triangles) {
  normal_impulse.assign(triangles, 0.0);
  tangential_impulse.assign(triangles, 0.0);
  friction_work.assign(triangles, 0.0);
  time_at_limit.assign(triangles, 0.0);
  elapsed = 0;
}

namespace {
std::vector<double> stress_of(const std::vector<double>& impulse, const tool::TriangleMesh& mesh,
                              double elapsed) {
  std::vector<double> out(impulse.size(), 0.0);
  if (!(elapsed > 0)) return out;
  for (std::size_t t = 0; t < impulse.size() && t < mesh.num_triangles(); ++t) {
    const double a = mesh.area(t);
    if (a > 0) out[t] = impulse[t] / (a * elapsed);
  }
  return out;
}
}  // namespace

std::vector<double> SurfaceLoad::normal_stress(const tool::TriangleMesh& mesh) const {
  return stress_of(normal_impulse, mesh, elapsed);
}
std::vector<double> SurfaceLoad::tangential_stress(const tool::TriangleMesh& mesh) const {
  return stress_of(tangential_impulse, mesh, elapsed);
}
std::vector<double> SurfaceLoad::wear_volume(const WearParams& wear) const {
  std::vector<double> out(friction_work.size());
  for (std::size_t t = 0; t < out.size(); ++t) out[t] = wear.coefficient * friction_work[t] / wear.hardness;
  return out;
}

ToolBody::ToolBody(std::string name, tool::TriangleMesh mesh_body, double sphero_radius,
                   MaterialId material)
    : name_(std::move(name)), mesh_(std::move(mesh_body)), sphero_radius_(sphero_radius),
      material_(material) {
  if (mesh_.empty()) throw Error("tool '" + name_ + "': the mesh has no triangles");
  const Vec3 lo = mesh_.bbox_min(), hi = mesh_.bbox_max();
  bound_centre_ = 0.5 * (lo + hi);
  for (const auto& v : mesh_.vertices)
    bound_radius_ = std::max(bound_radius_, (v - bound_centre_).norm());
  bound_radius_ += sphero_radius_;

  const std::size_t nt = mesh_.num_triangles();
  surface_load.reset(nt);
  tri_min_.resize(nt);
  tri_max_.resize(nt);
  double mean_extent = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh_.triangles[t];
    Vec3 mn = mesh_.vertices[tri[0]], mx = mn;
    for (int k = 1; k < 3; ++k) {
      mn = mn.cwiseMin(mesh_.vertices[tri[k]]);
      mx = mx.cwiseMax(mesh_.vertices[tri[k]]);
    }
    tri_min_[t] = mn - Vec3::Constant(sphero_radius_);
    tri_max_[t] = mx + Vec3::Constant(sphero_radius_);
    mean_extent += (tri_max_[t] - tri_min_[t]).maxCoeff();
  }
  mean_extent /= static_cast<double>(nt);
  // Cells about the size of a triangle keep each list short; cap the grid at ~64^3 cells.
  const Vec3 ext = (hi - lo) + Vec3::Constant(2 * sphero_radius_);
  cell_ = std::max({mean_extent, ext.maxCoeff() / 64.0, 1e-9});
  grid_origin_ = lo - Vec3::Constant(sphero_radius_);
  for (int a = 0; a < 3; ++a) dims_[a] = std::max(1, static_cast<int>(std::ceil(ext[a] / cell_)));
  const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  cell_start_.assign(cells + 1, 0);
  auto for_cells = [&](std::size_t t, auto&& fn) {
    std::array<int, 3> c0, c1;
    for (int a = 0; a < 3; ++a) {
      c0[a] = std::clamp(static_cast<int>((tri_min_[t][a] - grid_origin_[a]) / cell_), 0, dims_[a] - 1);
      c1[a] = std::clamp(static_cast<int>((tri_max_[t][a] - grid_origin_[a]) / cell_), 0, dims_[a] - 1);
    }
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x)
          fn((static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x);
  };
  for (std::size_t t = 0; t < nt; ++t) for_cells(t, [&](std::size_t c) { ++cell_start_[c + 1]; });
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_triangles_.resize(cell_start_.back());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t t = 0; t < nt; ++t)
    for_cells(t, [&](std::size_t c) { cell_triangles_[fill[c]++] = static_cast<std::uint32_t>(t); });
  stamp_.assign(nt, 0);
  build_topology();
  set_contact_model(contact_model_);
}

void ToolBody::set_contact_model(const ToolContactModel& m) {
  if (!(m.merge_angle >= 0 && m.merge_angle < 0.5 * M_PI))
    throw Error("tool '" + name_ + "': contact merge_angle " + std::to_string(m.merge_angle) +
                " rad is outside [0, pi/2)");
  contact_model_ = m;
  // Exactly parallel duplicates (a point on the boundary between two Voronoi regions, accepted
  // by both within the tolerance) always merge, even with merge_angle = 0.
  merge_cos_ = std::min(std::cos(m.merge_angle), 1.0 - 1e-9);
}

double ToolBody::effective_radius(MeshFeature f, double r) const {
  if (contact_model_.curvature == ToolContactModel::Curvature::flat || f == MeshFeature::face) return r;
  const double rs = sphero_radius_;
  const double r_star = r * rs / (r + rs);  // sphere against the sphero-radius sphere of a vertex
  switch (f) {
    case MeshFeature::vertex_a:
    case MeshFeature::vertex_b:
    case MeshFeature::vertex_c:
      return r_star;
    default:
      // Sphere against the sphero-radius cylinder of an edge: principal relative radii R* (across)
      // and r (along); Hertz's equivalent radius of the nearly circular patch is their geometric
      // mean (Johnson, Contact Mechanics, 1985, sec. 4.2).
      return std::sqrt(r * r_star);
  }
}

void ToolBody::build_topology() {
  const std::size_t nt = mesh_.num_triangles();
  const std::size_t nv = mesh_.num_vertices();
  face_normal_.assign(nt, Vec3::Zero());
  triangle_edges_.assign(nt, {0, 0, 0});
  // Every triangle edge as (low vertex, high vertex, triangle, local edge), sorted so equal edges
  // sit together: an edge id per run.
  struct EdgeUse {
    std::uint32_t lo, hi, tri, local;
  };
  std::vector<EdgeUse> uses;
  uses.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh_.triangles[t];
    const Vec3 an = mesh_.area_normal(t);
    double longest2 = 0;
    for (int k = 0; k < 3; ++k)
      longest2 = std::max(longest2, (mesh_.vertices[tri[(k + 1) % 3]] - mesh_.vertices[tri[k]]).squaredNorm());
    // A sliver whose area is lost in round-off has no defined normal; its edges and vertices are
    // held by its neighbours.
    if (an.norm() > 1e-12 * longest2) face_normal_[t] = an.normalized();
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(t), k});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return std::tie(x.lo, x.hi, x.tri, x.local) < std::tie(y.lo, y.hi, y.tri, y.local);
  });
  edge_face_start_.assign(1, 0);
  edge_face_dirs_.clear();
  edge_flat_.clear();
  vertex_flat_.assign(nv, 1);
  std::vector<std::uint8_t> vertex_has_edge(nv, 0);
  std::vector<std::vector<Vec3>> vertex_dirs(nv);
  for (std::size_t u = 0; u < uses.size();) {
    std::size_t w = u;
    const std::uint32_t edge = static_cast<std::uint32_t>(edge_face_start_.size() - 1);
    const Vec3 p = mesh_.vertices[uses[u].lo], q = mesh_.vertices[uses[u].hi];
    const Vec3 along = q - p;
    const double len = along.norm();
    int faces = 0;
    bool coplanar = true;
    Vec3 first_normal = Vec3::Zero();
    for (; w < uses.size() && uses[w].lo == uses[u].lo && uses[w].hi == uses[u].hi; ++w) {
      const EdgeUse& e = uses[w];
      triangle_edges_[e.tri][e.local] = edge;
      if (!face_normal_[e.tri].isZero()) {
        if (faces++ == 0) first_normal = face_normal_[e.tri];
        else coplanar = coplanar && face_normal_[e.tri].dot(first_normal) > 1.0 - 1e-12;
      }
      if (face_normal_[e.tri].isZero() || !(len > 0)) continue;
      // In the face's plane, normal to the edge, away from the face: from the opposite vertex's
      // foot on the edge line outwards.
      const Vec3 o = mesh_.vertices[mesh_.triangles[e.tri][(e.local + 2) % 3]];
      const Vec3 e_hat = along / len;
      Vec3 inward = (o - p) - (o - p).dot(e_hat) * e_hat;
      if (inward.norm() > 0) edge_face_dirs_.push_back(-inward.normalized());
    }
    edge_face_start_.push_back(static_cast<std::uint32_t>(edge_face_dirs_.size()));
    const bool flat = faces >= 2 && coplanar;
    edge_flat_.push_back(flat ? 1 : 0);
    for (const std::uint32_t v : {uses[u].lo, uses[u].hi}) {
      vertex_has_edge[v] = 1;
      if (!flat) vertex_flat_[v] = 0;
    }
    if (len > 0) {
      vertex_dirs[uses[u].lo].push_back(along / len);
      vertex_dirs[uses[u].hi].push_back(-along / len);
    }
    u = w;
  }
  for (std::size_t v = 0; v < nv; ++v) vertex_flat_[v] = vertex_flat_[v] && vertex_has_edge[v];
  vertex_edge_start_.assign(1, 0);
  vertex_edge_dirs_.clear();
  for (std::size_t v = 0; v < nv; ++v) {
    vertex_edge_dirs_.insert(vertex_edge_dirs_.end(), vertex_dirs[v].begin(), vertex_dirs[v].end());
    vertex_edge_start_.push_back(static_cast<std::uint32_t>(vertex_edge_dirs_.size()));
  }
}

void ToolBody::triangles_near(const Vec3& p, double r, std::vector<std::uint32_t>& out) const {
  out.clear();
  std::array<int, 3> c0, c1;
  for (int a = 0; a < 3; ++a) {
    const double lo = (p[a] - r - grid_origin_[a]) / cell_, hi = (p[a] + r - grid_origin_[a]) / cell_;
    if (hi < 0 || lo >= dims_[a]) return;
    c0[a] = std::clamp(static_cast<int>(lo), 0, dims_[a] - 1);
    c1[a] = std::clamp(static_cast<int>(hi), 0, dims_[a] - 1);
  }
  if (++stamp_value_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_value_ = 1;
  }
  for (int z = c0[2]; z <= c1[2]; ++z)
    for (int y = c0[1]; y <= c1[1]; ++y)
      for (int x = c0[0]; x <= c1[0]; ++x) {
        const std::size_t c = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
        for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
          const std::uint32_t t = cell_triangles_[s];
          if (stamp_[t] == stamp_value_) continue;
          stamp_[t] = stamp_value_;
          if ((p.array() + r < tri_min_[t].array()).any() || (p.array() - r > tri_max_[t].array()).any())
            continue;
          out.push_back(t);
        }
      }
  std::sort(out.begin(), out.end());  // deterministic order whatever the grid
}

namespace {

// Index 0-2 of the edge (ab, bc, ca) or vertex (a, b, c) a feature names.
int feature_index(MeshFeature f) {
  switch (f) {
    case MeshFeature::edge_ab: case MeshFeature::vertex_a: return 0;
    case MeshFeature::edge_bc: case MeshFeature::vertex_b: return 1;
    case MeshFeature::edge_ca: case MeshFeature::vertex_c: return 2;
    default: return -1;
  }
}

bool is_edge(MeshFeature f) {
  return f == MeshFeature::edge_ab || f == MeshFeature::edge_bc || f == MeshFeature::edge_ca;
}

}  // namespace

void ToolBody::sphere_contacts(const Vec3& c, double radius, std::vector<Candidate>& out) const {
  thread_local std::vector<std::uint32_t> tris;
  triangles_near(c, radius + sphero_radius_, tris);
  sphere_contacts(c, radius, tris.data(), tris.data() + tris.size(), out);
}

void ToolBody::sphere_contacts(const Vec3& c, double radius, const std::uint32_t* near_begin,
                               const std::uint32_t* near_end, std::vector<Candidate>& out) const {
  out.clear();
  const double reach = radius + sphero_radius_;
  // The grid query's own test, so that the triangles kept are exactly the ones it returns.
  thread_local std::vector<std::uint32_t> tris;
  tris.clear();
  for (const std::uint32_t* t = near_begin; t != near_end; ++t)
    if (!((c.array() + reach < tri_min_[*t].array()).any() || (c.array() - reach > tri_max_[*t].array()).any()))
      tris.push_back(*t);
  // Features that pass the Voronoi test, with what identifies them (kind, id) and their normal.
  struct Valid {
    Candidate k;
    int kind;  // 0 face, 1 edge, 2 vertex
    std::uint32_t id;
    Vec3 u;    // unit, from the closest point to the sphere centre
  };
  thread_local std::vector<Valid> valid;
  valid.clear();
  // Directions within this of a region boundary count for both sides; the duplicates this makes
  // are exactly parallel and merge below, so no point between two regions is lost to round-off.
  constexpr double kBoundaryTol = 1e-9;
  for (std::uint32_t t : tris) {
    if (face_normal_[t].isZero()) continue;
    const auto& tri = mesh_.triangles[t];
    const ClosestPoint cp = closest_point_on_triangle(c, mesh_.vertices[tri[0]],
                                                      mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]);
    const double d = (c - cp.point).norm();
    if (!(d < reach)) continue;
    const bool on_core = !(d > 1e-12 * reach);  // centre on the core mesh: no direction to test
    const Vec3 u = on_core ? face_normal_[t] : Vec3((c - cp.point) / d);
    Valid v{{t, cp.feature, cp.point, d}, 0, t, u};
    if (cp.feature != MeshFeature::face) {
      const int local = feature_index(cp.feature);
      const bool edge = is_edge(cp.feature);
      v.kind = edge ? 1 : 2;
      v.id = edge ? triangle_edges_[t][local] : tri[local];
      bool seen = false;
      for (const Valid& w : valid) seen |= w.kind == v.kind && w.id == v.id;
      if (seen) continue;
      bool inside = true;
      if (!on_core && edge) {
        // Outside the prism of every face that holds the edge (between their normals).
        for (std::uint32_t e = edge_face_start_[v.id]; e < edge_face_start_[v.id + 1] && inside; ++e)
          inside = u.dot(edge_face_dirs_[e]) >= -kBoundaryTol;
      } else if (!on_core) {
        // Not beyond the vertex along any of its edges (inside the cone of its face normals).
        for (std::uint32_t e = vertex_edge_start_[v.id]; e < vertex_edge_start_[v.id + 1] && inside; ++e)
          inside = u.dot(vertex_edge_dirs_[e]) <= kBoundaryTol;
      }
      if (!inside) continue;
      if (edge ? edge_flat_[v.id] : vertex_flat_[v.id]) v.k.feature = MeshFeature::face;
    }
    valid.push_back(v);
  }
  // One contact per smooth piece: single-linkage groups of near-parallel normals, each
  // represented by its deepest member (the nearest point of that piece of surface).
  const std::size_t n = valid.size();
  thread_local std::vector<std::size_t> group;
  group.resize(n);
  for (std::size_t a = 0; a < n; ++a) group[a] = a;
  auto root = [&](std::size_t a) {
    while (group[a] != a) a = group[a] = group[group[a]];
    return a;
  };
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      if (valid[a].u.dot(valid[b].u) >= merge_cos_) {
        const std::size_t ra = root(a), rb = root(b);
        if (ra != rb) group[std::max(ra, rb)] = std::min(ra, rb);
      }
  thread_local std::vector<std::size_t> deepest;
  deepest.assign(n, n);
  // Members as deep as each other to round-off are one point of the surface: a face holds it if
  // any member is a face, so a point on the edge between two coplanar triangles is a flat contact
  // (the rounded curvature would otherwise follow whichever distance the rounding made smaller).
  const double tie = 1e-12 * reach;
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t g = root(a);
    if (deepest[g] == n) {
      deepest[g] = a;
      continue;
    }
    const double da = valid[a].k.distance, db = valid[deepest[g]].k.distance;
    if (da < db - tie || (da <= db + tie && valid[a].kind < valid[deepest[g]].kind)) deepest[g] = a;
  }
  for (std::size_t a = 0; a < n; ++a)
    if (deepest[a] < n) out.push_back(valid[deepest[a]].k);
}

}  // namespace soil_dem
