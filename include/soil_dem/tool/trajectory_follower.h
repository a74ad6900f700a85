// Follows joint trajectories that arrive while the arm moves, with the replacement semantics of
// ros_control's joint_trajectory_controller (without ROS): this is what the ROS node's command
// topic drives, and it is testable without a master.
//
//  - A command carries an absolute start time (the message header stamp; the caller turns a zero
//    stamp into "now") and waypoints relative to it.
//  - Waypoints at or before "now" are dropped; a command with no waypoint left is rejected.
//  - The command takes over at max(start time, now): until then the current motion continues;
//    from then on the arm moves from its state at that instant (position, velocity, acceleration)
//    to the first kept waypoint, then along the waypoints (Trajectory gives the segment orders).
//  - After the last waypoint the arm holds its position.
//  - An empty trajectory (no waypoints) means "stop": every command, pending ones included, is
//    dropped and the arm holds the position it has now, at once (the controller's hold with a
//    zero stop_trajectory_duration); its stamp and joint names are not looked at.
//  - A command that fails validation (unknown or repeated joint, non-finite value, times not
//    strictly increasing, limits violated, ...) throws Error and leaves the motion unchanged.
#pragma once

#include <optional>
#include <vector>

#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/trajectory.h"

namespace soil_dem::tool {

class TrajectoryFollower {
 public:
  // Holds `initial_position` (model joint order; checked against the limits) until a command.
  TrajectoryFollower(std::vector<JointInfo> joints, const Eigen::VectorXd& initial_position);

  // Accepts `trajectory` (waypoint times relative to start_time, s) at time `now` (s). Returns
  // the number of waypoints dropped because they lie in the past (0 for an empty trajectory,
  // which stops the arm where it is at `now`). Throws Error (naming the joint / waypoint) when the
  // command is invalid; the current motion is then kept.
  std::size_t command(const JointTrajectory& trajectory, double start_time, double now);

  // Joint state at absolute time t. Commands must be sampled forward in time relative to the
  // activation times (t before the last activation returns the motion in force after it).
  JointState sample(double t) const;

  // Drops every command and holds `position` from now on.
  void hold(const Eigen::VectorXd& position);

  // Time after which the arm holds still (the end of the active trajectory), s; -inf when holding.
  double end_time() const;
  // Number of commands accepted so far.
  long accepted() const { return accepted_; }
  const std::vector<JointInfo>& joints() const { return joints_; }

 private:
  struct Active {
    double activation = 0;  // s, absolute time at which traj's time 0 lies
    Trajectory traj;
  };
  std::vector<JointInfo> joints_;
  JointState hold_;            // held state when no command is active
  std::vector<Active> active_;  // ascending activation; the last one is in force from its activation
  long accepted_ = 0;
};

}  // namespace soil_dem::tool
