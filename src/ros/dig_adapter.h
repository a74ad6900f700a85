// soil_dem_node's ROS wiring over session::DigSession: the command subscriber, the publishers,
// the services, the HDF5 log and the paced main loop. One thread: callbacks run between engine
// steps, so the session is never touched concurrently.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <exception>
#include <map>
#include <memory>
#include <string>

#include "node_params.h"
#include "soil_dem/StepSimulation.h"
#include "soil_dem/session/dig_log.h"
#include "soil_dem/session/dig_session.h"
#include "trajectory_msgs/JointTrajectory.h"

namespace soil_dem::ros_node {

// Set from the SIGINT / SIGTERM handler of soil_dem_node (async-signal-safe): the bed preparation
// and the main loop end as for ros::ok() turning false, but with rosconsole still up, so that the
// run's summary and the log's close are reported; ros::shutdown() comes after.
void request_stop();
bool stop_requested();
inline bool keep_running() { return ros::ok() && !stop_requested(); }

class DigNode {
 public:
  // Builds the session (prepares the bed) and opens the log. Throws Error / ParamError.
  DigNode(ros::NodeHandle nh, ros::NodeHandle pnh, NodeParams params);
  ~DigNode();

  // Runs until keep_running() turns false or ~max_sim_time is reached; closes the log. Returns the
  // process exit status (0, or 3 when a simulation guard stopped the run).
  int run();

 private:
  struct Schedule {
    double interval = 0;  // s of simulated time
    long next = 0;        // next due time is next * interval
    bool due(double t, double half_dt) const { return t + half_dt >= next * interval; }
    void advance(double t, double half_dt) {
      while (due(t, half_dt)) ++next;
    }
  };

  // Latched ~status: preparing, ready (prepared, paused before the first step), running, paused,
  // failed (an engine failure: the node exits with status 3) or stopped (clean shutdown).
  void set_status(const std::string& status);

  void on_command(const trajectory_msgs::JointTrajectory::ConstPtr& msg);
  // ROS_ERROR for a rejected command, at most once per cause per kRejectionLogPeriod of wall time
  // (a controller at hundreds of Hz repeating a bad command would flood /rosout otherwise); the
  // next report of a cause says how many were left out.
  void log_rejection(const std::string& why);
  bool on_pause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_resume(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_step(soil_dem::StepSimulation::Request& req, soil_dem::StepSimulation::Response& res);

  void step_once();
  // A service handler that hits an engine failure answers the call, keeps the exception here and
  // the main loop rethrows it (roscpp would swallow it in the handler): the node stops as when
  // the failure happens while running, with exit status 3.
  void fail_from_handler(const std::string& what);
  void rethrow_handler_failure();
  std::exception_ptr handler_failure_;
  // Publishes what is due at the current time (force_all: every topic now; force_log: the log
  // rows and frame too).
  void publish_due(bool force_all, bool force_log = false);
  void publish_clock();
  void publish_joint_states();
  void publish_wrench();
  void publish_fill();
  void publish_energy();
  void publish_particles();
  void publish_diagnostics();
  // ROS_WARN per joint that the URDF velocity limits saturated (or, not enforced, that was
  // commanded above them) since the last call; called once per kReportPeriod (2 s) of wall time.
  void report_limits();
  // ROS_WARN when particles left the domain since the last call (how many, through which face,
  // where), at the same period.
  void report_exits();
  void pace();
  void reanchor();
  void restart_schedules();

  ros::NodeHandle nh_, pnh_;
  NodeParams p_;
  std::unique_ptr<session::DigSession> session_;
  std::unique_ptr<session::DigLog> log_;
  std::string scene_text_;

  ros::Subscriber command_sub_;
  ros::Publisher clock_pub_, joint_pub_, wrench_pub_, wrench_world_pub_, fill_pub_, energy_pub_;
  ros::Publisher cloud_pub_, marker_pub_, diag_pub_, status_pub_;
  std::string status_;
  ros::ServiceServer pause_srv_, resume_srv_, reset_srv_, step_srv_;

  Schedule clock_s_, joint_s_, wrench_s_, fill_s_, energy_s_, log_frame_s_, log_series_s_;
  tool::WrenchAverager joint_average_;  // joint efforts since the last joint_states message
  bool paused_ = false;
  // Pacing: wall time and simulated time at the anchor.
  ros::WallTime anchor_wall_;
  double anchor_sim_ = 0;
  ros::WallTime next_viz_, next_diag_, next_paused_publish_, next_limit_report_;
  ros::WallTime run_start_wall_;
  double run_start_sim_ = 0;
  // Wall time spent paused (the run's real-time factor counts running time only).
  ros::WallTime paused_since_;
  double paused_wall_s_ = 0;
  double running_wall_seconds() const;
  // Diagnostics: since the last report.
  ros::WallTime diag_wall_;
  double diag_sim_ = 0;
  long diag_steps_ = 0;
  double step_seconds_ = 0;  // wall time inside engine steps
  long commands_ok_ = 0, commands_rejected_ = 0, commands_stop_ = 0;
  long limited_steps_ = 0;  // joint steps saturated to (or commanded above) a velocity limit, all joints
  std::string last_limited_;  // the last such report
  std::string last_exits_;    // the last report of particles leaving the domain
  std::string last_rejection_;
  struct RejectionCause {
    ros::WallTime last_logged;
    long unlogged = 0;  // rejections of this cause since it was last logged
  };
  std::map<std::string, RejectionCause> rejection_causes_;  // by the message without its numbers
};

}  // namespace soil_dem::ros_node
