// Bond role: the parallel bond of the bonded-particle model (Potyondy & Cundall 2004), made at
// preparation time between particles whose surfaces are closer than `gap`, acting beside the
// contact law until it breaks. The bonds themselves, their forces and their time step are in
// contact/bonds.h; this row resolves their parameters and describes them.
#pragma once

#include "soil_dem/contact/kernel_types.h"

namespace soil_dem::contact {

struct ParallelBond {
  static constexpr RoleKind kKind = RoleKind::bond;
  static constexpr const char* kName = "ParallelBond";
  static constexpr int kHistory = 0;  // a bond keeps its state in the bond list, not per contact

  struct Params {
    double gap = -1;                 // m, bonds are made between surfaces closer than this
    double kn = 0;                   // Pa/m, normal stiffness per unit area
    double ks = 0;                   // Pa/m, shear stiffness per unit area
    double radius_multiplier = 1;    // -, bond radius = multiplier * min(r_i, r_j)
    double tensile_strength = 0;     // Pa
    double shear_strength = 0;       // Pa
  };

  static bool resolve(const PairInputs& in, Params& p) {
    const auto& b = in.interaction.bond;
    if (!b) return false;
    p.gap = b->gap;
    p.kn = b->normal_stiffness;
    p.ks = b->shear_stiffness;
    p.radius_multiplier = b->radius_multiplier;
    p.tensile_strength = b->tensile_strength;
    p.shear_strength = b->shear_strength;
    return true;
  }
  static std::string describe(const Params& p) {
    return std::string(kName) + "(gap=" + format_parameter(p.gap) + " m, kn=" + format_parameter(p.kn) +
           " Pa/m, ks=" + format_parameter(p.ks) + " Pa/m, sigma_c=" + format_parameter(p.tensile_strength) +
           " Pa, tau_c=" + format_parameter(p.shear_strength) + " Pa)";
  }
  // Each bond's own eigenproblem bounds the step (bond_critical_step), once the bonds exist.
  static void bound(const Params&, const SpringQuery&, ContactSprings&) {}
};

}  // namespace soil_dem::contact
