#include "msg_conversions.h"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <algorithm>
#include <cmath>

namespace soil_dem::ros_node {

ros::Time to_ros_time(double t) {
  ros::Time out;
  out.fromSec(std::max(0.0, t));
  return out;
}

double to_seconds(const ros::Time& t) { return t.toSec(); }

tool::JointTrajectory to_engine(const trajectory_msgs::JointTrajectory& msg) {
  tool::JointTrajectory jt;
  jt.joint_names = msg.joint_names;
  jt.points.reserve(msg.points.size());
  for (const auto& p : msg.points)
    jt.points.push_back({p.time_from_start.toSec(), p.positions, p.velocities, p.accelerations});
  return jt;
}

geometry_msgs::Wrench to_wrench(const Vec3& force, const Vec3& torque) {
  geometry_msgs::Wrench w;
  w.force.x = force.x();
  w.force.y = force.y();
  w.force.z = force.z();
  w.torque.x = torque.x();
  w.torque.y = torque.y();
  w.torque.z = torque.z();
  return w;
}

void fill_particle_cloud(const ParticleState& state, sensor_msgs::PointCloud2& cloud) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < state.size(); ++i) n += state.active(i) ? 1 : 0;
  sensor_msgs::PointCloud2Modifier mod(cloud);
  mod.setPointCloud2Fields(5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32,
                           "z", 1, sensor_msgs::PointField::FLOAT32, "radius", 1, sensor_msgs::PointField::FLOAT32,
                           "speed", 1, sensor_msgs::PointField::FLOAT32);
  mod.resize(n);
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(n);
  cloud.is_dense = true;
  // One pass writing the packed record directly: the iterators per field cost several times
  // more at 50,000 points.
  std::uint8_t* out = cloud.data.data();
  const std::size_t stride = cloud.point_step;
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (!state.active(i)) continue;
    const float rec[5] = {static_cast<float>(state.position[i].x()), static_cast<float>(state.position[i].y()),
                          static_cast<float>(state.position[i].z()), static_cast<float>(state.radius[i]),
                          static_cast<float>(state.velocity[i].norm())};
    std::copy(reinterpret_cast<const std::uint8_t*>(rec), reinterpret_cast<const std::uint8_t*>(rec) + sizeof(rec),
              out);
    out += stride;
  }
}

void fill_particle_markers(const ParticleState& state, double max_speed, visualization_msgs::Marker& marker) {
  marker.type = visualization_msgs::Marker::SPHERE_LIST;
  marker.action = visualization_msgs::Marker::ADD;
  marker.pose.orientation.w = 1.0;
  marker.points.clear();
  marker.colors.clear();
  double sum_d = 0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (!state.active(i)) continue;
    geometry_msgs::Point p;
    p.x = state.position[i].x();
    p.y = state.position[i].y();
    p.z = state.position[i].z();
    marker.points.push_back(p);
    const double s = std::clamp(state.velocity[i].norm() / max_speed, 0.0, 1.0);
    std_msgs::ColorRGBA c;
    c.r = static_cast<float>(s);
    c.g = static_cast<float>(1.0 - std::abs(2.0 * s - 1.0));
    c.b = static_cast<float>(1.0 - s);
    c.a = 1.0f;
    marker.colors.push_back(c);
    sum_d += 2.0 * state.radius[i];
  }
  const double d = marker.points.empty() ? 0.01 : sum_d / static_cast<double>(marker.points.size());
  marker.scale.x = marker.scale.y = marker.scale.z = d;
}

}  // namespace soil_dem::ros_node
