#include "soil_dem/tool/trajectory_follower.h"

#include <cmath>
#include <limits>
#include <string>

namespace soil_dem::tool {

namespace {

JointState still(const Eigen::VectorXd& position) {
  JointState s;
  s.position = position;
  s.velocity = Eigen::VectorXd::Zero(position.size());
  s.acceleration = Eigen::VectorXd::Zero(position.size());
  return s;
}

void check_hold_position(const std::vector<JointInfo>& joints, const Eigen::VectorXd& q) {
  if (static_cast<std::size_t>(q.size()) != joints.size())
    throw Error("trajectory follower: " + std::to_string(q.size()) + " joint positions for " +
                std::to_string(joints.size()) + " joints");
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const double v = q[static_cast<Eigen::Index>(j)];
    if (!std::isfinite(v)) throw Error("trajectory follower: joint '" + joints[j].name + "' position is not finite");
    if (!joints[j].continuous && (v < joints[j].lower - 1e-12 || v > joints[j].upper + 1e-12))
      throw Error("trajectory follower: joint '" + joints[j].name + "' position " + std::to_string(v) +
                  " is outside its limits [" + std::to_string(joints[j].lower) + ", " +
                  std::to_string(joints[j].upper) + "]");
  }
}

}  // namespace

TrajectoryFollower::TrajectoryFollower(std::vector<JointInfo> joints, const Eigen::VectorXd& initial_position)
    : joints_(std::move(joints)) {
  check_hold_position(joints_, initial_position);
  hold_ = still(initial_position);
}

std::size_t TrajectoryFollower::command(const JointTrajectory& trajectory, double start_time, double now) {
  if (!std::isfinite(now)) throw Error("trajectory follower: current time is not finite");
  if (trajectory.points.empty()) {
    // joint_trajectory_controller checks nothing else of an empty trajectory: it is a stop.
    const Eigen::VectorXd here = sample(now).position;
    active_.clear();
    hold_ = still(here);
    ++accepted_;
    return 0;
  }
  if (!std::isfinite(start_time)) throw Error("trajectory: start time is not finite");
  const double activation = std::max(start_time, now);
  const JointState current = sample(activation);
  // The whole message is validated (a bad waypoint in the past still rejects it, as the
  // controller does), against the state the arm will be in when the command takes over.
  (void)Trajectory(trajectory, joints_, current);

  JointTrajectory future;
  future.joint_names = trajectory.joint_names;
  std::size_t dropped = 0;
  for (const TrajectoryPoint& p : trajectory.points) {
    const double t_abs = start_time + p.time_from_start;
    if (t_abs <= now) {
      ++dropped;
      continue;
    }
    TrajectoryPoint q = p;
    q.time_from_start = t_abs - activation;
    future.points.push_back(std::move(q));
  }
  if (future.points.empty())
    throw Error("trajectory: all " + std::to_string(trajectory.points.size()) +
                " waypoints lie in the past (start time " + std::to_string(start_time) + " s, last waypoint at " +
                std::to_string(start_time + trajectory.points.back().time_from_start) + " s, now " +
                std::to_string(now) + " s)");
  Trajectory traj(future, joints_, current);

  // The new command replaces whatever would have started at or after its activation; motions
  // that ended before now are no longer needed.
  while (!active_.empty() && active_.back().activation >= activation) active_.pop_back();
  while (active_.size() > 1 && active_[1].activation <= now) active_.erase(active_.begin());
  active_.push_back({activation, std::move(traj)});
  ++accepted_;
  return dropped;
}

JointState TrajectoryFollower::sample(double t) const {
  for (auto it = active_.rbegin(); it != active_.rend(); ++it)
    if (it->activation <= t) return it->traj.sample(t - it->activation);
  return hold_;
}

void TrajectoryFollower::hold(const Eigen::VectorXd& position) {
  check_hold_position(joints_, position);
  active_.clear();
  hold_ = still(position);
}

double TrajectoryFollower::end_time() const {
  if (active_.empty()) return -std::numeric_limits<double>::infinity();
  return active_.back().activation + active_.back().traj.duration();
}

}  // namespace soil_dem::tool
