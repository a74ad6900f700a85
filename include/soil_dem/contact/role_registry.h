// The contact roles, registered once. Every role model (contact/roles/*.h) is a struct that
// owns, in one header:
//   kKind, kName, kHistory   what it plays, its name in `soil_dem check` and the kernel's name,
//                            and how many history doubles it keeps per contact;
//   Params                   its parameters, resolved once per material pair at setup;
//   resolve(in, params)      fills Params from the scene's pair (contact::PairInputs); false when
//                            the pair does not use the role;
//   describe(params)         its part of the pair's line in `soil_dem check`;
//   bound(params, q, s)      its part of the springs the critical time step sees;
//   the kernel functions of its kind (respond, apply, force/energy), on its own Params.
// PairParams holds one Params per registered role, and which roles a pair uses; build_pair_table,
// describe_pair, contact_springs and the choice of the compiled law (src/engine/sim/compiled_law.h)
// walk this list, so a new sub-model is its header, its row below and its docs (plus, for a
// kernel role, the compositions scenes use in compiled_law.h).
#pragma once

#include <cstddef>
#include <tuple>
#include <type_traits>
#include <vector>

#include "soil_dem/contact/roles/coulomb_tangential.h"
#include "soil_dem/contact/roles/hertz_normal.h"
#include "soil_dem/contact/roles/linear_capillary.h"
#include "soil_dem/contact/roles/linear_normal.h"
#include "soil_dem/contact/roles/luding_normal.h"
#include "soil_dem/contact/roles/parallel_bond.h"
#include "soil_dem/contact/roles/spring_rolling.h"
#include "soil_dem/contact/roles/viscous_damping.h"

namespace soil_dem::contact {

template <class Role>
struct RoleTag {
  using type = Role;
};

template <class... Roles>
struct RoleList {
  static constexpr std::size_t size = sizeof...(Roles);
  using ParamsTuple = std::tuple<typename Roles::Params...>;

  template <class Role>
  static constexpr bool contains = (std::is_same_v<Role, Roles> || ...);

  template <class Role>
  static constexpr std::size_t index_of() {
    static_assert(contains<Role>, "not a registered contact role");
    std::size_t i = 0, found = 0;
    ((std::is_same_v<Role, Roles> ? (found = i, ++i) : ++i), ...);
    return found;
  }

  // Calls f(RoleTag<Role>{}) for each role, in the order of the list.
  template <class F>
  static void for_each(F&& f) {
    (f(RoleTag<Roles>{}), ...);
  }
};

// The order is the order of `soil_dem check`'s description and of the time-step bound: the normal
// roles first (a pair uses exactly one), whose springs the others read.
using Registry = RoleList<LinearNormal, HertzNormal, LudingNormal, ViscousDamping, CoulombTangential,
                          SpringRolling, LinearCapillary, ParallelBond>;

// One registry row, for listings and checks.
struct RoleRow {
  RoleKind kind;
  const char* name;
  int history;  // doubles per contact
};
std::vector<RoleRow> role_rows();

const char* role_kind_name(RoleKind kind);

}  // namespace soil_dem::contact
