#include "soil_dem/tool/tool_body.h"

#include <algorithm>
#include <cmath>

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

// Vertex ids of a feature: two for an edge (sorted), one for a vertex, none for the face.
int feature_vertices(const std::array<std::uint32_t, 3>& tri, MeshFeature f, std::uint32_t v[2]) {
  switch (f) {
    case MeshFeature::face: return 0;
    case MeshFeature::edge_ab: v[0] = tri[0]; v[1] = tri[1]; break;
    case MeshFeature::edge_bc: v[0] = tri[1]; v[1] = tri[2]; break;
    case MeshFeature::edge_ca: v[0] = tri[2]; v[1] = tri[0]; break;
    case MeshFeature::vertex_a: v[0] = tri[0]; return 1;
    case MeshFeature::vertex_b: v[0] = tri[1]; return 1;
    case MeshFeature::vertex_c: v[0] = tri[2]; return 1;
    default: return 0;  // not reached: every feature is listed (keeps v[] defined for the compiler)
  }
  if (v[0] > v[1]) std::swap(v[0], v[1]);
  return 2;
}

bool holds(const std::array<std::uint32_t, 3>& tri, std::uint32_t v) {
  return tri[0] == v || tri[1] == v || tri[2] == v;
}

}  // namespace

void ToolBody::sphere_contacts(const Vec3& c, double radius, std::vector<Candidate>& out) const {
  out.clear();
  const double reach = radius + sphero_radius_;
  thread_local std::vector<std::uint32_t> tris;
  triangles_near(c, reach, tris);
  thread_local std::vector<Candidate> raw;
  raw.clear();
  for (std::uint32_t t : tris) {
    const auto& tri = mesh_.triangles[t];
    const ClosestPoint cp = closest_point_on_triangle(c, mesh_.vertices[tri[0]],
                                                      mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]);
    const double d = (c - cp.point).norm();
    if (d < reach) raw.push_back({t, cp.feature, cp.point, d});
  }
  // Faces first, then edges, then vertices, applying the shadowing rules above.
  for (const auto& k : raw)
    if (k.feature == MeshFeature::face) out.push_back(k);
  const std::size_t faces = out.size();
  auto face_holds = [&](std::uint32_t v) {
    for (std::size_t f = 0; f < faces; ++f)
      if (holds(mesh_.triangles[out[f].triangle], v)) return true;
    return false;
  };
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (const auto& k : raw) {
    std::uint32_t v[2];
    if (feature_vertices(mesh_.triangles[k.triangle], k.feature, v) != 2) continue;
    bool shadowed = false;
    for (std::size_t f = 0; f < faces && !shadowed; ++f) {
      const auto& tri = mesh_.triangles[out[f].triangle];
      shadowed = holds(tri, v[0]) && holds(tri, v[1]);
    }
    if (shadowed) continue;
    const std::array<std::uint32_t, 2> e{v[0], v[1]};
    if (std::find(edges.begin(), edges.end(), e) != edges.end()) continue;
    edges.push_back(e);
    out.push_back(k);
  }
  std::vector<std::uint32_t> vertices;
  for (const auto& k : raw) {
    std::uint32_t v[2];
    if (feature_vertices(mesh_.triangles[k.triangle], k.feature, v) != 1) continue;
    if (face_holds(v[0])) continue;
    bool on_edge = false;
    for (const auto& e : edges) on_edge |= e[0] == v[0] || e[1] == v[0];
    if (on_edge) continue;
    if (std::find(vertices.begin(), vertices.end(), v[0]) != vertices.end()) continue;
    vertices.push_back(v[0]);
    out.push_back(k);
  }
}

}  // namespace soil_dem
