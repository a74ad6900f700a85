// Saturates a commanded joint motion to the URDF velocity limits, joint by joint, as
// gazebo_ros_control does through joint_limits_interface (PositionJointSaturationHandle): each
// step, a joint moves towards its commanded position by at most velocity_limit * dt. A motion
// within the limits passes unchanged (the commanded position, velocity and acceleration); a joint
// that is saturated moves at the limit and lags its command until the command slows down or holds,
// then catches up. Joints are limited independently, so a saturated multi-joint motion leaves its
// commanded path (as on a real machine whose valves saturate one by one).
//
// URDF <limit> has no acceleration attribute (joint_limits_interface reads acceleration limits
// from the parameter server only), so accelerations are not limited here.
#pragma once

#include <string>
#include <vector>

#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/trajectory.h"

namespace soil_dem::tool {

// What the limiter did to one joint since the last JointLimiter::take_report().
struct JointLimitReport {
  std::string joint;
  double allowed_speed = 0;  // rad/s (m/s for a prismatic joint): the URDF velocity limit
  double asked_speed = 0;    // rad/s, the largest commanded |velocity| while saturated
  double max_lag = 0;        // rad, the largest |commanded - followed position| seen
  long saturated_steps = 0;  // steps at which the joint moved at its limit instead of its command
};

class JointLimiter {
 public:
  // Limits joints[j].velocity_limit (0: none for that joint). `enforce` false: the motion passes
  // unchanged, but commanded speeds above the limits are still reported.
  JointLimiter(const std::vector<JointInfo>& joints, bool enforce);

  // Starts at `state` (its velocity and acceleration may be empty: zero) at time t.
  void reset(const JointState& state, double t);

  // The followed state at time t from the commanded state there. t at or before the last update
  // returns the last followed state unchanged (the engine may ask twice for one instant).
  const JointState& update(const JointState& commanded, double t);

  const JointState& state() const { return state_; }
  double time() const { return time_; }
  bool enforced() const { return enforce_; }

  // Joints that were saturated (enforced) or asked above their limit (not enforced) since the last
  // call, and restarts the counts. Empty when every joint kept within its limit.
  std::vector<JointLimitReport> take_report();

 private:
  std::vector<JointInfo> joints_;
  bool enforce_ = true;
  JointState state_;
  double time_ = 0;
  std::vector<JointLimitReport> report_;
};

}  // namespace soil_dem::tool
