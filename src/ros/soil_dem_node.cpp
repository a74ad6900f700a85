// soil_dem_node: the DEM dig as a ROS node (docs/ros-node.md). Exit status: 0 after a clean
// shutdown (Ctrl-C, rosnode kill, ~max_sim_time), 1 for a bad parameter or scene, 3 when a
// simulation guard stopped the run or the engine failed in a service handler (the log keeps
// everything written before), 4 when the log could not be closed.
#include <ros/ros.h>

#include "dig_adapter.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "soil_dem_node");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<soil_dem::ros_node::DigNode> node;
  try {
    node = std::make_unique<soil_dem::ros_node::DigNode>(nh, pnh, soil_dem::ros_node::load_node_params(nh, pnh));
  } catch (const soil_dem::ros_node::ParamError& e) {
    ROS_FATAL("soil_dem_node: bad parameter %s", e.what());
    return 1;
  } catch (const soil_dem::Error& e) {
    ROS_FATAL("soil_dem_node: %s", e.what());
    return 1;
  }
  const int status = node->run();
  node.reset();
  ros::shutdown();
  return status;
}
