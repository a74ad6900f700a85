// Tool series in the run's HDF5 file (C API), one row per write, beside the particle frames.
// Layout of /tools/<name>/series (attributes: interval_s, struck_capacity_m3,
// heaped_capacity_m3, row_count kept up to date):
//   time (N, s); position (N x 3, m: body (bucket link) origin, world frame); orientation (N x 4,
//   quaternion w x y z, world <- body); force, force_body (N x 3, N), torque, torque_body (N x 3,
//   N m; about the body origin): the instantaneous wrench of the particles on the tool at the
//   written step, in the world and the body frame; mean_force, mean_force_body, mean_torque,
//   mean_torque_body: their time-weighted means over the steps since the previous row
//   (tool/wrench_average.h), over mean_duration (N, s; 0 in the first row, written before any
//   step); work (N, J, cumulative); fill_count (N, int64), fill_mass (kg), fill_solid_volume,
//   fill_bulk_volume (m^3), fill_ratio_struck, fill_ratio_heaped (1) (tool/fill.h);
//   energy_per_solid_volume, energy_per_bulk_volume (N, J/m^3: work over the fill's solid or
//   bulk volume; NaN while the fill is empty).
// Every dataset has a `units` attribute; datasets are chunked and grow by one row per write, and
// the file is flushed after every row, so a run stopped by an error leaves all rows written.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "soil_dem/tool/wrench_average.h"

namespace soil_dem {
class Simulation;
}

namespace soil_dem::io {

class ToolSeriesWriter {
 public:
  // `file`: an open, writable HDF5 file id (hid_t) that outlives this writer; `path` names it in
  // errors. Creates the groups of every tool of `sim`. Throws soil_dem::Error on failure.
  ToolSeriesWriter(std::int64_t file, const std::string& path, const Simulation& sim, double interval);
  ~ToolSeriesWriter();
  ToolSeriesWriter(const ToolSeriesWriter&) = delete;
  ToolSeriesWriter& operator=(const ToolSeriesWriter&) = delete;

  // Adds the wrench of the step just taken (of duration dt) to each tool's mean.
  void accumulate(const Simulation& sim, double dt);
  // Appends one row per tool, restarts the means and flushes the file.
  void write(const Simulation& sim);
  // Closes the datasets (the file stays open). Idempotent.
  void close();
  long rows() const { return rows_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::vector<tool::WrenchAverager> means_;
  long rows_ = 0;
};

}  // namespace soil_dem::io
