// Cohesion role: the linear capillary bridge (Obermayr & Dressler n.d., "cohesive soil"), an
// attraction c(delta) that grows linearly as the surfaces approach, from 0 at the rupture gap
// d_r to f_c at contact, and stays f_c while they overlap, so the bridge pulls before the
// contact forms and after it parts:
//   c = f_c                        delta >= 0
//   c = f_c (1 + delta / d_r)      -d_r < delta < 0
//   c = 0                          delta <= -d_r.
// Its potential (dU/d delta = +c, zero beyond d_r) is -f_c (d_r/2 + delta) in contact and
// -f_c (d_r + delta)^2 / (2 d_r) in the gap. Pairs with f_c = 0 get no attraction. It acts at a
// distance (kLongRange), which makes the pair pass evaluate separated pairs up to d_r.
#pragma once

#include "soil_dem/contact/kernel_types.h"

namespace soil_dem::contact {

struct LinearCapillary {
  static constexpr RoleKind kKind = RoleKind::cohesion;
  static constexpr const char* kName = "LinearCapillary";
  static constexpr int kHistory = 0;
  static constexpr bool kLongRange = true;

  struct Params {
    double max_force = 0;  // N, f_c at contact (0: no bridge for this pair)
    double rupture = 0;    // m, d_r, the gap at which the bridge breaks
  };

  static bool resolve(const PairInputs& in, Params& p) {
    const auto& c = in.interaction.cohesion;
    if (c.model != scene::CohesionModel::capillary) return false;
    p.max_force = c.max_force;
    p.rupture = c.rupture_distance;
    return true;
  }
  static std::string describe(const Params& p) {
    return std::string(kName) + "(f_c=" + format_parameter(p.max_force) + " N, d_r=" +
           format_parameter(p.rupture) + " m)";
  }
  // A constant force in contact, and a soft linear one in the gap: no stiffer mode.
  static void bound(const Params&, const SpringQuery&, ContactSprings&) {}

  static SOIL_DEM_INLINE double force(const Params& p, double delta) {
    if (delta >= 0) return p.max_force;
    if (delta <= -p.rupture) return 0.0;
    return p.max_force * (1.0 + delta / p.rupture);
  }
  static SOIL_DEM_INLINE double energy(const Params& p, double delta) {
    if (delta >= 0) return -p.max_force * (0.5 * p.rupture + delta);
    if (delta <= -p.rupture) return 0.0;
    const double s = p.rupture + delta;
    return -p.max_force * s * s / (2.0 * p.rupture);
  }
};

}  // namespace soil_dem::contact
