// Properties fitted to a confined-compression curve (definitions in docs/lab-tests.md, "Confined
// compression"): the constrained modulus on loading (tangent and secant) and on unloading, K0 and
// the residual strain. Stresses and strains compression positive.
#pragma once

#include <cstddef>
#include <vector>

#include "soil_dem/labtest/oedometer_config.h"

namespace soil_dem::labtest {

// Rows 0..peak are the loading branch (row 0: the seated state), the rest the unloading.
struct OedometerCurve {
  std::vector<double> strain;   // -, axial
  std::vector<double> axial;    // Pa
  std::vector<double> lateral;  // Pa
  std::size_t peak = 0;
};

struct OedometerProperties {
  double peak_stress = 0;       // Pa, axial stress of the peak row
  double peak_strain = 0;       // -
  double secant_modulus = 0;    // Pa, (s_peak - s_0) / (e_peak - e_0) over the loading
  std::vector<double> tangent_stress;   // Pa, fraction x peak_stress
  std::vector<double> tangent_modulus;  // Pa, least-squares d s / d e around each
  double unloading_modulus = 0;         // Pa, least-squares slope of the first part of unloading
  double unloading_secant_modulus = 0;  // Pa, (s_peak - s_0) / (e_peak - e_residual)
  double k0 = 0;                // -, least-squares s_l = K0 s_a over the loading above k0_stress_fraction
  // -, e where unloading returns to the seated stress s_0 (interpolated; the last row's e when
  // unloading ends above s_0): the plastic part
  double residual_strain = 0;
  double recovered_strain = 0;  // -, e_peak - e_residual: the elastic part
};

// Throws Error naming the key to change when a window holds too few rows (3 for a tangent, 2 for
// the unloading slope and K0), or when the curve has no loading or no unloading rows.
OedometerProperties fit_oedometer(const OedometerCurve& c, const OedometerConfig& cfg);

}  // namespace soil_dem::labtest
