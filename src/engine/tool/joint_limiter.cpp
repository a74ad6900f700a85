#include "soil_dem/tool/joint_limiter.h"

#include <algorithm>
#include <cmath>

namespace soil_dem::tool {

namespace {

Eigen::VectorXd or_zero(const Eigen::VectorXd& v, Eigen::Index n) {
  return v.size() == n ? v : Eigen::VectorXd::Zero(n);
}

}  // namespace

JointLimiter::JointLimiter(const std::vector<JointInfo>& joints, bool enforce) : joints_(joints), enforce_(enforce) {
  for (const JointInfo& j : joints_) {
    JointLimitReport r;
    r.joint = j.name;
    r.allowed_speed = j.velocity_limit;
    report_.push_back(r);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(joints_.size());
  reset(JointState{Eigen::VectorXd::Zero(n), {}, {}}, 0.0);
}

void JointLimiter::reset(const JointState& state, double t) {
  const Eigen::Index n = static_cast<Eigen::Index>(joints_.size());
  if (state.position.size() != n)
    throw Error("joint limiter: " + std::to_string(state.position.size()) + " joint positions for " +
                std::to_string(n) + " joints");
  state_.position = state.position;
  state_.velocity = or_zero(state.velocity, n);
  state_.acceleration = or_zero(state.acceleration, n);
  time_ = t;
}

const JointState& JointLimiter::update(const JointState& commanded, double t) {
  const double dt = t - time_;
  if (!(dt > 0)) return state_;
  const Eigen::Index n = static_cast<Eigen::Index>(joints_.size());
  const Eigen::VectorXd v_cmd = or_zero(commanded.velocity, n);
  const Eigen::VectorXd a_cmd = or_zero(commanded.acceleration, n);
  // A relative margin so that a command exactly at the limit is not counted as saturated.
  constexpr double kSlack = 1e-9;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double vmax = joints_[static_cast<std::size_t>(j)].velocity_limit;
    JointLimitReport& r = report_[static_cast<std::size_t>(j)];
    const double q_prev = state_.position[j];
    const double step = commanded.position[j] - q_prev;
    const bool too_fast = vmax > 0 && std::abs(v_cmd[j]) > vmax * (1 + kSlack);
    const bool too_far = vmax > 0 && std::abs(step) > vmax * dt * (1 + kSlack);
    if (!enforce_ || !(too_fast || too_far)) {
      state_.position[j] = commanded.position[j];
      state_.velocity[j] = v_cmd[j];
      state_.acceleration[j] = a_cmd[j];
      if (too_fast) {  // only reached when not enforcing: the motion is followed, but said
        ++r.saturated_steps;
        r.asked_speed = std::max(r.asked_speed, std::abs(v_cmd[j]));
      }
      continue;
    }
    const double moved = std::clamp(step, -vmax * dt, vmax * dt);
    state_.position[j] = q_prev + moved;
    state_.velocity[j] = moved / dt;
    // The limit is a velocity saturation (no acceleration limit is known): the jump in velocity
    // between steps is not spread over time, so no finite acceleration describes it.
    state_.acceleration[j] = 0;
    ++r.saturated_steps;
    r.asked_speed = std::max(r.asked_speed, std::abs(v_cmd[j]));
    r.max_lag = std::max(r.max_lag, std::abs(commanded.position[j] - state_.position[j]));
  }
  time_ = t;
  return state_;
}

std::vector<JointLimitReport> JointLimiter::take_report() {
  std::vector<JointLimitReport> out;
  for (JointLimitReport& r : report_) {
    if (r.saturated_steps > 0) out.push_back(r);
    r.asked_speed = 0;
    r.max_lag = 0;
    r.saturated_steps = 0;
  }
  return out;
}

}  // namespace soil_dem::tool
