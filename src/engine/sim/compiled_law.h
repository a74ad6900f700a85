// The contact law compositions scenes use, as one variant the kernels are instantiated for.
// Internal to the engine (src/engine/sim).
#pragma once

#include <variant>

#include "soil_dem/contact/contact_law.h"
#include "soil_dem/contact/pair_params.h"

namespace soil_dem::detail {

// Rolling resistance needs the tangential spring (its stiffness), so there are three
// tangential/rolling variants per normal law: nine dry kernels, three Luding ones, three with
// Luding and the capillary bridge, and three with the bridge alone (no Luding history slot), on
// the per-pair choice of the dry laws: eighteen in all.
using LawVariant = std::variant<
    contact::ContactLaw<contact::LinearNormal, contact::NoTangential, contact::NoRolling>,
    contact::ContactLaw<contact::LinearNormal, contact::CoulombTangential, contact::NoRolling>,
    contact::ContactLaw<contact::LinearNormal, contact::CoulombTangential, contact::SpringRolling>,
    contact::ContactLaw<contact::HertzNormal, contact::NoTangential, contact::NoRolling>,
    contact::ContactLaw<contact::HertzNormal, contact::CoulombTangential, contact::NoRolling>,
    contact::ContactLaw<contact::HertzNormal, contact::CoulombTangential, contact::SpringRolling>,
    contact::ContactLaw<contact::MixedNormal, contact::NoTangential, contact::NoRolling>,
    contact::ContactLaw<contact::MixedNormal, contact::CoulombTangential, contact::NoRolling>,
    contact::ContactLaw<contact::MixedNormal, contact::CoulombTangential, contact::SpringRolling>,
    // Cohesive scenes only (Luding and/or capillary pairs); dry scenes never reach these.
    contact::ContactLaw<contact::CohesiveNormal, contact::NoTangential, contact::NoRolling>,
    contact::ContactLaw<contact::CohesiveNormal, contact::CoulombTangential, contact::NoRolling>,
    contact::ContactLaw<contact::CohesiveNormal, contact::CoulombTangential, contact::SpringRolling>,
    contact::ContactLaw<contact::CohesiveNormal, contact::NoTangential, contact::NoRolling,
                        contact::LinearCapillary>,
    contact::ContactLaw<contact::CohesiveNormal, contact::CoulombTangential, contact::NoRolling,
                        contact::LinearCapillary>,
    contact::ContactLaw<contact::CohesiveNormal, contact::CoulombTangential, contact::SpringRolling,
                        contact::LinearCapillary>,
    contact::ContactLaw<contact::MixedNormal, contact::NoTangential, contact::NoRolling, contact::LinearCapillary>,
    contact::ContactLaw<contact::MixedNormal, contact::CoulombTangential, contact::NoRolling,
                        contact::LinearCapillary>,
    contact::ContactLaw<contact::MixedNormal, contact::CoulombTangential, contact::SpringRolling,
                        contact::LinearCapillary>>;

struct CompiledLaw {
  LawVariant law;
};

// The leanest composition that covers the roles every pair of the table uses.
LawVariant select_law(const PairTable& pairs);

}  // namespace soil_dem::detail
