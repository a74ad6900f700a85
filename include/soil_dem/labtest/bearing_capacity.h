// Terzaghi's bearing capacity of a strip footing on the surface of a cohesionless soil,
// q_u = 0.5 gamma B N_gamma (no surcharge, no cohesion), with N_gamma from one of the common
// closed forms (docs/lab-tests.md gives the sources), and the ultimate load of a measured curve.
#pragma once

#include <vector>

#include "soil_dem/labtest/footing_config.h"

namespace soil_dem::labtest {

// N_q = e^(pi tan phi) tan^2(pi/4 + phi/2) (Prandtl 1921, Reissner 1924), phi in rad.
double bearing_factor_nq(double phi);
// N_gamma(phi), phi in rad, [0, pi/2).
double bearing_factor_ngamma(NGammaFormula f, double phi);
// The friction angle (rad) whose N_gamma is `n_gamma` (> 0): the formulas are monotone in phi,
// so bisection on (0, 60 deg]; 60 deg where even that gives less.
double friction_angle_for_ngamma(NGammaFormula f, double n_gamma);

// The ultimate load of a load-settlement curve (settlement as s / B, rising). With PeakRule::first,
// the first peak: the running maximum at the first row where q falls at least peak_drop below it
// (the general shear failure Terzaghi's q_u describes; a granular bed then slips, and what it
// carries after, with the footing embedded, is no longer the surface footing's capacity). With
// PeakRule::largest, the largest q that q later falls peak_drop below. No such fall: q at
// ultimate_settlement, linearly interpolated (no peak: local or punching shear).
struct UltimateLoad {
  double q = 0;            // Pa
  double settlement = 0;   // -, s / B
  bool peak = false;
  std::size_t row = 0;     // the row nearest to it
};
// Throws Error (naming labtest.max_settlement) when the curve stops before ultimate_settlement
// without a peak.
UltimateLoad ultimate_load(const std::vector<double>& settlement, const std::vector<double>& q,
                           double peak_drop, double ultimate_settlement, PeakRule rule = PeakRule::largest);

}  // namespace soil_dem::labtest
