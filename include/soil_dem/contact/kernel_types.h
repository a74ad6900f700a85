// What every contact role sees and returns: the contact's geometry and kinematics, the force it
// contributes, and the inputs from which a role resolves its parameters at setup and bounds the
// time step. Shared by the role headers (contact/roles/) and their composition (contact_law.h).
#pragma once

#include <cstdio>
#include <string>

#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_config.h"

// The inner loop is a handful of small role functions; they must inline into the loop whatever
// the compiler's size heuristics say.
#if defined(__GNUC__)
#define SOIL_DEM_INLINE inline __attribute__((always_inline))
#else
#define SOIL_DEM_INLINE inline
#endif

namespace soil_dem::contact {

// The part of the contact law a role plays. A pair's law has one normal role, and at most one of
// each other kind.
enum class RoleKind { normal, damping, tangential, rolling, cohesion, bond };

// Geometry and kinematics of one contact, seen from body i; body j is a particle or a wall.
struct ContactInput {
  Vec3 n;             // unit normal from i toward j
  double overlap;     // m, > 0
  double r_eff;       // R* = r_i r_j / (r_i + r_j), or r_i against a wall
  double r_scale;     // radius of the size-scaled linear law, m
  double m_eff;       // m*, kg
  double inertia_eff; // I* of the relative rotation, kg m^2 (rolling damping)
  Vec3 v_rel;         // velocity of i relative to j at the contact point, m/s
  Vec3 w_rel;         // w_i - w_j, rad/s
  // 0.5 (w_i + w_j), rad/s (a wall's w is 0, a tool's its w_world): the pair's mean spin, whose
  // component along n turns the tangent-plane springs with the pair (twist_with_pair).
  Vec3 w_mean = Vec3::Zero();
  double dt;          // s; 0 evaluates the force without advancing the history
};

struct ContactOutput {
  Vec3 force_i = Vec3::Zero();      // N, force on i (j gets the opposite)
  Vec3 tangential = Vec3::Zero();   // N, tangential part of force_i (its torque uses lever arms)
  Vec3 rolling_torque_i = Vec3::Zero();  // N m on i (j gets the opposite)
  double normal_force = 0;          // N, scalar, positive in compression
  bool sliding = false;             // the tangential force is at its Coulomb cap (the one used)
  // Energy terms of this step, filled only when the kernel is asked to observe. They are booked
  // per contact, so the energy balance of Simulation::energies is an independent check.
  double normal_damping_work = 0;      // J taken by the normal dashpot
  double tangential_damping_work = 0;  // J taken by tangential/rolling dashpots while sticking
  // J taken by Coulomb sliding and rolling slip (force times slip), by the rescale of stretched
  // springs when Mindlin's k_t changes with the overlap, and by Luding's plastic branches.
  double friction_work = 0;
};

// What a normal role answers for one contact.
struct NormalResponse {
  double f_elastic;  // N
  double stiffness;  // N/m, tangent stiffness dF/d(delta), sets the dashpot
  double kt;         // N/m, tangential spring stiffness of the same law
  double energy;     // J stored in the normal spring
  double adhesion = 0;  // N, attraction the Coulomb limit adds to f_n (cohesive roles only)
  double kt_exponent = 0;  // p in k_t ~ delta^p (Mindlin: 1/2), for the spring rescale
};

// The scene's description of one material pair, from which each role resolves its parameters.
struct PairInputs {
  const scene::InteractionConfig& interaction;
  const scene::MaterialConfig& a;
  const scene::MaterialConfig& b;

  // Effective moduli of the pair (Johnson, Contact Mechanics, ch. 4 and 7), Pa:
  // 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2 and 1/G* = (2-nu1)/G1 + (2-nu2)/G2.
  double e_star() const {
    return 1.0 / ((1 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                  (1 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  }
  double g_star() const {
    const double ga = a.youngs_modulus / (2.0 * (1.0 + a.poisson_ratio));
    const double gb = b.youngs_modulus / (2.0 * (1.0 + b.poisson_ratio));
    return 1.0 / ((2 - a.poisson_ratio) / ga + (2 - b.poisson_ratio) / gb);
  }
};

// The contact a time-step estimate asks about: the lightest, smallest bodies that can meet, at
// the scene's velocity scale.
struct SpringQuery {
  double m_eff = 0;           // kg
  double r_eff = 0;           // m, R*
  double r_scale = 0;         // m, radius of the size-scaled linear law
  double velocity_scale = 0;  // m/s, impact speed
  double damping_ratio = 0;   // -, the pair's (sets the damped contact's duration)
};

// The springs of that contact as the time-step estimates see them, filled by the roles in the
// registry's order (contact_springs): the normal role's, then what the other roles add.
struct ContactSprings {
  double kn = 0;            // N/m, stiffest normal mode
  double kt = 0;            // N/m, tangential spring
  double contact_time = 0;  // s, duration of the impact
  double impact_overlap = 0;  // m, deepest overlap of the elastic impact
  // rad/s, the tangential mode of a sphere, sqrt(k_t (1/m + R^2/I)) = sqrt(3.5 k_t / m), when a
  // tangential spring acts (0 otherwise); it can be faster than the normal mode.
  double omega_tangential = 0;
  bool tangential = false;      // a tangential spring acts
  bool speed_dependent = false;  // the stiffness depends on the impact speed (Hertz)
  bool from_modulus = false;     // the stiffness comes from E (the Rayleigh time applies)
};

// A parameter as `soil_dem check` prints it (4 significant digits).
inline std::string format_parameter(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace soil_dem::contact
