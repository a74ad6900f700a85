// Time series of scalar run quantities (energies, contact counts, wall forces) as CSV: a header
// row of column names carrying their SI unit (`time_s`, `kinetic_energy_J`, `wall.<name>.fx_N`,
// ...), then one row per write. Numbers are printed with %.10g; every row is flushed at once, so
// a run stopped by an error leaves a complete file behind.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "soil_dem/scene/scene_config.h"
#include "soil_dem/tool/wrench_average.h"

namespace soil_dem {
class Simulation;
}

namespace soil_dem::io {

class TimeSeriesWriter {
 public:
  // Opens (truncates) `path` and writes the header. Throws soil_dem::Error if the file cannot be
  // written or the quantity list is empty.
  TimeSeriesWriter(const scene::TimeSeriesOutput& cfg, const std::string& path, const Simulation& sim);
  // Resumes a run (io/checkpoint.h): reopens `path` cut to `bytes`, which held `rows` rows.
  TimeSeriesWriter(const scene::TimeSeriesOutput& cfg, const std::string& path, const Simulation& sim,
                   long long bytes, long rows);
  ~TimeSeriesWriter();
  TimeSeriesWriter(const TimeSeriesWriter&) = delete;
  TimeSeriesWriter& operator=(const TimeSeriesWriter&) = delete;

  // Adds the tool wrenches of the step just taken (duration dt) to the means of tool_wrench_mean.
  void accumulate(const Simulation& sim, double dt);
  // Appends one row for the current state of `sim` and flushes it; restarts the means.
  void write(const Simulation& sim);
  void close();

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  long rows() const { return rows_; }
  long long bytes() const;  // written so far

  // The header names for `quantities` (wall_forces expands to three columns per wall, in wall
  // order).
  static std::vector<std::string> column_names(const std::vector<scene::SeriesQuantity>& quantities,
                                               const Simulation& sim);

 private:
  std::vector<scene::SeriesQuantity> quantities_;
  std::vector<std::string> columns_;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::size_t wall_count_ = 0;
  std::size_t tool_count_ = 0;
  bool needs_energies_ = false;
  bool needs_contacts_ = false;
  long rows_ = 0;
  std::string line_;  // reused row buffer
  std::vector<tool::WrenchAverager> means_;  // per tool, since the previous row
};

}  // namespace soil_dem::io
