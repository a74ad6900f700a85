#include "soil_dem/tool/fill.h"

#include "soil_dem/core/parallel.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace soil_dem::tool {

namespace {

// Signed solid angle of triangle (a, b, c) seen from the origin (Van Oosterom & Strackee 1983).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double det = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(det, den);
}

}  // namespace

CavityTest::CavityTest(const TriangleMesh& mesh_body, const Vec3& plane_point, const Vec3& plane_normal,
                       double plane_tolerance)
    : mesh_(mesh_body), point_(plane_point), normal_(plane_normal.normalized()) {
  if (mesh_body.empty()) throw Error("fill: the tool mesh has no triangles");
  // Directed edges used once with no reverse twin are open (boundary) edges.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const auto& t : mesh_body.triangles)
    for (int k = 0; k < 3; ++k) {
      std::uint32_t a = t[k], b = t[(k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> rim;
  for (const auto& t : mesh_body.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (uses[{std::min(a, b), std::max(a, b)}] != 1) continue;
      const Vec3& va = mesh_body.vertices[a];
      const Vec3& vb = mesh_body.vertices[b];
      if (std::abs(normal_.dot(va - point_)) > plane_tolerance ||
          std::abs(normal_.dot(vb - point_)) > plane_tolerance)
        continue;
      rim.emplace_back(a, b);
    }
  Vec3 apex = Vec3::Zero();
  for (const auto& e : rim) apex += mesh_body.vertices[e.first] + mesh_body.vertices[e.second];
  if (!rim.empty()) apex /= 2.0 * static_cast<double>(rim.size());
  apex -= normal_.dot(apex - point_) * normal_;
  for (const auto& e : rim) cap_.push_back({mesh_body.vertices[e.second], mesh_body.vertices[e.first], apex});
  box_min_ = mesh_body.bbox_min();
  box_max_ = mesh_body.bbox_max();

  // A generic direction leaving the plane: -normal tilted by a few degrees, so that rays are not
  // parallel to the mesh's (axis-aligned) edge lines.
  Vec3 u = normal_.unitOrthogonal(), v = normal_.cross(u);
  ray_ = (-normal_ + 0.0713 * u + 0.0389 * v).normalized();
  e1_ = ray_.unitOrthogonal();
  e2_ = ray_.cross(e1_);
  const std::size_t nt = mesh_.num_triangles();
  std::vector<std::array<double, 4>> boxes(nt);
  double lo1 = 1e300, lo2 = 1e300, hi1 = -1e300, hi2 = -1e300, extent = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    auto& b = boxes[t];
    b = {1e300, 1e300, -1e300, -1e300};
    for (int k = 0; k < 3; ++k) {
      const Vec3& x = mesh_.vertices[mesh_.triangles[t][k]];
      const double a1 = e1_.dot(x), a2 = e2_.dot(x);
      b[0] = std::min(b[0], a1);
      b[1] = std::min(b[1], a2);
      b[2] = std::max(b[2], a1);
      b[3] = std::max(b[3], a2);
    }
    lo1 = std::min(lo1, b[0]);
    lo2 = std::min(lo2, b[1]);
    hi1 = std::max(hi1, b[2]);
    hi2 = std::max(hi2, b[3]);
    extent += std::max(b[2] - b[0], b[3] - b[1]);
  }
  extent /= static_cast<double>(nt);
  const double pad = 1e-6 * std::max(hi1 - lo1, hi2 - lo2) + 1e-12;
  grid_lo1_ = lo1 - pad;
  grid_lo2_ = lo2 - pad;
  cell_ = std::max({extent, (hi1 - lo1) / 256.0, (hi2 - lo2) / 256.0, 1e-9});
  n1_ = std::max(1, static_cast<int>(std::ceil((hi1 - lo1 + 2 * pad) / cell_)));
  n2_ = std::max(1, static_cast<int>(std::ceil((hi2 - lo2 + 2 * pad) / cell_)));
  auto range = [&](double lo, double hi, double origin, int n, int& c0, int& c1) {
    c0 = std::clamp(static_cast<int>((lo - pad - origin) / cell_), 0, n - 1);
    c1 = std::clamp(static_cast<int>((hi + pad - origin) / cell_), 0, n - 1);
  };
  cell_start_.assign(static_cast<std::size_t>(n1_) * n2_ + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> fill;
    if (pass == 1) {
      for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
      cell_tris_.resize(cell_start_.back());
      fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    }
    for (std::size_t t = 0; t < nt; ++t) {
      int a0, a1, b0, b1;
      range(boxes[t][0], boxes[t][2], grid_lo1_, n1_, a0, a1);
      range(boxes[t][1], boxes[t][3], grid_lo2_, n2_, b0, b1);
      for (int j = b0; j <= b1; ++j)
        for (int i = a0; i <= a1; ++i) {
          const std::size_t c = static_cast<std::size_t>(j) * n1_ + i;
          if (pass == 0) ++cell_start_[c + 1];
          else cell_tris_[fill[c]++] = static_cast<std::uint32_t>(t);
        }
    }
  }
}

int CavityTest::parity(const Vec3& p, bool& ambiguous) const {
  ambiguous = false;
  const double p1 = e1_.dot(p), p2 = e2_.dot(p);
  const int i = static_cast<int>(std::floor((p1 - grid_lo1_) / cell_));
  const int j = static_cast<int>(std::floor((p2 - grid_lo2_) / cell_));
  if (i < 0 || j < 0 || i >= n1_ || j >= n2_) return 0;
  const std::size_t c = static_cast<std::size_t>(j) * n1_ + i;
  const double scale = (box_max_ - box_min_).norm();
  const double eps = 1e-9;  // relative to the triangle's projected area (barycentric units)
  int crossings = 0;
  for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
    const auto& tri = mesh_.triangles[cell_tris_[s]];
    const Vec3 &A = mesh_.vertices[tri[0]], &B = mesh_.vertices[tri[1]], &C = mesh_.vertices[tri[2]];
    const double a1 = e1_.dot(A) - p1, a2 = e2_.dot(A) - p2;
    const double b1 = e1_.dot(B) - p1, b2 = e2_.dot(B) - p2;
    const double c1 = e1_.dot(C) - p1, c2 = e2_.dot(C) - p2;
    // Signed areas of the sub-triangles at the projected point.
    const double wa = b1 * c2 - b2 * c1, wb = c1 * a2 - c2 * a1, wc = a1 * b2 - a2 * b1;
    const double area = wa + wb + wc;
    const double tol = eps * std::abs(area) + 1e-15 * scale * scale;
    if ((wa < -tol || wb < -tol || wc < -tol) && (wa > tol || wb > tol || wc > tol)) continue;  // outside
    if (std::abs(area) <= tol) continue;  // edge-on: its neighbours' edges decide
    if (std::abs(wa) <= tol || std::abs(wb) <= tol || std::abs(wc) <= tol) {
      ambiguous = true;  // the ray grazes an edge or a vertex
      return 0;
    }
    // Hit point along the ray.
    const Vec3 q = (wa * A + wb * B + wc * C) / area;
    const double t = ray_.dot(q - p);
    if (std::abs(t) <= 1e-12 * scale) {
      ambiguous = true;  // on the surface
      return 0;
    }
    if (t > 0) ++crossings;
  }
  return crossings & 1;
}

double CavityTest::winding_number(const Vec3& p) const {
  double omega = 0;
  const auto& v = mesh_.vertices;
  for (const auto& t : mesh_.triangles) omega += solid_angle(v[t[0]] - p, v[t[1]] - p, v[t[2]] - p);
  for (const auto& c : cap_) omega += solid_angle(c[0] - p, c[1] - p, c[2] - p);
  return omega / (4.0 * M_PI);
}

bool CavityTest::inside(const Vec3& p) const {
  if ((p.array() < box_min_.array()).any() || (p.array() > box_max_.array()).any()) return false;
  if (normal_.dot(p - point_) >= 0) return false;
  bool ambiguous = false;
  const int odd = parity(p, ambiguous);
  if (!ambiguous) return odd != 0;
  return std::abs(winding_number(p)) > 0.5;
}

FillResult fill_inside(const CavityTest& cavity, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& s) {
  FillResult r;
  const Eigen::Isometry3d T_inv = T_world_body.inverse();
  const long n = static_cast<long>(s.size());
  // Ordered sum: the fill is an output and must be bit-identical run to run.
  const auto sums = ordered_sum<3>(n, omp_get_max_threads(), [&](long i, std::array<double, 3>& acc) {
    if (!s.moving(i)) return;
    if (!cavity.inside(T_inv * Vec3(s.position[i]))) return;
    acc[0] += 1.0;
    acc[1] += s.mass[i];
    acc[2] += 4.0 / 3.0 * M_PI * s.radius[i] * s.radius[i] * s.radius[i];
  });
  const long count = static_cast<long>(sums[0]);
  const double mass = sums[1], volume = sums[2];
  r.count = count;
  r.mass = mass;
  r.solid_volume = volume;
  return r;
}

FillResult fill_inside(const TriangleMesh& mesh_body, const Vec3& strike_plane_point,
                       const Vec3& strike_plane_normal, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& particles) {
  return fill_inside(CavityTest(mesh_body, strike_plane_point, strike_plane_normal), T_world_body,
                     particles);
}

}  // namespace soil_dem::tool
