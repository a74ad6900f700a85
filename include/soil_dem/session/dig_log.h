// HDF5 log of a live dig (the ROS node's ~log_file): the particle frames of io::Hdf5FrameWriter
// (with their XDMF sidecar) plus time series of the arm and bucket, in one file. Layout beside
// /frames (docs/ros-node.md):
//   /log                     attributes: scene_file, scene_yaml (the scene text), urdf_source and
//                            urdf_xml (the robot description the arm was built from),
//                            initial_joint_positions ("joint=rad; ..."), and every node
//                            parameter as read, "param:<name>" (strings)
//   /series/resets           time (N, s): the session times of the ~reset calls (the bed restored,
//                            the arm back at its initial position)
//   /series/joint_states     time (N, s), position (N x J, rad), velocity (N x J, rad/s),
//                            effort (N x J, N m or N for prismatic joints: the torque the soil
//                            load on the bucket exerts on each joint, J^T w, mean over the same
//                            interval as the bucket row; DigSession::joint_efforts);
//                            attribute joint_names
//   /series/bucket           time (N, s), position (N x 3, m), orientation (N x 4, x y z w,
//                            world frame = the URDF root link), force_world / torque_world /
//                            force_body / torque_body (N x 3, N and N m: means over the interval
//                            since the previous row, about the bucket link origin)
//   /series/fill             time, count, mass (kg), solid_volume (m^3), bulk_volume (m^3),
//                            ratio_struck, ratio_heaped
//   /series/energy           time, work (J), power (W), energy_per_solid_volume (J/m^3)
//   (fill rows come at their own rate: append_fill)
// Every dataset carries `units`. Rows are appended as the dig runs; the file is flushed with every
// particle frame and every 50 rows of the bucket series, so after a kill everything up to the last flush reads back,
// and close() (also on Ctrl-C) leaves a complete file.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "soil_dem/session/dig_session.h"

namespace soil_dem::session {

class DigLog {
 public:
  // Creates (truncates) `path`. Throws Error naming the file on failure.
  DigLog(const std::string& path, const DigSession& session, int compression,
         const std::vector<std::pair<std::string, std::string>>& parameters, const std::string& scene_text);
  ~DigLog();
  DigLog(const DigLog&) = delete;
  DigLog& operator=(const DigLog&) = delete;

  void write_frame(const DigSession& session);
  // One row of the joint_states, bucket and energy series at session.time(); `wrench` is the
  // interval mean to log (with its joint_efforts; empty: the session's current ones).
  void append(const DigSession& session, const WrenchAverage& wrench);
  // One row of the fill series (its bulk volume is a voxel measurement, so it has its own rate).
  void append_fill(const DigSession& session);
  // One row of /series/resets at session.time() (call right after DigSession::reset()).
  void append_reset(const DigSession& session);
  void flush();
  // Sets (replaces) a string attribute of /log, e.g. a run summary written at shutdown.
  void set_attribute(const std::string& name, const std::string& value);
  void close();  // idempotent

  const std::string& path() const;
  const std::string& xdmf_path() const;
  long frames() const;
  long rows() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace soil_dem::session
