// Conversions between the engine's types and ROS messages (no state, no node handles).
#pragma once

#include <geometry_msgs/Wrench.h>
#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/Marker.h>

#include "soil_dem/core/types.h"
#include "soil_dem/state/particle_state.h"
#include "soil_dem/tool/trajectory.h"

namespace soil_dem::ros_node {

// Simulated seconds <-> ros::Time (the node's clock starts at 0).
ros::Time to_ros_time(double t);
double to_seconds(const ros::Time& t);

// The message's joint names and waypoints (positions, and velocities / accelerations when given;
// efforts are ignored). Times are relative to the header stamp.
tool::JointTrajectory to_engine(const trajectory_msgs::JointTrajectory& msg);

geometry_msgs::Wrench to_wrench(const Vec3& force, const Vec3& torque);

// Active particles as a cloud with float32 fields x, y, z (m), radius (m), speed (m/s).
void fill_particle_cloud(const ParticleState& state, sensor_msgs::PointCloud2& cloud);
// Active particles as a SPHERE_LIST (one diameter: the mean) coloured by speed, blue (at rest) to
// red (at max_speed and above).
void fill_particle_markers(const ParticleState& state, double max_speed, visualization_msgs::Marker& marker);

}  // namespace soil_dem::ros_node
