// HDF5 log of a live dig (the ROS node's ~log_file), in the layout of the CLI's frames file
// (`soil_dem run`, io/output_set.h) for everything the two share, written by the same writers,
// plus groups that only the node has. scripts/soil_dem_h5.py reads both kinds of file.
//
// Shared with the CLI's frames file (same objects, dataset names, shapes, types and units; the
// test LogLayout.NodeLogSharesTheCliLayout compares them):
//   / attributes, /frames/NNNNNN  io::Hdf5FrameWriter (io/hdf5_writer.h), with its XDMF sidecar;
//                            frame_interval_s is ~log_interval
//   /tools/<bucket>/series   io::ToolSeriesWriter (io/tool_series_writer.h), one row per
//                            ~log_series_rate interval: pose, the current and the interval-mean
//                            wrench (torques about the bucket link origin, in world and bucket
//                            axes; ~bucket_wrench_world's torque is about the world origin
//                            instead), work, power, fill and energy per volume. Its time is the
//                            session time (monotonic across ~reset); work and fill restart with
//                            each run (the bed restored). Extra group attributes: world_frame,
//                            body_frame (the URDF root link and the bucket link)
//   /tools/<bucket>/surface  io::write_tool_surface_hdf5 (io/surface_writer.h), at close(): the
//                            per-triangle loads and wear of the current run (since the last reset)
// Only in the node's log:
//   /log                     attributes: format ("soil_dem node log 1"), scene_file, scene_yaml
//                            (the scene text), urdf_source and urdf_xml (the robot description
//                            the arm was built from), initial_joint_positions ("joint=rad; ..."),
//                            every node parameter as read, "param:<name>" (strings), and what the
//                            node adds with set_attribute (run timing, "dig:<name>" figures)
//   /series/joint_states     time (N, s), position (N x J, rad), velocity (N x J, rad/s),
//                            effort (N x J, N m or N for prismatic joints: the torque the soil
//                            load on the bucket exerts on each joint, J^T w, mean over the same
//                            steps as the tool series row, the current one when none was taken;
//                            DigSession::joint_efforts); attribute joint_names. One row per tool
//                            series row, at the same times
//   /series/resets           time (N, s): the session times of the ~reset calls (the bed restored,
//                            the arm back at its initial position)
// Every dataset carries `units`. Rows are appended as the dig runs and flushed with every row and
// every frame, so after a kill everything written reads back, and close() (also on Ctrl-C) leaves
// a complete file.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "soil_dem/session/dig_session.h"

namespace soil_dem::session {

struct DigLogOptions {
  int compression = 4;            // gzip level of the frames, 0-9
  double frame_interval = 0.1;    // s between frames: recorded, the caller schedules them
  double series_interval = 0.01;  // s between series rows: recorded, the caller schedules them
  std::vector<std::pair<std::string, std::string>> parameters;  // node parameters as read
  std::string scene_text;
};

class DigLog {
 public:
  // Creates (truncates) `path` for `session`, which must outlive the log. Throws Error naming the
  // file on failure.
  DigLog(const std::string& path, const DigSession& session, const DigLogOptions& options);
  ~DigLog();
  DigLog(const DigLog&) = delete;
  DigLog& operator=(const DigLog&) = delete;

  void write_frame();
  // Adds the engine step just taken to the means of the next row: call after every
  // DigSession::step().
  void accumulate();
  // One row of the bucket's tool series and of joint_states at session.time(), with the means of
  // the steps accumulated since the previous row. No row when none was taken since the previous
  // row in this run (a forced write at the step just written).
  void append();
  // One row of /series/resets at session.time() (call right after DigSession::reset()); the steps
  // accumulated before it belong to the run that ended and are dropped.
  void append_reset();
  void flush();
  // Sets (replaces) a string attribute of /log, e.g. a run summary written at shutdown.
  void set_attribute(const std::string& name, const std::string& value);
  // Closes the series and frames and writes the bucket's surface. Idempotent.
  void close();

  const std::string& path() const;
  const std::string& xdmf_path() const;
  long frames() const;
  long rows() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace soil_dem::session
