// demo_trajectory_node: sends one dig cycle to soil_dem_node the way a controller node would,
// as a trajectory_msgs/JointTrajectory on the command topic. The cycle is the scene's own bucket
// trajectory (its `trajectory`, or its `arc` solved by inverse kinematics over the robot model).
//
// Parameters (private): ~scene (scene YAML, required), ~command_topic (default
// bucket_controller/command), ~delay (s of simulated time to wait after the first /clock,
// default 0.5), ~time_scale (stretches the waypoint times, default 1).
#include <ros/package.h>
#include <ros/ros.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/tool_setup.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "demo_trajectory");
  ros::NodeHandle nh, pnh("~");
  std::string scene_path, topic, urdf_xml, key;
  double delay = 0.5, time_scale = 1.0;
  pnh.param<std::string>("command_topic", topic, "bucket_controller/command");
  pnh.param("delay", delay, delay);
  pnh.param("time_scale", time_scale, time_scale);
  if (!pnh.getParam("scene", scene_path) || scene_path.empty()) {
    ROS_FATAL("demo_trajectory: bad parameter %s: required (path of the scene YAML file)",
              pnh.resolveName("scene").c_str());
    return 1;
  }
  if (!(delay >= 0) || !(time_scale > 0)) {
    ROS_FATAL("demo_trajectory: bad parameter: ~delay must be >= 0 and ~time_scale > 0");
    return 1;
  }
  trajectory_msgs::JointTrajectory msg;
  try {
    const soil_dem::scene::SceneConfig scene = soil_dem::scene::load_scene_file(scene_path);
    if (scene.tools.empty() || !std::holds_alternative<soil_dem::scene::RobotToolConfig>(scene.tools.front().source))
      throw soil_dem::Error(scene_path + ": tools: no robot tool");
    const auto& r = std::get<soil_dem::scene::RobotToolConfig>(scene.tools.front().source);
    soil_dem::tool::RobotModelOptions mo;
    mo.bucket_link = r.bucket_link;
    mo.load_collision_mesh = false;
    mo.package_root = ros::package::getPath("soil_dem");
    const soil_dem::tool::RobotModel model =
        nh.searchParam("robot_description", key) && nh.getParam(key, urdf_xml)
            ? soil_dem::tool::RobotModel::from_string(urdf_xml, key, mo)
            : soil_dem::tool::RobotModel::from_file(r.urdf, mo);
    const soil_dem::tool::JointTrajectory jt = soil_dem::tool::robot_tool_trajectory(r, model);
    msg.joint_names = jt.joint_names;
    for (const auto& p : jt.points) {
      trajectory_msgs::JointTrajectoryPoint q;
      q.positions = p.positions;
      for (double v : p.velocities) q.velocities.push_back(v / time_scale);
      for (double a : p.accelerations) q.accelerations.push_back(a / (time_scale * time_scale));
      q.time_from_start = ros::Duration(p.time_from_start * time_scale);
      msg.points.push_back(q);
    }
  } catch (const soil_dem::Error& e) {
    ROS_FATAL("demo_trajectory: %s", e.what());
    return 1;
  }
  ros::Publisher pub = nh.advertise<trajectory_msgs::JointTrajectory>(topic, 1, /*latch=*/true);
  // Wait for the simulator: its /clock and its subscription.
  while (ros::ok() && (pub.getNumSubscribers() == 0 || ros::Time::now().isZero())) ros::WallDuration(0.05).sleep();
  const ros::Time start = ros::Time::now() + ros::Duration(delay);
  while (ros::ok() && ros::Time::now() < start) ros::WallDuration(0.01).sleep();
  if (!ros::ok()) return 0;
  msg.header.stamp = ros::Time(0);  // "now" for the receiver
  pub.publish(msg);
  ROS_INFO("demo_trajectory: sent %zu waypoints over %.3g s on %s at t = %.3f s", msg.points.size(),
           msg.points.empty() ? 0.0 : msg.points.back().time_from_start.toSec(), pub.getTopic().c_str(),
           ros::Time::now().toSec());
  // Stay until shutdown so that the latched message stays available to a restarted simulator.
  ros::spin();
  return 0;
}
