#include "soil_dem/tool/wrench_average.h"

namespace soil_dem::tool {

void WrenchAverager::add(const Vec3& force_world, const Vec3& torque_world, const Eigen::Isometry3d& T_world_body,
                         double dt) {
  if (!(dt > 0)) return;
  const Eigen::Matrix3d Rt = T_world_body.linear().transpose();
  force_world_ += force_world * dt;
  torque_world_ += torque_world * dt;
  force_body_ += Rt * force_world * dt;
  torque_body_ += Rt * torque_world * dt;
  torque_origin_ += (torque_world + T_world_body.translation().cross(force_world)) * dt;
  duration_ += dt;
  ++samples_;
}

void WrenchAverager::add(const Vec3& force_world, const Vec3& torque_world, const Eigen::Isometry3d& T_world_body,
                         double dt, const Eigen::VectorXd& joint_torques) {
  if (!(dt > 0)) return;
  if (joint_torques_.size() == 0) joint_torques_ = Eigen::VectorXd::Zero(joint_torques.size());
  if (joint_torques_.size() != joint_torques.size())
    throw Error("wrench average: " + std::to_string(joint_torques.size()) + " joint torques after " +
                std::to_string(joint_torques_.size()));
  joint_torques_ += joint_torques * dt;
  add(force_world, torque_world, T_world_body, dt);
}

void WrenchAverager::reset() { *this = WrenchAverager(); }

}  // namespace soil_dem::tool
