#include "soil_dem/labtest/bearing_capacity.h"

#include <cmath>
#include <sstream>

#include "soil_dem/core/types.h"

namespace soil_dem::labtest {

double bearing_factor_nq(double phi) {
  const double t = std::tan(M_PI / 4 + phi / 2);
  return std::exp(M_PI * std::tan(phi)) * t * t;
}

double bearing_factor_ngamma(NGammaFormula f, double phi) {
  const double nq = bearing_factor_nq(phi);
  switch (f) {
    case NGammaFormula::meyerhof: return (nq - 1) * std::tan(1.4 * phi);
    case NGammaFormula::hansen: return 1.5 * (nq - 1) * std::tan(phi);
    case NGammaFormula::vesic: return 2 * (nq + 1) * std::tan(phi);
  }
  return 0;
}

double friction_angle_for_ngamma(NGammaFormula f, double n_gamma) {
  double lo = 0, hi = M_PI / 3;
  if (bearing_factor_ngamma(f, hi) <= n_gamma) return hi;
  // Vesic's form is 0 at phi = 0 as the others are, so the root is inside (0, hi).
  for (int k = 0; k < 200 && hi - lo > 1e-12; ++k) {
    const double mid = 0.5 * (lo + hi);
    (bearing_factor_ngamma(f, mid) < n_gamma ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

UltimateLoad ultimate_load(const std::vector<double>& s, const std::vector<double>& q, double peak_drop,
                           double ultimate_settlement, PeakRule rule) {
  UltimateLoad u;
  std::size_t top = 0;
  if (rule == PeakRule::largest)
    for (std::size_t k = 1; k < q.size(); ++k)
      if (q[k] > q[top]) top = k;
  for (std::size_t k = top + 1; k < q.size(); ++k) {
    if (rule == PeakRule::first && q[k] > q[top]) top = k;  // the running maximum
    if (q[k] <= (1 - peak_drop) * q[top]) {
      u.q = q[top];
      u.settlement = s[top];
      u.peak = true;
      u.row = top;
      return u;
    }
  }
  for (std::size_t k = 1; k < s.size(); ++k) {
    if (s[k] < ultimate_settlement) continue;
    const double f = s[k] > s[k - 1] ? (ultimate_settlement - s[k - 1]) / (s[k] - s[k - 1]) : 1.0;
    u.q = q[k - 1] + f * (q[k] - q[k - 1]);
    u.settlement = ultimate_settlement;
    u.row = f < 0.5 ? k - 1 : k;
    return u;
  }
  std::ostringstream m;
  m << "labtest.max_settlement: the load-settlement curve has no peak and ends at s/B = "
    << (s.empty() ? 0.0 : s.back()) << ", before labtest.ultimate_settlement " << ultimate_settlement;
  throw Error(m.str());
}

}  // namespace soil_dem::labtest
