#include "soil_dem/generate/clump_template.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace soil_dem {

namespace {

struct Moments {
  double v = 0;
  Vec3 first = Vec3::Zero();                          // integral of x
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of x x^T
  void add_box(const Vec3& c, double s) {
    const double vol = s * s * s;
    v += vol;
    first += vol * c;
    Eigen::Matrix3d cc = c * c.transpose();
    cc.diagonal().array() += s * s / 12.0;
    second += vol * cc;
  }
};

void integrate(const std::vector<ClumpSphere>& spheres, const std::vector<int>& candidates,
               const Vec3& lo, double s, int depth, Moments& m) {
  const Vec3 c = lo + Vec3::Constant(0.5 * s);
  std::vector<int> touching;
  touching.reserve(candidates.size());
  for (int k : candidates) {
    const ClumpSphere& sp = spheres[k];
    // Farthest corner inside the sphere: the cell is inside the union.
    const Vec3 far = (c - sp.centre).cwiseAbs() + Vec3::Constant(0.5 * s);
    if (far.squaredNorm() <= sp.radius * sp.radius) {
      m.add_box(c, s);
      return;
    }
    // Nearest point of the cell to the centre.
    const Vec3 near = ((c - sp.centre).cwiseAbs() - Vec3::Constant(0.5 * s)).cwiseMax(0.0);
    if (near.squaredNorm() < sp.radius * sp.radius) touching.push_back(k);
  }
  if (touching.empty()) return;
  if (depth == 0) {
    for (int k : touching)
      if ((c - spheres[k].centre).squaredNorm() < spheres[k].radius * spheres[k].radius) {
        m.add_box(c, s);
        return;
      }
    return;
  }
  const double h = 0.5 * s;
  for (int q = 0; q < 8; ++q) {
    const Vec3 sub = lo + h * Vec3(q & 1, (q >> 1) & 1, (q >> 2) & 1);
    integrate(spheres, touching, sub, h, depth - 1, m);
  }
}

// The same cell test in the x-z plane, for the area of the disks' union.
double integrate_area(const std::vector<ClumpSphere>& disks, const std::vector<int>& candidates, double lo_x,
                      double lo_z, double s, int depth) {
  const double cx = lo_x + 0.5 * s, cz = lo_z + 0.5 * s;
  std::vector<int> touching;
  touching.reserve(candidates.size());
  for (int k : candidates) {
    const ClumpSphere& d = disks[k];
    const double dx = std::abs(cx - d.centre.x()), dz = std::abs(cz - d.centre.z());
    if ((dx + 0.5 * s) * (dx + 0.5 * s) + (dz + 0.5 * s) * (dz + 0.5 * s) <= d.radius * d.radius) return s * s;
    const double nx = std::max(0.0, dx - 0.5 * s), nz = std::max(0.0, dz - 0.5 * s);
    if (nx * nx + nz * nz < d.radius * d.radius) touching.push_back(k);
  }
  if (touching.empty()) return 0.0;
  if (depth == 0) {
    for (int k : touching) {
      const double dx = cx - disks[k].centre.x(), dz = cz - disks[k].centre.z();
      if (dx * dx + dz * dz < disks[k].radius * disks[k].radius) return s * s;
    }
    return 0.0;
  }
  const double h = 0.5 * s;
  double area = 0;
  for (int q = 0; q < 4; ++q) area += integrate_area(disks, touching, lo_x + h * (q & 1), lo_z + h * (q >> 1), h, depth - 1);
  return area;
}

}  // namespace

double union_area_xz(const std::vector<ClumpSphere>& disks, int depth) {
  if (disks.empty()) return 0.0;
  double lo_x = 1e300, lo_z = 1e300, hi_x = -1e300, hi_z = -1e300;
  std::vector<int> all;
  for (std::size_t k = 0; k < disks.size(); ++k) {
    lo_x = std::min(lo_x, disks[k].centre.x() - disks[k].radius);
    lo_z = std::min(lo_z, disks[k].centre.z() - disks[k].radius);
    hi_x = std::max(hi_x, disks[k].centre.x() + disks[k].radius);
    hi_z = std::max(hi_z, disks[k].centre.z() + disks[k].radius);
    all.push_back(static_cast<int>(k));
  }
  return integrate_area(disks, all, lo_x, lo_z, std::max(hi_x - lo_x, hi_z - lo_z), depth);
}

UnionMassProperties union_mass_properties(const std::vector<ClumpSphere>& spheres, int depth) {
  UnionMassProperties out;
  if (spheres.empty()) return out;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const auto& sp : spheres) {
    lo = lo.cwiseMin(sp.centre - Vec3::Constant(sp.radius));
    hi = hi.cwiseMax(sp.centre + Vec3::Constant(sp.radius));
  }
  const double side = (hi - lo).maxCoeff() * (1 + 1e-9);
  std::vector<int> all(spheres.size());
  for (std::size_t k = 0; k < spheres.size(); ++k) all[k] = static_cast<int>(k);
  Moments m;
  integrate(spheres, all, lo, side, depth, m);
  out.volume = m.v;
  out.centroid = m.first / m.v;
  const Eigen::Matrix3d sc = m.second - m.v * out.centroid * out.centroid.transpose();
  out.inertia = sc.trace() * Eigen::Matrix3d::Identity() - sc;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(out.inertia);
  out.principal = eig.eigenvalues();
  out.axes = eig.eigenvectors();
  if (out.axes.determinant() < 0) out.axes.col(2) *= -1.0;
  return out;
}

std::optional<Vec3> template_plane_normal(const std::vector<ClumpSphere>& spheres) {
  if (spheres.empty()) return std::nullopt;
  Vec3 mean = Vec3::Zero();
  for (const auto& sp : spheres) mean += sp.centre;
  mean /= static_cast<double>(spheres.size());
  double extent = 0;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& sp : spheres) {
    const Vec3 d = sp.centre - mean;
    scatter += d * d.transpose();
    extent = std::max(extent, d.norm() + sp.radius);
  }
  const double tol = 1e-9 * extent;
  const auto off_plane = [&](const Vec3& n) {
    double worst = 0;
    for (const auto& sp : spheres) worst = std::max(worst, std::abs(n.dot(sp.centre - mean)));
    return worst;
  };
  if (off_plane(Vec3::UnitY()) <= tol) return Vec3::UnitY();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Vec3 n = eig.eigenvectors().col(0).normalized();  // smallest spread
  if (off_plane(n) <= tol) return n;
  return std::nullopt;
}

std::vector<std::string> builtin_clump_template_names() { return {"equant", "flat"}; }

ClumpTemplate builtin_clump_template(const std::string& name) {
  ClumpTemplate t;
  t.name = name;
  if (name == "equant") {
    // Four unequal spheres at the corners of a squat tetrahedron: a rounded river pebble.
    t.spheres = {{Vec3(-0.22, -0.10, -0.08), 0.28}, {Vec3(0.24, -0.12, -0.06), 0.26},
                 {Vec3(0.00, 0.17, -0.10), 0.25}, {Vec3(0.02, 0.00, 0.13), 0.27}};
  } else if (name == "flat") {
    // Five spheres in one plane, the middle one largest: a flat pebble (thickness/length ~0.4).
    t.spheres = {{Vec3(0.0, 0.0, 0.0), 0.20},   {Vec3(-0.32, 0.05, 0.0), 0.17},
                 {Vec3(0.32, -0.04, 0.0), 0.18}, {Vec3(0.05, 0.22, 0.0), 0.17},
                 {Vec3(-0.04, -0.21, 0.0), 0.16}};
  } else {
    t.spheres.clear();
  }
  return t;
}

}  // namespace soil_dem
