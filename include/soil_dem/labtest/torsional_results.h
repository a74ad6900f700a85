// The torsional shear test's outputs (docs/lab-tests.md, "Dynamic torsional shear"): the rows
// (loops) and the figures per amplitude as CSV and HDF5 (SI units in attributes), and the
// printed summary.
#pragma once

#include <string>
#include <vector>

#include "soil_dem/labtest/torsional_shear.h"

namespace soil_dem::labtest {

// The per-amplitude lines of the CLI's report: G, D, f / f_1 and the inertial number.
std::string format_torsional(const TorsionalRun& run);

// The largest f / f_1 and inertial number over the amplitudes (the CLI's dynamic warnings).
double max_frequency_ratio(const TorsionalRun& run);
double max_inertial_number(const TorsionalRun& run);

// Writes torsional_shear.csv (rows), torsional_shear_properties.csv (one line per amplitude) and
// torsional_shear.h5 into `dir` (created); returns the paths.
std::vector<std::string> write_torsional(const std::string& dir, const TorsionalRun& run);

}  // namespace soil_dem::labtest
