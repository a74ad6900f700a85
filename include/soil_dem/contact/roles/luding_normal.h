// Normal role: Luding's hysteretic spring with adhesion (Luding 2008, Granular Matter 10:235,
// section 2; "Excavator buckets" n.d., sec. 3.1 with K_n = k1, B_n = k2_max, B_t = k_c):
//   loading           f = k1 delta                  while delta reaches a new maximum
//   un/reloading      f = k2 (delta - delta0)       delta0 = (1 - k1/k2) delta_max
//   cohesive limit    f = -kc delta                 where k2 (delta - delta0) would fall below it
// with k2 growing with delta_max from k1 to k2_max at the plastic limit overlap
// delta_p = k2_max / (k2_max - k1) phi_f 2 R*, constant beyond. On the cohesive branch
// delta_max shrinks so that the un/reloading line through the current point keeps the slope
// k2(delta_max): the next reversal then follows a line, as in Luding's force-overlap diagram.
// History: delta_max.
// The Coulomb limit is mu (f + kc delta), so a tensile contact still has friction.
#pragma once

#include <algorithm>
#include <cmath>

#include "soil_dem/contact/kernel_types.h"
#include "soil_dem/contact/roles/linear_normal.h"

namespace soil_dem::contact {

struct LudingNormal {
  static constexpr RoleKind kKind = RoleKind::normal;
  static constexpr const char* kName = "LudingNormal";
  static constexpr int kHistory = 1;
  static constexpr bool kCohesive = true;

  struct Params {
    double k1 = 0;      // N/m, loading stiffness (the pair's normal_stiffness)
    double kt = 0;      // N/m, tangential spring (the pair's tangential_stiffness)
    double k2_max = 0;  // N/m, \hat k_2
    double kc = 0;      // N/m, k_c
    double phi_f = 0;   // -, phi_f
  };

  // The scene loader admits Luding's law only with `normal: linear`.
  static bool resolve(const PairInputs& in, Params& p) {
    const auto& ic = in.interaction;
    if (ic.cohesion.model != scene::CohesionModel::luding) return false;
    p.k1 = ic.normal_stiffness;
    p.kt = ic.tangential_stiffness;
    p.k2_max = ic.cohesion.unloading_stiffness;
    p.kc = ic.cohesion.cohesive_stiffness;
    p.phi_f = ic.cohesion.plastic_overlap_fraction;
    return true;
  }

  static std::string describe(const Params& p) {
    return std::string(kName) + "(k1=" + format_parameter(p.k1) + " N/m, k2max=" + format_parameter(p.k2_max) +
           " N/m, kc=" + format_parameter(p.kc) + " N/m, phi_f=" + format_parameter(p.phi_f) + ")";
  }

  // An impact loads along k1; the unloading branch, up to k2_max, is the stiffest mode.
  static void bound(const Params& p, const SpringQuery& q, ContactSprings& s) {
    LinearNormal::springs(p.k1, p.kt, q, s);
    s.kn = std::max(s.kn, p.k2_max);
    s.impact_overlap = q.velocity_scale * std::sqrt(q.m_eff / s.kn);
  }

  static SOIL_DEM_INLINE double k2_of(const Params& p, double delta_max, double delta_p) {
    return delta_max >= delta_p ? p.k2_max : p.k1 + (p.k2_max - p.k1) * delta_max / delta_p;
  }
  static SOIL_DEM_INLINE double plastic_limit(const Params& p, const ContactInput& c) {
    return p.k2_max / (p.k2_max - p.k1) * p.phi_f * 2.0 * c.r_eff;
  }
  // Force and new delta_max for overlap delta and stored delta_max.
  struct State {
    double f, delta_max, k2, stiffness;
  };
  static SOIL_DEM_INLINE State state(const Params& p, const ContactInput& c, double dmax_old) {
    const double k1 = p.k1, kc = p.kc;
    const double d = c.overlap;
    const double dp = plastic_limit(p, c);
    if (d >= dmax_old) return {k1 * d, d, k2_of(p, d, dp), k1};  // virgin loading
    const double k2 = k2_of(p, dmax_old, dp);
    const double f = k2 * (d - (1.0 - k1 / k2) * dmax_old);
    if (f > -kc * d) return {f, dmax_old, k2, k2};
    // Cohesive limit: find delta_max with k2(dm) (d - delta0(dm)) = -kc d, i.e.
    // (k2(dm) + kc) d = (k2(dm) - k1) dm. Beyond delta_p k2 is constant; below, k2 - k1 = a dm
    // and a dm^2 - a d dm - (k1 + kc) d = 0.
    double dm = (p.k2_max + kc) / (p.k2_max - k1) * d;
    if (dm < dp) {
      const double a = (p.k2_max - k1) / dp;
      dm = 0.5 * (d + std::sqrt(d * d + 4.0 * (k1 + kc) * d / a));
    }
    return {-kc * d, dm, k2_of(p, dm, dp), k2};
  }
  static SOIL_DEM_INLINE NormalResponse respond(const Params& p, const ContactInput& c, double* h) {
    const State st = state(p, c, h[0]);
    if (c.dt > 0) h[0] = st.delta_max;
    const double d0 = (1.0 - p.k1 / st.k2) * st.delta_max;
    const double stretch = c.overlap - d0;
    return {st.f, st.stiffness, p.kt, 0.5 * st.k2 * stretch * stretch, p.kc * c.overlap};
  }
  static SOIL_DEM_INLINE NormalResponse respond_const(const Params& p, const ContactInput& c, const double* h) {
    double tmp = h[0];
    ContactInput c0 = c;
    c0.dt = 0;
    return respond(p, c0, &tmp);
  }
  // Plastic work of the step (J, >= 0 up to the step's round-off): the work of the elastic force
  // over the overlap change (trapezoid) minus the change of the stored energy. Every branch is
  // linear in delta, so on an un/reloading line the two cancel and on the loading and cohesive
  // branches it is the energy the plastic history took. A contact that formed in this step
  // started from delta = 0 with nothing stored.
  static SOIL_DEM_INLINE double plastic_work(const Params& p, const ContactInput& c, double dmax_old,
                                             const NormalResponse& now, double approach) {
    if (c.dt <= 0) return 0.0;
    ContactInput c0 = c;
    double dd = approach * c.dt;
    c0.overlap = c.overlap - dd;
    if (c0.overlap < 0) {
      c0.overlap = 0;
      dd = c.overlap;
    }
    const NormalResponse before = respond_const(p, c0, &dmax_old);
    return 0.5 * (before.f_elastic + now.f_elastic) * dd - (now.energy - before.energy);
  }
};

}  // namespace soil_dem::contact
