// soil_dem_node: the DEM dig as a ROS node (docs/ros-node.md). Exit status: 0 after a clean
// shutdown (Ctrl-C, rosnode kill, ~max_sim_time), 1 for a bad parameter or scene, 3 when a
// simulation guard stopped the run or the engine failed in a service handler (the log keeps
// everything written before), 4 when the log could not be closed.
#include <ros/ros.h>

#include <csignal>
#include <cstdio>

#include "dig_adapter.h"
#include "soil_dem/core/memory_policy.h"
#include "soil_dem/core/openmp_policy.h"

namespace {

// SIGINT (Ctrl-C, roslaunch) and SIGTERM (roslaunch's escalation, docker stop, systemd) end the
// node the same way: the bed preparation or the main loop stops at its next check, the run's
// summary is logged, the HDF5 log closed and the session's private reset bed file removed. Not
// roscpp's own SIGINT handler: it shuts rosconsole down at once, so nothing after it is logged.
void on_stop_signal(int) { soil_dem::ros_node::request_stop(); }

}  // namespace

int main(int argc, char** argv) {
  // Before anything else: a re-execution restarts the program from here (core/openmp_policy.h).
  soil_dem::use_passive_openmp_wait(argv);
  soil_dem::return_large_blocks_to_the_system();
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  ros::init(argc, argv, "soil_dem_node", ros::init_options::NoSigintHandler);
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<soil_dem::ros_node::DigNode> node;
  try {
    node = std::make_unique<soil_dem::ros_node::DigNode>(nh, pnh, soil_dem::ros_node::load_node_params(nh, pnh));
  } catch (const soil_dem::Cancelled& e) {
    // After rosnode kill, roscpp has shut rosconsole down: ROS_INFO would print nothing.
    if (ros::ok()) ROS_INFO("soil_dem_node: shut down during the bed preparation (%s)", e.what());
    else std::fprintf(stderr, "soil_dem_node: shut down during the bed preparation (%s)\n", e.what());
    ros::shutdown();
    return 0;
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
