// A confined-compression run's analysis and report: the fitted properties, printed and written
// with the curve as CSV and HDF5 (docs/lab-tests.md, "Outputs").
#pragma once

#include <string>
#include <vector>

#include "soil_dem/labtest/oedometer.h"
#include "soil_dem/labtest/oedometer_fit.h"

namespace soil_dem::labtest {

struct OedometerResult {
  OedometerRun run;
  OedometerProperties properties;
  // -, largest I over the rows whose axial stress is at least kInertialStressFraction of the
  // target (below it the sample is barely loaded: see oedometer.h)
  double max_inertial_number = 0;
};

OedometerCurve curve_of(const OedometerRun& run);
OedometerResult analyse_oedometer(const LabtestConfig& cfg, OedometerRun run);

// The fitted properties as text (MPa, kPa, %), one line each.
std::string format_oedometer(const OedometerResult& r);

// Writes oedometer.csv, oedometer_properties.csv and oedometer.h5 into `dir` (created); returns
// the paths written.
std::vector<std::string> write_oedometer(const std::string& dir, const OedometerResult& r);

}  // namespace soil_dem::labtest
