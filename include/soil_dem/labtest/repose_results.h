// The angle of repose over the seeds (docs/lab-tests.md, "Angle of repose"): each heap's angle,
// the mean of its sectors', and their scatter; the mean and standard deviation over the seeds;
// printed and written as CSV (profile, sectors, properties) and HDF5.
#pragma once

#include <string>
#include <vector>

#include "soil_dem/labtest/repose.h"

namespace soil_dem::labtest {

struct ReposeResult {
  std::vector<ReposeRun> runs;  // one per seed
  double mean_angle = 0;        // rad, mean over the seeds of each heap's mean over its sectors
  double seed_std = 0;          // rad, sample standard deviation of those over the seeds (0 with one seed)
  double sector_std = 0;        // rad, mean over the seeds of the standard deviation over the sectors
  double max_inertial_number = 0;
};

ReposeResult summarise_repose(std::vector<ReposeRun> runs);

// The figures as text (degrees, mm), one line per seed and the summary.
std::string format_repose(const ReposeResult& r);

// Writes repose_profile.csv, repose_sectors.csv, repose_properties.csv and repose.h5 into `dir`
// (created); returns the paths written.
std::vector<std::string> write_repose(const std::string& dir, const ReposeResult& r);

}  // namespace soil_dem::labtest
