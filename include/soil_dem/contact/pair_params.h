// Contact parameters resolved per material pair at setup, so the inner loop only reads numbers.
#pragma once

#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_config.h"

namespace soil_dem {

struct PairParams {
  scene::NormalLaw law = scene::NormalLaw::hertz;
  // Linear family: k = k_const + k_per_radius * r_c (one of the two is zero), so the plain and the
  // size-scaled law (Obermayr & Dressler n.d., eq. 1: k_n = pi/2 E r; docs/references.md) share one
  // kernel.
  double kn_const = 0, kn_per_radius = 0;
  double kt_const = 0, kt_per_radius = 0;
  // Hertz-Mindlin: effective moduli of the pair (Johnson, Contact Mechanics, ch. 4 and 7).
  double e_star = 0;  // Pa, 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
  double g_star = 0;  // Pa, 1/G* = (2-nu1)/G1 + (2-nu2)/G2
  // Damping ratio zeta: c = 2 zeta sqrt(m* S) with S the tangent stiffness of the spring.
  double damping_ratio = 0;
  double tangential_damping_scale = 0;  // sqrt(k_t / S_n), constant for each law
  double restitution = 1;
  bool no_tension = false;      // clamp the total normal force at >= 0 (Hertz)
  double friction = 0;          // mu
  double rolling_friction = 0;  // mu_r
  double rolling_damping = 0;   // fraction of critical rolling damping
  // Cohesion (docs/contact-models.md). Read only by the kernels of scenes that enable it.
  scene::CohesionModel cohesion = scene::CohesionModel::none;
  double luding_k2_max = 0;      // N/m, \hat k_2 (k1 is kn_const)
  double luding_kc = 0;          // N/m, k_c
  double luding_phi_f = 0;       // -, phi_f
  double capillary_force = 0;    // N, f_c at contact (0: no capillary bridge for this pair)
  double capillary_rupture = 0;  // m, gap at which the bridge breaks
  // Parallel bond (Potyondy & Cundall 2004); bonds exist only where bond_gap >= 0.
  double bond_gap = -1;          // m, bonds are made between surfaces closer than this
  double bond_kn = 0;            // Pa/m, normal stiffness per unit area
  double bond_ks = 0;            // Pa/m, shear stiffness per unit area
  double bond_radius_multiplier = 1;  // -, bond radius = multiplier * min(r_i, r_j)
  double bond_tensile_strength = 0;   // Pa
  double bond_shear_strength = 0;     // Pa
};

// Symmetric table over material ids; walls use material ids like particles do.
class PairTable {
 public:
  PairTable() = default;
  PairTable(std::size_t materials) : n_(materials), params_(materials * materials) {}
  const PairParams& operator()(MaterialId a, MaterialId b) const { return params_[a * n_ + b]; }
  PairParams& at(MaterialId a, MaterialId b) { return params_[a * n_ + b]; }
  std::size_t materials() const { return n_; }
  const std::vector<PairParams>& all() const { return params_; }

 private:
  std::size_t n_ = 0;
  std::vector<PairParams> params_;
};

// Damping ratio that makes a linear spring-dashpot rebound with restitution e (exact closed form).
double linear_damping_ratio(double restitution);

// Damping ratio for the Hertz law with c = 2 zeta sqrt(m* S_n), S_n = 2 E* sqrt(R* delta).
// This damping gives a restitution that depends on zeta only (not on impact speed), but the linear
// formula maps e to the wrong zeta (the project's shared impact-benchmark notes, which are not
// part of this repository, show it). The map is found by integrating the dimensionless impact
// x'' = -max(0, x^1.5 + 2 sqrt(1.5) zeta x^0.25 x') (the force is not allowed to pull) and
// inverting.
double hertz_damping_ratio(double restitution);
// Restitution of that dimensionless impact for a given zeta (exposed for tests).
double hertz_restitution(double damping_ratio);

PairTable build_pair_table(const scene::SceneConfig& scene);

// Contact springs as the time-step estimates see them, N/m: the linear law's at r_scale; Hertz's
// at the overlap of a head-on impact at velocity_scale with effective mass m_eff (the tangent
// stiffnesses 2 E* a and 8 G* a); Luding's unloading branch when it is stiffer. contact_time is
// the duration of that impact (half a period of the damped linear spring, 2.94 delta/v for Hertz).
struct ContactSprings {
  double kn = 0, kt = 0, contact_time = 0;
};
ContactSprings contact_springs(const PairParams& p, double m_eff, double r_eff, double r_scale,
                               double velocity_scale);

// The contact law a pair actually uses, as a composition of roles with their parameters, e.g.
// "HertzNormal + CoulombTangential(mu=0.5)" (soil_dem check).
std::string describe_pair(const PairParams& p);

}  // namespace soil_dem
