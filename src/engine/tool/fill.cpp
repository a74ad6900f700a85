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

// Squared Euclidean distance transform along one line (Felzenszwalb & Huttenlocher 2012): d[q] =
// min_p (q - p)^2 + f[p]. v, z: work arrays of n and n + 1 entries.
void edt_line(const double* f, int n, double* d, int* v, double* z) {
  constexpr double kInf = 1e300;
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    // z[0] = -inf keeps k >= 0: the values are finite (at most ~1e30).
    auto meet = [&](int p) { return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p)); };
    double s = meet(v[k]);
    while (s <= z[k]) s = meet(v[--k]);
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

CavityTest::CavityTest(const TriangleMesh& mesh_body, const Vec3& plane_point, const Vec3& plane_normal,
                       double plane_tolerance, double voxel_size)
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

  // Struck capacity. Only the surface components holding the rim bound the cavity: a closed
  // feature (a tooth) would add its own volume to the divergence sum.
  std::vector<std::uint32_t> root(mesh_.vertices.size());
  for (std::uint32_t i = 0; i < root.size(); ++i) root[i] = i;
  auto find = [&](std::uint32_t a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  for (const auto& t : mesh_.triangles)
    for (int k = 1; k < 3; ++k) root[find(t[k])] = find(t[0]);
  std::vector<char> holds_rim(root.size(), 0);
  for (const auto& e : rim) holds_rim[find(e.first)] = 1;
  double six_v = 0;
  for (const auto& t : mesh_.triangles) {
    if (!holds_rim[find(t[0])]) continue;
    const Vec3 &a = mesh_.vertices[t[0]], &b = mesh_.vertices[t[1]], &c = mesh_.vertices[t[2]];
    six_v += (a - point_).dot((b - point_).cross(c - point_));
  }
  for (const auto& c : cap_) six_v += (c[0] - point_).dot((c[1] - point_).cross(c[2] - point_));
  struck_ = std::abs(six_v) / 6.0;

  // Heap: midpoint rule over the opening's bounding rectangle in plane coordinates.
  u_ = normal_.unitOrthogonal();
  v_ = normal_.cross(u_);
  double ulo = 1e300, uhi = -1e300, vlo = 1e300, vhi = -1e300;
  for (const auto& e : rim) {
    const Vec3 a = mesh_.vertices[e.first] - point_, b = mesh_.vertices[e.second] - point_;
    rim2d_.push_back({u_.dot(a), v_.dot(a), u_.dot(b), v_.dot(b)});
    ulo = std::min({ulo, u_.dot(a), u_.dot(b)});
    uhi = std::max({uhi, u_.dot(a), u_.dot(b)});
    vlo = std::min({vlo, v_.dot(a), v_.dot(b)});
    vhi = std::max({vhi, v_.dot(a), v_.dot(b)});
  }
  if (!rim2d_.empty()) {
    const int cells = 512;
    const double step = std::max(uhi - ulo, vhi - vlo) / cells;
    const int nu = std::max(1, static_cast<int>(std::ceil((uhi - ulo) / step)));
    const int nv = std::max(1, static_cast<int>(std::ceil((vhi - vlo) / step)));
    double sum = 0;
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const double a = ulo + (i + 0.5) * step, b = vlo + (j + 0.5) * step;
        if (!in_opening(a, b)) continue;
        const double h = rim_distance(a, b);
        sum += h;
        heap_height_ = std::max(heap_height_, h);
      }
    heap_ = sum * step * step;
  }

  // Voxel grid over R: the mesh's box and the heap envelope's.
  Vec3 lo = box_min_, hi = box_max_;
  for (const auto& e : rim)
    for (const std::uint32_t k : {e.first, e.second}) {
      const Vec3 top = mesh_.vertices[k] + heap_height_ * normal_;
      lo = lo.cwiseMin(top);
      hi = hi.cwiseMax(top);
    }
  auto_voxel_ = !(voxel_size > 0);
  voxel_ = voxel_size > 0 ? voxel_size : (hi - lo).maxCoeff() / 100.0;
  vox_origin_ = lo;
  vox_hi_ = hi;
  for (int a = 0; a < 3; ++a) vox_dims_[a] = std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / voxel_)));
}

void CavityTest::fit_voxels_to_grains(double grain_radius) const {
  if (!auto_voxel_ || !region_.empty() || !(grain_radius / 3.0 > voxel_)) return;
  voxel_ = grain_radius / 3.0;
  for (int a = 0; a < 3; ++a)
    vox_dims_[a] = std::max(1, static_cast<int>(std::ceil((vox_hi_[a] - vox_origin_[a]) / voxel_)));
}

bool CavityTest::in_opening(double a, double b) const {
  bool odd = false;
  for (const auto& e : rim2d_) {
    if ((e[1] > b) == (e[3] > b)) continue;
    const double x = e[0] + (b - e[1]) / (e[3] - e[1]) * (e[2] - e[0]);
    if (x > a) odd = !odd;
  }
  return odd;
}

double CavityTest::rim_distance(double a, double b) const {
  double best = 1e300;
  for (const auto& e : rim2d_) {
    const double ex = e[2] - e[0], ey = e[3] - e[1];
    const double len2 = ex * ex + ey * ey;
    double t = len2 > 0 ? ((a - e[0]) * ex + (b - e[1]) * ey) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double dx = a - e[0] - t * ex, dy = b - e[1] - t * ey;
    best = std::min(best, dx * dx + dy * dy);
  }
  return std::sqrt(best);
}

bool CavityTest::in_heap(const Vec3& p) const {
  const Vec3 d = p - point_;
  const double h = normal_.dot(d);
  if (h < 0 || h > heap_height_) return false;
  const double a = u_.dot(d), b = v_.dot(d);
  return in_opening(a, b) && h <= rim_distance(a, b);
}

void CavityTest::build_region() const {
  const long nx = vox_dims_[0], ny = vox_dims_[1], nz = vox_dims_[2];
  region_.assign(static_cast<std::size_t>(nx * ny * nz), 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (long k = 0; k < nz; ++k)
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        const Vec3 c = vox_origin_ + voxel_ * Vec3(i + 0.5, j + 0.5, k + 0.5);
        region_[static_cast<std::size_t>((k * ny + j) * nx + i)] = (inside(c) || in_heap(c)) ? 1 : 0;
      }
}

// Voxels whose centres lie within r + closing_radius of a centre; lo/hi bound them (hi < 0: none).
std::vector<std::uint8_t> CavityTest::dilate(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                             double closing_radius, long lo[3], long hi[3]) const {
  const long nx = vox_dims_[0], ny = vox_dims_[1], nz = vox_dims_[2];
  auto at = [&](long i, long j, long k) { return static_cast<std::size_t>((k * ny + j) * nx + i); };
  std::vector<std::uint8_t> occ(region_.size(), 0);
  lo[0] = nx, lo[1] = ny, lo[2] = nz;
  hi[0] = hi[1] = hi[2] = -1;
  for (std::size_t s = 0; s < centres.size(); ++s) {
    const double R = radii[s] + closing_radius;
    const Vec3 q = (centres[s] - vox_origin_) / voxel_ - Vec3::Constant(0.5);  // in voxel-centre units
    const double Rv = R / voxel_, R2 = Rv * Rv;
    const long i0 = std::max(0L, static_cast<long>(std::ceil(q.x() - Rv)));
    const long i1 = std::min(nx - 1L, static_cast<long>(std::floor(q.x() + Rv)));
    const long j0 = std::max(0L, static_cast<long>(std::ceil(q.y() - Rv)));
    const long j1 = std::min(ny - 1L, static_cast<long>(std::floor(q.y() + Rv)));
    const long k0 = std::max(0L, static_cast<long>(std::ceil(q.z() - Rv)));
    const long k1 = std::min(nz - 1L, static_cast<long>(std::floor(q.z() + Rv)));
    for (long k = k0; k <= k1; ++k)
      for (long j = j0; j <= j1; ++j) {
        const double dj = j - q.y(), dk = k - q.z();
        const double rest = R2 - dj * dj - dk * dk;
        if (rest < 0) continue;
        const double w = std::sqrt(rest);
        const long a0 = std::max(i0, static_cast<long>(std::ceil(q.x() - w)));
        const long a1 = std::min(i1, static_cast<long>(std::floor(q.x() + w)));
        if (a0 > a1) continue;
        for (long i = a0; i <= a1; ++i) occ[at(i, j, k)] = 1;
        lo[0] = std::min(lo[0], a0), hi[0] = std::max(hi[0], a1);
        lo[1] = std::min(lo[1], j), hi[1] = std::max(hi[1], j);
        lo[2] = std::min(lo[2], k), hi[2] = std::max(hi[2], k);
      }
  }
  return occ;
}

double CavityTest::bulk_volume_by_definition(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                             double closing_radius) const {
  if (centres.empty()) return 0.0;
  if (region_.empty()) build_region();
  const long nx = vox_dims_[0], ny = vox_dims_[1], nz = vox_dims_[2];
  auto at = [&](long i, long j, long k) { return static_cast<std::size_t>((k * ny + j) * nx + i); };
  long lo[3], hi[3];
  const std::vector<std::uint8_t> occ = dilate(centres, radii, closing_radius, lo, hi);
  const double e = closing_radius / voxel_, e2 = e * e;
  const long reach = static_cast<long>(std::floor(e));
  long kept = 0;
  for (long k = 0; k < nz; ++k)
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        if (!region_[at(i, j, k)] || !occ[at(i, j, k)]) continue;
        bool empty_near = false;
        for (long c = -reach; c <= reach && !empty_near; ++c)
          for (long b = -reach; b <= reach && !empty_near; ++b)
            for (long a = -reach; a <= reach && !empty_near; ++a) {
              const long x = i + a, y = j + b, z = k + c;
              if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
              if (double(a * a + b * b + c * c) > e2) continue;
              empty_near = region_[at(x, y, z)] && !occ[at(x, y, z)];
            }
        kept += empty_near ? 0 : 1;
      }
  return static_cast<double>(kept) * voxel_ * voxel_ * voxel_;
}

double CavityTest::bulk_volume(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                               double closing_radius) const {
  if (centres.empty()) return 0.0;
  if (region_.empty()) build_region();
  const long nx = vox_dims_[0], ny = vox_dims_[1], nz = vox_dims_[2];
  auto at = [&](long i, long j, long k) { return static_cast<std::size_t>((k * ny + j) * nx + i); };
  long lo[3], hi[3];
  const std::vector<std::uint8_t> occ = dilate(centres, radii, closing_radius, lo, hi);
  if (hi[0] < 0) return 0.0;
  // Erosion: a marked voxel is kept when no empty voxel of R lies within closing_radius, i.e.
  // when its squared distance (voxel units) to the nearest empty voxel exceeds e^2. Such an empty
  // voxel lies within ceil(e) voxels of the marked ones along every axis, so the distance
  // transform runs on their bounding box grown by that much: inside it the test has the answer
  // of the whole grid's transform (a nearer empty voxel outside the box would be farther than e).
  const double e = closing_radius / voxel_, e2 = e * e;
  const long pad = static_cast<long>(std::ceil(e)) + 1;
  const long dims[3] = {nx, ny, nz};
  long b0[3], len[3];
  for (int a = 0; a < 3; ++a) {
    b0[a] = std::max(0L, lo[a] - pad);
    len[a] = std::min(dims[a] - 1, hi[a] + pad) - b0[a] + 1;
  }
  const long sx = len[0], sy = len[1], sz = len[2];
  auto sub = [&](long i, long j, long k) { return static_cast<std::size_t>((k * sy + j) * sx + i); };
  auto full = [&](long i, long j, long k) { return at(b0[0] + i, b0[1] + j, b0[2] + k); };
  std::vector<double> d(static_cast<std::size_t>(sx * sy * sz));
  for (long k = 0; k < sz; ++k)
    for (long j = 0; j < sy; ++j)
      for (long i = 0; i < sx; ++i) {
        const std::size_t c = full(i, j, k);
        d[sub(i, j, k)] = (region_[c] && !occ[c]) ? 0.0 : 1e30;
      }
  // The lines of a pass are independent, so they run in parallel with the same result at any
  // thread count. A line of one value is left as it is: all 0 (empty voxels) stays 0, and all
  // 1e30 (no empty voxel yet) would become 1e30 + q^2, which rounds back to 1e30.
  const long longest = std::max({sx, sy, sz});
  auto pass = [&](long lines, long n_line, auto index) {
#pragma omp parallel
    {
      std::vector<double> f(longest), out(longest), z(longest + 1);
      std::vector<int> v(longest);
#pragma omp for schedule(static)
      for (long line = 0; line < lines; ++line) {
        bool uniform = true;
        for (long c = 0; c < n_line; ++c) {
          f[c] = d[index(line, c)];
          uniform = uniform && f[c] == f[0];
        }
        if (uniform && (f[0] == 0.0 || f[0] == 1e30)) continue;
        edt_line(f.data(), static_cast<int>(n_line), out.data(), v.data(), z.data());
        for (long c = 0; c < n_line; ++c) d[index(line, c)] = out[c];
      }
    }
  };
  pass(sy * sz, sx, [&](long line, long c) { return sub(c, line % sy, line / sy); });
  pass(sx * sz, sy, [&](long line, long c) { return sub(line % sx, c, line / sx); });
  pass(sx * sy, sz, [&](long line, long c) { return sub(line % sx, line / sx, c); });
  long kept = 0;
  for (long k = 0; k < sz; ++k)
    for (long j = 0; j < sy; ++j)
      for (long i = 0; i < sx; ++i) {
        const std::size_t c = full(i, j, k);
        kept += (region_[c] && occ[c] && d[sub(i, j, k)] > e2) ? 1 : 0;
      }
  return static_cast<double>(kept) * voxel_ * voxel_ * voxel_;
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
  return fill_inside(cavity, T_world_body, s, ClumpGrains{});
}

FillResult fill_inside(const CavityTest& cavity, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& s, const ClumpGrains& grains) {
  FillResult r;
  const Eigen::Isometry3d T_inv = T_world_body.inverse();
  const long n = static_cast<long>(s.size());
  const ClumpState* clumps = grains.clumps && grains.clumps->size() > 0 ? grains.clumps : nullptr;
  if (clumps && (!grains.volume || grains.volume->size() != clumps->size()))
    throw Error("fill_inside: the clump volumes do not match the clumps");
  const auto classify = [&](const Vec3& world) -> std::uint8_t {
    const Vec3 p = T_inv * world;
    return cavity.inside(p) ? 1 : cavity.in_heap(p) ? 2 : 0;
  };
  // 1: centre in the cavity, 2: in the heap envelope. Members take their body's place.
  std::vector<std::uint8_t> where(static_cast<std::size_t>(n), 0);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    if (!s.moving(i) || (clumps && (s.flags[i] & kClumpMember))) continue;
    where[i] = classify(s.position[i]);
  }
  std::vector<std::uint8_t> body_where(clumps ? clumps->size() : 0, 0);
  for (std::size_t b = 0; b < body_where.size(); ++b) {
    body_where[b] = classify(clumps->position[b]);
    for (std::uint32_t k = clumps->member_start[b]; k < clumps->member_start[b + 1]; ++k)
      if (s.moving(clumps->member[k])) where[clumps->member[k]] = body_where[b];
  }
  // Ordered sum: the fill is an output and must be bit-identical run to run.
  const auto sums = ordered_sum<3>(n, omp_get_max_threads(), [&](long i, std::array<double, 3>& acc) {
    if (where[i] != 1 || (clumps && (s.flags[i] & kClumpMember))) return;
    acc[0] += 1.0;
    acc[1] += s.mass[i];
    acc[2] += 4.0 / 3.0 * M_PI * s.radius[i] * s.radius[i] * s.radius[i];
  });
  double count = sums[0], mass = sums[1], volume = sums[2];
  for (std::size_t b = 0; b < body_where.size(); ++b) {
    if (body_where[b] != 1) continue;
    count += 1.0;
    mass += clumps->mass[b];
    volume += (*grains.volume)[b];
  }
  r.count = static_cast<long>(count);
  r.mass = mass;
  r.solid_volume = volume;
  std::vector<Vec3> centres;
  std::vector<double> radii;
  double radius_sum = 0;
  for (long i = 0; i < n; ++i) {
    if (!where[i]) continue;
    centres.push_back(T_inv * Vec3(s.position[i]));
    radii.push_back(s.radius[i]);
    radius_sum += s.radius[i];
  }
  if (!centres.empty()) {
    const double mean_radius = radius_sum / static_cast<double>(centres.size());
    cavity.fit_voxels_to_grains(mean_radius);  // the first grains in the bucket fix the grid
    r.bulk_volume = cavity.bulk_volume(centres, radii, mean_radius);
    if (cavity.struck_capacity() > 0) r.ratio_struck = r.bulk_volume / cavity.struck_capacity();
    if (cavity.heaped_capacity() > 0) r.ratio_heaped = r.bulk_volume / cavity.heaped_capacity();
  }
  return r;
}

FillResult fill_inside(const TriangleMesh& mesh_body, const Vec3& strike_plane_point,
                       const Vec3& strike_plane_normal, const Eigen::Isometry3d& T_world_body,
                       const ParticleState& particles) {
  return fill_inside(CavityTest(mesh_body, strike_plane_point, strike_plane_normal), T_world_body,
                     particles);
}

}  // namespace soil_dem::tool
