// Contact parameters resolved per material pair at setup, so the inner loop only reads numbers.
// Each role owns its parameters (contact/roles/*.h); a pair holds one set per registered role
// and the set of roles it uses (contact/role_registry.h).
#pragma once

#include <bitset>
#include <string>
#include <vector>

#include "soil_dem/contact/role_registry.h"
#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_config.h"

namespace soil_dem {

struct PairParams {
  // Which normal law, and whether Luding's replaces it: the per-pair choices of the compositions
  // that mix laws across pairs (MixedNormal, CohesiveNormal in contact/contact_law.h).
  scene::NormalLaw law = scene::NormalLaw::hertz;
  scene::CohesionModel cohesion = scene::CohesionModel::none;

  template <class Role>
  const typename Role::Params& get() const {
    return std::get<typename Role::Params>(params_);
  }
  template <class Role>
  typename Role::Params& get() {
    return std::get<typename Role::Params>(params_);
  }
  // Whether the pair uses the role (set by build_pair_table from each role's resolve).
  template <class Role>
  bool uses() const {
    return uses_[contact::Registry::index_of<Role>()];
  }
  template <class Role>
  void set_uses(bool on) {
    uses_[contact::Registry::index_of<Role>()] = on;
  }

 private:
  contact::Registry::ParamsTuple params_;
  std::bitset<contact::Registry::size> uses_;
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

  // Whether any pair uses the role.
  template <class Role>
  bool any_uses() const {
    for (const PairParams& p : params_)
      if (p.uses<Role>()) return true;
    return false;
  }

 private:
  std::size_t n_ = 0;
  std::vector<PairParams> params_;
};

using contact::hertz_damping_ratio;
using contact::hertz_restitution;
using contact::linear_damping_ratio;

// Every role resolves its parameters from each interaction of the scene.
PairTable build_pair_table(const scene::SceneConfig& scene);

// The springs of a contact of this pair as the time-step estimates see them (contact::ContactSprings:
// the linear law's at r_scale; Hertz's at the overlap of a head-on impact at velocity_scale with
// effective mass m_eff; Luding's unloading branch when it is stiffer), from each used role's bound.
contact::ContactSprings contact_springs(const PairParams& p, double m_eff, double r_eff, double r_scale,
                                        double velocity_scale);
using contact::ContactSprings;

// Tangent stiffness dF/d(delta) of the pair's normal spring at an overlap, N/m (Luding's on its
// loading branch, k1): what a wall servo sees of one contact.
double normal_stiffness(const PairParams& p, double r_eff, double r_scale, double overlap);

// The contact law a pair actually uses, as its roles with their parameters, e.g.
// "HertzNormal(E*=5.5e+06 Pa) + ViscousDamping(e=0.5, zeta=0.22) + CoulombTangential(mu=0.5)"
// (soil_dem check).
std::string describe_pair(const PairParams& p);

}  // namespace soil_dem
