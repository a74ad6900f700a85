#include "soil_dem/labtest/oedometer_fit.h"

#include <cmath>
#include <sstream>

#include "soil_dem/core/types.h"

namespace soil_dem::labtest {

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// Least-squares slope of y(x) over the rows `idx`.
double slope(const OedometerCurve& c, const std::vector<std::size_t>& idx) {
  double mx = 0, my = 0;
  for (std::size_t i : idx) {
    mx += c.strain[i];
    my += c.axial[i];
  }
  mx /= static_cast<double>(idx.size());
  my /= static_cast<double>(idx.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i : idx) {
    sxy += (c.strain[i] - mx) * (c.axial[i] - my);
    sxx += (c.strain[i] - mx) * (c.strain[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0;
}

}  // namespace

OedometerProperties fit_oedometer(const OedometerCurve& c, const OedometerConfig& cfg) {
  const std::size_t n = c.strain.size();
  if (c.axial.size() != n || c.lateral.size() != n) throw Error("oedometer curve: columns of unequal length");
  if (c.peak < 2 || c.peak + 1 >= n)
    throw Error("labtest.record_strain_interval: the curve has " + std::to_string(c.peak + 1) + " loading and " +
                std::to_string(n - c.peak - 1) + " unloading rows (needs 3 and 1; lower record_strain_interval)");
  OedometerProperties p;
  p.peak_stress = c.axial[c.peak];
  p.peak_strain = c.strain[c.peak];
  if (!(p.peak_stress > c.axial[0]) || !(p.peak_strain > c.strain[0]))
    throw Error("oedometer curve: the loading neither raised the stress nor compressed the sample");
  p.secant_modulus = (p.peak_stress - c.axial[0]) / (p.peak_strain - c.strain[0]);

  for (double f : cfg.tangent_stress_fractions) {
    const double s = f * p.peak_stress, half = 0.5 * cfg.modulus_window * p.peak_stress;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i <= c.peak; ++i)
      if (std::abs(c.axial[i] - s) <= half) idx.push_back(i);
    if (idx.size() < 3)
      throw Error("labtest.modulus_window: " + std::to_string(idx.size()) + " loading rows within " +
                  fmt(half) + " Pa of " + fmt(s) + " Pa (needs 3; widen modulus_window or lower record_strain_interval)");
    p.tangent_stress.push_back(s);
    p.tangent_modulus.push_back(slope(c, idx));
  }

  {
    // The unloading's first part, from the peak row on, while the stress is in the top window.
    std::vector<std::size_t> idx{c.peak};
    for (std::size_t i = c.peak + 1; i < n && c.axial[i] >= (1 - cfg.unload_window) * p.peak_stress; ++i)
      idx.push_back(i);
    if (idx.size() < 2)
      throw Error("labtest.unload_window: no unloading row above " + fmt((1 - cfg.unload_window) * p.peak_stress) +
                  " Pa (widen unload_window or lower record_strain_interval)");
    p.unloading_modulus = slope(c, idx);
  }
  {
    // Strain is measured from the seated state, so the residual strain is read where unloading
    // returns to the seated stress s_0 (interpolated), not at the lower stress unloading may go
    // on to: below s_0 the sample rebounds past its seated height.
    const double s0 = c.axial[0];
    std::size_t end = n - 1;
    p.residual_strain = c.strain[end];
    double s_end = c.axial[end];
    for (std::size_t i = c.peak + 1; i < n; ++i) {
      if (c.axial[i] > s0) continue;
      const double t = (c.axial[i - 1] - s0) / (c.axial[i - 1] - c.axial[i]);
      p.residual_strain = c.strain[i - 1] + t * (c.strain[i] - c.strain[i - 1]);
      s_end = s0;
      break;
    }
    p.recovered_strain = p.peak_strain - p.residual_strain;
    p.unloading_secant_modulus = p.recovered_strain > 0 ? (p.peak_stress - s_end) / p.recovered_strain : 0;
  }

  double sxy = 0, sxx = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i <= c.peak; ++i) {
    if (c.axial[i] < cfg.k0_stress_fraction * p.peak_stress) continue;
    sxy += c.axial[i] * c.lateral[i];
    sxx += c.axial[i] * c.axial[i];
    ++k;
  }
  if (k < 2 || !(sxx > 0))
    throw Error("labtest.k0_stress_fraction: " + std::to_string(k) + " loading rows above " +
                fmt(cfg.k0_stress_fraction * p.peak_stress) + " Pa (needs 2; lower k0_stress_fraction)");
  p.k0 = sxy / sxx;
  return p;
}

}  // namespace soil_dem::labtest
