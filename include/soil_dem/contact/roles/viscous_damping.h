// Damping role: the viscous dashpot of the normal spring, c_n = 2 zeta sqrt(m* S_n) with S_n the
// normal role's tangent stiffness (Cundall & Strack 1979 for the linear law; for Hertz the same
// form, which is the Tsuji et al. 1992 delta^1/4 damping, with an exact restitution map), and
// the tangential dashpot c_t = c_n sqrt(k_t / S_n). zeta follows from the restitution the scene
// asks for, by the closed form of the linear spring or the integrated Hertz impact.
#pragma once

#include <cmath>

#include "soil_dem/contact/kernel_types.h"

namespace soil_dem::contact {

// Damping ratio that makes a linear spring-dashpot rebound with restitution e (exact closed form).
double linear_damping_ratio(double restitution);

// Damping ratio for the Hertz law with c = 2 zeta sqrt(m* S), S = 2 E* sqrt(R* delta).
// This damping gives a restitution that depends on zeta only (not on impact speed), but the linear
// formula maps e to the wrong zeta (the project's shared impact-benchmark notes, which are not
// part of this repository, show it). The map is found by integrating the dimensionless impact
// x'' = -max(0, x^1.5 + 2 sqrt(1.5) zeta x^0.25 x') (the force is not allowed to pull) and
// inverting; results are cached per restitution.
double hertz_damping_ratio(double restitution);
// Restitution of that dimensionless impact for a given zeta (exposed for tests).
double hertz_restitution(double damping_ratio);

struct ViscousDamping {
  static constexpr RoleKind kKind = RoleKind::damping;
  static constexpr const char* kName = "ViscousDamping";
  static constexpr int kHistory = 0;

  struct Params {
    double restitution = 1;               // -, asked for
    double damping_ratio = 0;             // -, zeta
    double tangential_damping_scale = 0;  // -, sqrt(k_t / S_n), constant for each law
    // Clamp the total normal force at >= 0 (Hertz): a dry contact cannot pull, and the Hertz
    // restitution map accounts for this. The linear law keeps the classical unclamped dashpot,
    // whose closed forms are its verification reference.
    bool no_tension = false;
  };

  // Every pair gets its parameters (the kernels read them); it uses the role when it dissipates
  // (e < 1), which is what `soil_dem check` shows.
  static bool resolve(const PairInputs& in, Params& p);

  static std::string describe(const Params& p) {
    return std::string(kName) + "(e=" + format_parameter(p.restitution) + ", zeta=" +
           format_parameter(p.damping_ratio) + ")";
  }
  static void bound(const Params&, const SpringQuery&, ContactSprings&) {}  // in SpringQuery

  static SOIL_DEM_INLINE double normal_coefficient(const Params& p, double m_eff, double stiffness) {
    return 2.0 * p.damping_ratio * std::sqrt(m_eff * stiffness);
  }
};

}  // namespace soil_dem::contact
