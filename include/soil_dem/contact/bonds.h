// Parallel bonds for cemented soil and rock (Potyondy & Cundall 2004, "A bonded-particle model for
// rock", IJRMMS 41:1329; Obermayr & Dressler n.d., ref. 4; docs/references.md). A bond is a short
// elastic beam of circular cross-section between two particles, acting beside (not instead of)
// their contact law:
//   radius  R = lambda min(r_i, r_j),  A = pi R^2,  I = pi R^4 / 4,  J = pi R^4 / 2
//   normal  F_n = k_n A (d - d_0)          (tension positive; d_0 the centre distance when bonded)
//   shear   dF_s = k_s A dU_s,  twist dM_t = k_s J dtheta_n,  bending dM_b = k_n I dtheta_s
// with the increments taken from the relative motion at the bond centre each step, and the shear
// force and bending moment carried into the current tangent plane with their length kept (as the
// tangential contact spring). The normal force is written in total form: it is the same as the
// incremental one for a straight pull and keeps the stored energy an exact function of d.
// The bond breaks, for good, when the largest tensile stress F_n/A + |M_b| R/I reaches the
// tensile strength or the largest shear stress |F_s|/A + |M_t| R/J reaches the shear strength.
//
// Bonds persist whatever the distance, so they live in their own flat list (not the Verlet list)
// and have their own pass, run only when a scene has bonds.
#pragma once

#include <cmath>
#include <vector>

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/core/types.h"
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem {

struct Bond {
  ParticleIndex i = 0, j = 0;  // i < j
  double radius = 0;           // m, R
  double rest_distance = 0;    // m, d_0
  double kn = 0, ks = 0;       // Pa/m
  double tensile_strength = 0; // Pa
  double shear_strength = 0;   // Pa
  Vec3 shear_force = Vec3::Zero();     // N, on i
  double twist_moment = 0;             // N m, on i about n
  Vec3 bending_moment = Vec3::Zero();  // N m, on i
  // Results of the last pass (for output and tests).
  double normal_force = 0;  // N, tension positive
  Vec3 normal = Vec3::UnitX();

  double area() const { return M_PI * radius * radius; }
  double second_moment() const { return 0.25 * M_PI * radius * radius * radius * radius; }
  double polar_moment() const { return 0.5 * M_PI * radius * radius * radius * radius; }
  double tensile_stress() const {  // Pa, largest, tension positive
    return normal_force / area() + bending_moment.norm() * radius / second_moment();
  }
  double shear_stress() const {  // Pa, largest
    return shear_force.norm() / area() + std::abs(twist_moment) * radius / polar_moment();
  }
  double energy() const;  // J, elastic energy stored in the bond
};

struct BondSet {
  std::vector<Bond> bonds;      // intact bonds, in creation order (sorted by i, then j)
  long created = 0;
  long broken = 0;              // since creation
  double released_energy = 0;   // J, elastic energy the broken bonds held when they broke
  bool empty() const { return bonds.empty(); }
  double energy() const;        // J, stored in the intact bonds
};

// Bonds between every pair whose pair parameters use the ParallelBond role and whose surface
// gap is below its gap, at the current positions. Fixed-fixed pairs are not bonded, nor two
// members of one clump (body_of: the clump of each particle, -1 for free spheres; the body holds
// its members, and such a bond would only add stiffness to the time step).
BondSet create_bonds(const ParticleState& state, const PairTable& pairs, int threads,
                     const std::vector<std::int32_t>* body_of = nullptr);

// Adds the bond forces and moments to state.force / state.torque; with dt > 0 advances the
// incremental parts by the motion of this step and breaks the bonds whose stress reaches a
// strength (they act in this step and are gone from the next). Serial and in list order, so
// deterministic. Returns the number of bonds broken in this call.
// A bond that broke in this pass acts through the second half kick of this step (the kinetic
// energy after the step then matches the energy released) but not through the first half kick of
// the next: its contribution, kept here, is taken off the stored forces after the particle pass.
struct BrokenBondLoad {
  ParticleIndex i, j;
  Vec3 force_i, torque_i, torque_j;
};
long bond_pass(ParticleState& state, BondSet& set, double dt, std::vector<BrokenBondLoad>* broken_loads);

// Stability limit 2/omega_max of the bonded pairs, s; infinity without bonds. omega_max^2 is the
// largest eigenvalue of K v = omega^2 M v over the 12 degrees of freedom of each pair (both
// centres' translations and rotations): the shear spring couples translation and rotation, so no
// single-body estimate is safe (one came out 16 % above the limit for equal spheres, 2-5 times
// below it for radius ratios 2-4). K holds the bond's four springs with the pair's contact springs
// in parallel (normal, and tangential where the pair has friction; contact_springs() at
// velocity_scale), whether or not the pair touches now. The contact's dashpot lowers the limit
// to 2/omega (sqrt(1 + z^2) - z), with z = zeta sqrt(k_n,c / (k_n,c + k_n A)) the damping ratio it
// leaves the stiffer mode. A clump member moves with its body: its 6 x 6 block of M^-1 is the
// body's mobility at the member centre (docs/contact-models.md).
double bond_critical_step(const ParticleState& state, const BondSet& set, const PairTable& pairs,
                          double velocity_scale, const ClumpState* clumps = nullptr);

}  // namespace soil_dem
