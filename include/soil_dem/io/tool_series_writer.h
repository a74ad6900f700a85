// Tool series in an HDF5 file (C API), one row per write, beside the particle frames. The CLI's
// frames file (io/output_set.h) and the ROS node's log (session/dig_log.h) both write them with
// this writer, each on its own schedule, so the two files share this layout. Layout of
// /tools/<name>/series (attributes: interval_s, struck_capacity_m3, heaped_capacity_m3,
// row_count kept up to date):
//   time (N, s); position (N x 3, m: body (bucket link) origin, world frame); orientation (N x 4,
//   quaternion w x y z, world <- body); force, force_body (N x 3, N), torque, torque_body (N x 3,
//   N m; about the body origin, not the world origin): the instantaneous wrench of the particles
//   on the tool at the written step, in the world and the body frame; mean_force,
//   mean_force_body, mean_torque, mean_torque_body: their time-weighted means over the steps
//   since the previous row (tool/wrench_average.h), over mean_duration (N, s; 0 when no step was
//   taken since: the first row, and the means are then zero); work (N, J, cumulative over the
//   engine run); power (N, W: of the tool on the soil at the written step,
//   metrics::tool_power); fill_count (N, int64), fill_mass (kg), fill_solid_volume,
//   fill_bulk_volume (m^3), fill_ratio_struck, fill_ratio_heaped (1) (tool/fill.h), measured
//   at the written step; energy_per_solid_volume, energy_per_bulk_volume (N, J/m^3: work over
//   the fill's solid or bulk volume; NaN while the fill is empty).
// Every dataset has a `units` attribute; the vectors also `frame` ("world" or "body") and the
// torques `reference_point`. Datasets are chunked and grow by one row per write, and the file is
// flushed after every row, so a run stopped by an error leaves all rows written.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "soil_dem/tool/fill.h"
#include "soil_dem/tool/wrench_average.h"

namespace soil_dem {
class Simulation;
}

namespace soil_dem::io {

class ToolSeriesWriter {
 public:
  // `file`: an open, writable HDF5 file id (hid_t) that outlives this writer; `path` names it in
  // errors; `interval`: s between rows, stored as interval_s. Creates the groups of every tool of
  // `sim`. Throws soil_dem::Error on failure.
  ToolSeriesWriter(std::int64_t file, const std::string& path, const Simulation& sim, double interval);
  // Resumes a run (io/checkpoint.h): opens the existing groups, each series cut to `rows` rows.
  ToolSeriesWriter(std::int64_t file, const std::string& path, const Simulation& sim, long rows);
  ~ToolSeriesWriter();
  ToolSeriesWriter(const ToolSeriesWriter&) = delete;
  ToolSeriesWriter& operator=(const ToolSeriesWriter&) = delete;

  // Adds the wrench of the step just taken (of duration dt) to each tool's mean.
  void accumulate(const Simulation& sim, double dt);
  // Appends one row per tool at sim.time(), restarts the means and flushes the file.
  void write(const Simulation& sim);
  // The same at `time` (s), with fill(k) the fill of tool k now: for a front end whose clock runs
  // on across engine runs (the ROS node after a reset) and which measured the fill already (a
  // fill costs milliseconds; the node's session caches it per step).
  using FillOf = std::function<tool::FillResult(std::size_t)>;
  void write(const Simulation& sim, double time, const FillOf& fill);
  // Drops what accumulate() gathered since the last row (a front end that restarts its engine run
  // between two rows: those steps belong to the run that ended).
  void restart_means();
  // Closes the datasets (the file stays open). Idempotent.
  void close();
  long rows() const { return rows_; }
  // The open group /tools/<name>/series of tool k (hid_t), for a front end's own attributes.
  std::int64_t group(std::size_t k) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::vector<tool::WrenchAverager> means_;
  long rows_ = 0;
};

}  // namespace soil_dem::io
