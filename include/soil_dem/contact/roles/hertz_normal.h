// Normal role: Hertz's force with Mindlin's no-slip tangential stiffness (Johnson 1985; Yang &
// Wang n.d.; docs/references.md): f = 4/3 E* sqrt(R*) delta^1.5, S_n = 2 E* a, k_t = 8 G* a,
// a = sqrt(R* delta).
#pragma once

#include <cmath>

#include "soil_dem/contact/kernel_types.h"

namespace soil_dem::contact {

struct HertzNormal {
  static constexpr RoleKind kKind = RoleKind::normal;
  static constexpr const char* kName = "HertzNormal";
  static constexpr int kHistory = 0;
  static constexpr bool kCohesive = false;

  struct Params {
    double e_star = 0;  // Pa, effective Young's modulus of the pair
    double g_star = 0;  // Pa, effective shear modulus of the pair
  };

  static bool resolve(const PairInputs& in, Params& p) {
    if (in.interaction.normal != scene::NormalLaw::hertz) return false;
    p.e_star = in.e_star();
    p.g_star = in.g_star();
    return true;
  }

  static std::string describe(const Params& p) {
    return std::string(kName) + "(E*=" + format_parameter(p.e_star) + " Pa)";
  }

  // Overlap of a head-on elastic impact at speed v: delta = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
  static double impact_overlap(const Params& p, double m_eff, double r_eff, double v) {
    return std::pow(15.0 * m_eff * v * v / (16.0 * p.e_star * std::sqrt(r_eff)), 0.4);
  }
  // The tangent stiffnesses at that overlap; the impact lasts 2.94 delta / v.
  static void bound(const Params& p, const SpringQuery& q, ContactSprings& s) {
    const double delta = impact_overlap(p, q.m_eff, q.r_eff, q.velocity_scale);
    s.kn = 2.0 * p.e_star * std::sqrt(q.r_eff * delta);
    s.kt = 8.0 * p.g_star * std::sqrt(q.r_eff * delta);
    s.contact_time = 2.94 * delta / q.velocity_scale;
    s.impact_overlap = delta;
    s.speed_dependent = true;
    s.from_modulus = true;
  }

  static SOIL_DEM_INLINE NormalResponse respond(const Params& p, const ContactInput& c) {
    const double a = std::sqrt(c.r_eff * c.overlap);
    const double f = (4.0 / 3.0) * p.e_star * a * c.overlap;
    return {f, 2.0 * p.e_star * a, 8.0 * p.g_star * a, 0.4 * f * c.overlap, 0.0, 0.5};
  }
};

}  // namespace soil_dem::contact
