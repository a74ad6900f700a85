#include "soil_dem/contact/pair_params.h"

#include "soil_dem/contact/contact_law.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace soil_dem {

double linear_damping_ratio(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

double hertz_restitution(double zeta) {
  // x'' = f(x, v) with x the overlap scaled so that the approach speed is 1. RK4 with a step that
  // is small against the dimensionless contact time (~3.2); the crossing is interpolated.
  const double c = 2.0 * std::sqrt(1.5) * zeta;
  auto accel = [c](double x, double v) {
    const double xp = x > 0 ? x : 0.0;
    const double f = xp * std::sqrt(xp) + c * std::sqrt(std::sqrt(xp)) * v;
    return f > 0 ? -f : 0.0;
  };
  double x = 0, v = 1;
  const double h = 2e-4;
  for (int i = 0; i < 10'000'000; ++i) {
    const double k1x = v, k1v = accel(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (i > 0 && xn <= 0.0) {
      const double s = x / (x - xn);  // linear interpolation to x = 0
      return -(v + s * (vn - v));
    }
    x = xn;
    v = vn;
  }
  return 0.0;
}

double hertz_damping_ratio(double e) {
  if (e >= 1.0) return 0.0;
  // e(zeta) decreases monotonically; bracket then bisect.
  double lo = 0.0, hi = 0.5;
  while (hertz_restitution(hi) > e && hi < 1e3) hi *= 2.0;
  for (int it = 0; it < 60 && hi - lo > 1e-10 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (hertz_restitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

double cached_hertz_ratio(double e) {
  static std::map<double, double> cache;
  auto it = cache.find(e);
  if (it != cache.end()) return it->second;
  const double z = hertz_damping_ratio(e);
  cache.emplace(e, z);
  return z;
}

}  // namespace

PairTable build_pair_table(const scene::SceneConfig& scene) {
  const std::size_t n = scene.materials.size();
  PairTable table(n);
  std::map<std::string, MaterialId> ids;
  for (std::size_t i = 0; i < n; ++i) ids[scene.materials[i].name] = static_cast<MaterialId>(i);
  for (const auto& ic : scene.interactions) {
    const MaterialId a = ids.at(ic.material_a), b = ids.at(ic.material_b);
    const auto& ma = scene.materials[a];
    const auto& mb = scene.materials[b];
    PairParams p;
    p.law = ic.normal;
    p.restitution = ic.restitution;
    p.friction = ic.friction;
    p.rolling_friction = ic.rolling_friction;
    p.rolling_damping = ic.rolling_damping;
    const double ga = ma.youngs_modulus / (2.0 * (1.0 + ma.poisson_ratio));
    const double gb = mb.youngs_modulus / (2.0 * (1.0 + mb.poisson_ratio));
    p.e_star = 1.0 / ((1 - ma.poisson_ratio * ma.poisson_ratio) / ma.youngs_modulus +
                      (1 - mb.poisson_ratio * mb.poisson_ratio) / mb.youngs_modulus);
    p.g_star = 1.0 / ((2 - ma.poisson_ratio) / ga + (2 - mb.poisson_ratio) / gb);
    switch (ic.normal) {
      case scene::NormalLaw::linear:
        p.kn_const = ic.normal_stiffness;
        p.kt_const = ic.tangential_stiffness;
        p.damping_ratio = linear_damping_ratio(ic.restitution);
        p.tangential_damping_scale = std::sqrt(p.kt_const / p.kn_const);
        break;
      case scene::NormalLaw::scaled_linear: {
        // Obermayr & Dressler n.d. (docs/references.md) uses one modulus E for the bulk; for a pair
        // of materials the harmonic mean of the two moduli keeps the law symmetric and reduces to E
        // for one material.
        const double e_pair = 2.0 / (1.0 / ma.youngs_modulus + 1.0 / mb.youngs_modulus);
        p.kn_per_radius = 0.5 * M_PI * e_pair;
        p.kt_per_radius = ic.tangential_stiffness_ratio * p.kn_per_radius;
        p.damping_ratio = linear_damping_ratio(ic.restitution);
        p.tangential_damping_scale = std::sqrt(ic.tangential_stiffness_ratio);
        break;
      }
      case scene::NormalLaw::hertz:
        p.damping_ratio = cached_hertz_ratio(ic.restitution);
        p.no_tension = true;
        p.tangential_damping_scale = std::sqrt(4.0 * p.g_star / p.e_star);  // 8 G* a / 2 E* a
        break;
    }
    p.cohesion = ic.cohesion.model;
    if (ic.cohesion.model == scene::CohesionModel::luding) {
      p.luding_k2_max = ic.cohesion.unloading_stiffness;
      p.luding_kc = ic.cohesion.cohesive_stiffness;
      p.luding_phi_f = ic.cohesion.plastic_overlap_fraction;
    } else if (ic.cohesion.model == scene::CohesionModel::capillary) {
      p.capillary_force = ic.cohesion.max_force;
      p.capillary_rupture = ic.cohesion.rupture_distance;
    }
    if (ic.bond) {
      p.bond_gap = ic.bond->gap;
      p.bond_kn = ic.bond->normal_stiffness;
      p.bond_ks = ic.bond->shear_stiffness;
      p.bond_radius_multiplier = ic.bond->radius_multiplier;
      p.bond_tensile_strength = ic.bond->tensile_strength;
      p.bond_shear_strength = ic.bond->shear_strength;
    }
    table.at(a, b) = p;
    table.at(b, a) = p;
  }
  return table;
}

ContactSprings contact_springs(const PairParams& p, double me, double r_eff, double r_scale, double v) {
  ContactSprings c;
  if (p.law == scene::NormalLaw::hertz) {
    const double delta = std::pow(15.0 * me * v * v / (16.0 * p.e_star * std::sqrt(r_eff)), 0.4);
    c.kn = 2.0 * p.e_star * std::sqrt(r_eff * delta);
    c.kt = 8.0 * p.g_star * std::sqrt(r_eff * delta);
    c.contact_time = 2.94 * delta / v;
  } else {
    c.kn = p.kn_const + p.kn_per_radius * r_scale;
    c.kt = p.kt_const + p.kt_per_radius * r_scale;
    const double z = p.damping_ratio;
    c.contact_time = M_PI / (std::sqrt(c.kn / me) * std::sqrt(std::max(1e-12, 1.0 - z * z)));
  }
  // Luding's unloading branch is the stiffest mode of a cohesive contact.
  if (p.cohesion == scene::CohesionModel::luding) c.kn = std::max(c.kn, p.luding_k2_max);
  return c;
}

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

std::string describe_pair(const PairParams& p) {
  std::string s;
  if (p.cohesion == scene::CohesionModel::luding) {
    s = std::string(contact::LudingNormal::kName) + "(k1=" + num(p.kn_const) + " N/m, k2max=" + num(p.luding_k2_max) +
        " N/m, kc=" + num(p.luding_kc) + " N/m, phi_f=" + num(p.luding_phi_f) + ")";
  } else if (p.law == scene::NormalLaw::hertz) {
    s = std::string(contact::HertzNormal::kName) + "(E*=" + num(p.e_star) + " Pa)";
  } else if (p.kn_per_radius > 0) {
    s = std::string(contact::LinearNormal::kName) + "(kn=" + num(p.kn_per_radius) + " N/m per m of radius)";
  } else {
    s = std::string(contact::LinearNormal::kName) + "(kn=" + num(p.kn_const) + " N/m)";
  }
  if (p.friction > 0) s += std::string(" + ") + contact::CoulombTangential::kName + "(mu=" + num(p.friction) + ")";
  if (p.rolling_friction > 0) s += std::string(" + ") + contact::SpringRolling::kName + "(mu_r=" + num(p.rolling_friction) + ")";
  if (p.cohesion == scene::CohesionModel::capillary)
    s += std::string(" + ") + contact::LinearCapillary::kName + "(f_c=" + num(p.capillary_force) + " N, d_r=" + num(p.capillary_rupture) + " m)";
  if (p.bond_gap >= 0)
    s += " + ParallelBond(gap=" + num(p.bond_gap) + " m, kn=" + num(p.bond_kn) + " Pa/m, ks=" +
         num(p.bond_ks) + " Pa/m, sigma_c=" + num(p.bond_tensile_strength) + " Pa, tau_c=" +
         num(p.bond_shear_strength) + " Pa)";
  return s;
}

}  // namespace soil_dem
