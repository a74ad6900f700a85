// Parameters of soil_dem_node (docs/ros-node.md lists them with units and defaults), read once at
// start-up and validated; a bad one is reported by name and the node exits non-zero.
#pragma once

#include <ros/node_handle.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace soil_dem::ros_node {

// A parameter that is missing, of the wrong type or out of range. what() names it.
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NodeParams {
  std::string scene;                       // ~scene: scene YAML path (required)
  std::vector<std::string> scene_overrides;  // ~scene_overrides: "key.path=value" (as soil_dem run --set)
  // ~preset: accurate | balanced | interactive | none (empty: the scene's simulation.preset). It
  // goes in as the first override, so ~scene_overrides still win over it.
  std::string preset;
  std::string urdf_xml;                    // robot_description, else the file ~urdf_file
  std::string urdf_source;                 // which of the two, for messages
  // How the robot was chosen, for the start-up log: robot_description wins over ~urdf_file, which
  // wins over the scene's robot.urdf.
  std::string urdf_choice;
  std::string bucket_link;                 // ~bucket_link (empty: the scene's)
  std::vector<std::string> initial_joint_names;  // ~initial_joint_positions: {joint: rad}
  std::vector<double> initial_joint_positions;
  std::string command_topic = "bucket_controller/command";  // ~command_topic
  // ~enforce_velocity_limits: saturate the followed motion to the URDF joint velocity limits
  // (false for studies: the time step then does not cover faster commands)
  bool enforce_velocity_limits = true;
  double max_start_delay = 60;     // s of simulated time, ~max_start_delay (0: no bound)
  bool use_sim_time = false;       // /use_sim_time as found at start-up (not a private parameter)
  double wrench_rate = 100;        // Hz of simulated time, ~wrench_rate
  bool publish_world_wrench = true;  // ~publish_world_wrench: also ~bucket_wrench_world
  double fill_rate = 10;           // Hz, ~fill_rate
  double energy_rate = 10;         // Hz, ~energy_rate
  double joint_state_rate = 50;    // Hz, ~joint_state_rate
  double clock_rate = 200;         // Hz, ~clock_rate: /clock publications per simulated second
  bool publish_clock = true;       // ~publish_clock: false for a second simulator on the same master
  double viz_rate = 10;            // Hz of wall-clock time, ~viz_rate (0: off)
  std::string viz_mode = "cloud";  // ~viz_mode: cloud | markers | both
  double viz_max_speed = 1.0;      // m/s, ~viz_max_speed: top of the marker colour scale
  double real_time_factor = 1.0;   // ~real_time_factor: 1 = real time, 0 = as fast as possible
  bool start_paused = false;       // ~start_paused
  double max_sim_time = 0;         // s, ~max_sim_time: stop cleanly there (0: run until shutdown)
  std::string log_file;            // ~log_file: HDF5 log path (empty: no log)
  double log_interval = 0.1;       // s, ~log_interval: particle frames
  double log_series_rate = 100;    // Hz, ~log_series_rate: joint/wrench/fill/energy rows
  int log_compression = 4;         // ~log_compression: gzip level 0-9
  double diagnostics_period = 1.0; // s of wall-clock time, ~diagnostics_period
  int threads = 0;                 // ~threads: engine threads (0: the scene's / OpenMP default)
  // Every parameter as read, "name=value", stored in the HDF5 log.
  std::vector<std::pair<std::string, std::string>> as_read;
};

// Reads the private parameters from `pnh` and robot_description from `nh` (searched upwards).
// Throws ParamError naming the parameter.
NodeParams load_node_params(const ros::NodeHandle& nh, const ros::NodeHandle& pnh);

}  // namespace soil_dem::ros_node
