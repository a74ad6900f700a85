// A lab test's results over its confining pressures: the curves, the properties fitted to each,
// the Mohr-Coulomb envelopes and the critical-state line; and their report (stdout, CSV, HDF5).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/fit.h"

namespace soil_dem::labtest {

struct LabtestResult {
  LabtestKind kind = LabtestKind::triaxial;
  CellShape cell = CellShape::box;
  std::vector<TestRun> runs;                 // one per confining pressure, in order
  std::vector<CurveProperties> properties;   // fitted to each run
  std::vector<double> void_ratio_residual;   // -, mean over each run's residual part
  std::optional<MohrCoulomb> peak_envelope;      // with >= 2 pressures
  std::optional<MohrCoulomb> residual_envelope;  // with >= 2 pressures
  CriticalStateLine critical_state;
  double max_inertial_number = 0;  // -, over every row of every run
};

LabtestResult analyse(const LabtestConfig& cfg, std::vector<TestRun> runs);

// The fitted properties as text (degrees, kPa, MPa), one line each.
std::string format_properties(const LabtestResult& r);

// Writes <kind>_<sigma3>kPa.csv per run, <kind>_properties.csv and <kind>.h5 into `dir`
// (created); returns the paths written.
std::vector<std::string> write_results(const std::string& dir, const LabtestResult& r);

}  // namespace soil_dem::labtest
