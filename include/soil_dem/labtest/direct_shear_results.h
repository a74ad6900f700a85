// A direct shear series' analysis and report: per normal stress the peak and residual strength,
// over the series the Mohr-Coulomb envelopes, printed and written with the curves as CSV and HDF5
// (docs/lab-tests.md, "Direct shear").
#pragma once

#include <string>
#include <vector>

#include "soil_dem/labtest/direct_shear.h"

namespace soil_dem::labtest {

// One curve's strength. Peak: the row of the largest tau / sigma_n (stresses on the corrected
// area); residual: means over the rows whose displacement is in the last residual_fraction of
// the travel.
struct DirectShearStrength {
  double normal_stress = 0;    // Pa, the target
  double tau_peak = 0;         // Pa, tau at the peak row
  double sigma_peak = 0;       // Pa, sigma_n at that row
  double u_peak = 0;           // m, its displacement
  double ratio_peak = 0;       // -, the largest tau / sigma_n of the curve
  double tau_residual = 0;     // Pa
  double sigma_residual = 0;   // Pa
  double ratio_residual = 0;   // -, mean tau / sigma_n over the residual rows
  // -, (second - first) / mean of tau / sigma_n over the two halves of the residual rows: how far
  // the residual still moves within its window (the criterion: |drift| < 5 %).
  double residual_drift = 0;
  double dilation_end = 0;     // m, the cap's rise at the last row
  double max_inertial_number = 0;  // -, over the shearing rows
};

// Throws Error when the curve has fewer than 3 rows, or never carries shear (tau_peak <= 0).
DirectShearStrength fit_direct_shear_curve(const DirectShearRun& run, double residual_fraction);

// tau = c + sigma tan(phi) through the points (sigma_k, tau_k). The Mohr circles of fit.h do
// not apply: the box gives points on the envelope, not circles. With one point (or all at one
// sigma) the line goes through the origin (c = 0, has_cohesion false).
struct CoulombEnvelope {
  double cohesion = 0;  // Pa
  double phi = 0;       // rad
  bool has_cohesion = false;
};
CoulombEnvelope fit_coulomb_envelope(const std::vector<double>& sigma, const std::vector<double>& tau);

struct DirectShearResult {
  std::vector<DirectShearRun> runs;
  std::vector<DirectShearStrength> strengths;
  CoulombEnvelope peak, residual;
  double max_inertial_number = 0;
  double shear_band_thickness = 0;  // mean diameters, as configured (for the report)
};

DirectShearResult analyse_direct_shear(const LabtestConfig& cfg, std::vector<DirectShearRun> runs);

// The fitted properties as text (kPa, degrees), one line each.
std::string format_direct_shear(const DirectShearResult& r);

// Writes direct_shear_<k>.csv (one per normal stress, k from 1), direct_shear_properties.csv (a
// row per normal stress), direct_shear_envelope.csv (peak and residual) and direct_shear.h5 into
// `dir` (created); returns the paths written.
std::vector<std::string> write_direct_shear(const std::string& dir, const DirectShearResult& r);

}  // namespace soil_dem::labtest
