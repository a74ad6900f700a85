// Time-weighted mean of a tool's wrench over an output interval, in the world frame and in the
// tool (bucket) frame. Each step contributes its wrench held over its time step dt, so the mean
// over an interval is (sum w_k dt_k) / (sum dt_k); the body-frame mean averages the body-frame
// wrench of each step (R_k^T f_k), not the rotated world mean, so a turning bucket gets the mean
// of what a load cell on the bucket would read. The joint torques that the wrench induces
// (RobotModel::joint_torques) may ride along, averaged the same way: the mean of each step's
// J^T w, so a moving arm gets the mean over its poses.
#pragma once

#include "soil_dem/core/types.h"

namespace soil_dem::tool {

class WrenchAverager {
 public:
  // force_world: N, torque_world: N m about the body origin, both in the world frame;
  // T_world_body: the body pose at that step; dt: s, > 0 (a non-positive dt adds nothing).
  void add(const Vec3& force_world, const Vec3& torque_world, const Eigen::Isometry3d& T_world_body, double dt);
  // The same with the step's joint torques (N m or N, one per joint); every add since a reset
  // must give vectors of one size.
  void add(const Vec3& force_world, const Vec3& torque_world, const Eigen::Isometry3d& T_world_body, double dt,
           const Eigen::VectorXd& joint_torques);
  void reset();

  double duration() const { return duration_; }  // s, summed dt since the last reset
  long samples() const { return samples_; }
  // Means since the last reset; zero when nothing was added.
  Vec3 mean_force_world() const { return mean(force_world_); }
  Vec3 mean_torque_world() const { return mean(torque_world_); }
  Vec3 mean_force_body() const { return mean(force_body_); }
  Vec3 mean_torque_body() const { return mean(torque_body_); }
  // N m, about the world frame's origin, in the world frame: the mean of each step's
  // torque_world + p x force_world with p the body origin then (a moving bucket's lever changes
  // within the interval, so this is not the mean torque shifted by the mean position).
  Vec3 mean_torque_world_origin() const { return mean(torque_origin_); }
  // Empty when no add since the last reset brought joint torques.
  Eigen::VectorXd mean_joint_torques() const {
    return duration_ > 0 ? Eigen::VectorXd(joint_torques_ / duration_) : Eigen::VectorXd();
  }

 private:
  Vec3 mean(const Vec3& integral) const { return duration_ > 0 ? Vec3(integral / duration_) : Vec3::Zero(); }
  Vec3 force_world_ = Vec3::Zero(), torque_world_ = Vec3::Zero();  // N s, N m s
  Vec3 force_body_ = Vec3::Zero(), torque_body_ = Vec3::Zero();
  Vec3 torque_origin_ = Vec3::Zero();
  Eigen::VectorXd joint_torques_;  // N m s or N s
  double duration_ = 0;
  long samples_ = 0;
};

}  // namespace soil_dem::tool
