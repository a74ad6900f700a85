// A dig driven live: the engine, the arm's kinematic model and a trajectory follower that accepts
// joint trajectories while the simulation runs, with the measurements a front end publishes
// (joint state, bucket pose, interval-averaged wrench, fill, work). The ROS node is a thin adapter
// over this class; it has no ROS dependency so its behaviour is tested without a master.
//
// Time: the session clock starts at 0 and never goes backwards, also across reset() (which
// re-prepares the bed and starts a new engine run at the current session time), so that the
// node's /clock stays monotonic.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/metrics/dig_metrics.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/tool/joint_limiter.h"
#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/trajectory_follower.h"
#include "soil_dem/tool/wrench_average.h"

namespace soil_dem::session {

struct DigSessionOptions {
  // Robot description: URDF text (e.g. the robot_description parameter). Empty: the URDF file of
  // the scene's robot tool.
  std::string urdf_xml;
  std::string urdf_source = "robot_description";  // names it in messages
  std::string urdf_base_dir;                        // relative mesh paths resolve against it
  std::string package_root;  // package:// root for mesh URIs (empty: RobotModel's search)
  std::string bucket_link;  // empty: the scene tool's bucket_link
  // Initial joint positions by name (joints not named take the scene trajectory's first waypoint,
  // or the middle of their limits). Checked against the limits.
  std::vector<std::string> initial_joint_names;
  std::vector<double> initial_joint_positions;
  int threads = 0;  // 0: the scene's value, then OpenMP's default
  // Saturate the followed motion to the URDF joint velocity limits (tool/joint_limiter.h), as
  // gazebo_ros_control's joint_limits_interface does. false (for studies): commands are followed
  // exactly however fast, and the time step, chosen for bucket speeds within the limits
  // (tool_speed_bound()), no longer covers the motion; commanded speeds above the limits are then
  // still reported by take_limit_report().
  bool enforce_velocity_limits = true;
  // s: a trajectory whose start time lies more than this after the session time is rejected (a
  // sender stamping with wall-clock time, ~1.7e9 s, would otherwise wait forever). 0: no bound.
  double max_start_delay = 60.0;
  // Reports the bed preparation's phases (core/progress.h); returning false cancels it: the
  // constructor then throws Cancelled (nothing is left behind). Empty: no reports.
  ProgressHook progress;
};

// Mean wrench on the bucket over an interval, about the bucket link origin, and the joint torques
// it induces. The wrench is the soil's load on the bucket (contact forces of the grains on it; no
// weight of the bucket or the arm, which are driven kinematically).
struct WrenchAverage {
  Vec3 force_world = Vec3::Zero();   // N
  Vec3 torque_world = Vec3::Zero();  // N m, about the bucket link origin
  Vec3 torque_world_origin = Vec3::Zero();  // N m, about the world frame's origin
  Vec3 force_body = Vec3::Zero();    // N, in the bucket frame
  Vec3 torque_body = Vec3::Zero();   // N m, in the bucket frame
  // N m (N for prismatic joints), one per joint in chain order: the mean over the interval of each
  // step's RobotModel::joint_torques (the torque the soil load exerts on the joint).
  Eigen::VectorXd joint_efforts;
  double duration = 0;               // s covered by the average (0: no step yet; then the current wrench)
};

// Particles that left the simulation domain (the engine removes them, generate/particle_generation
// and sim/simulation.h): how many, through which face, and where.
struct DomainExitReport {
  long particles = 0;  // spheres, a clump's members counted each
  long clumps = 0;     // of them, whole clumps (a clump leaves whole)
  // Per face of the domain box, in the order x-, x+, y-, y+, z-, z+ (kFaceNames): the face the
  // particle centre was farthest beyond when it was removed.
  std::array<long, 6> through_face{};
  static constexpr std::array<const char*, 6> kFaceNames{"x-", "x+", "y-", "y+", "z-", "z+"};
  // m, the box spanned by the particle centres where they were removed (empty: min > max).
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());
};

class DigSession {
 public:
  // Builds the scene (which must hold exactly one robot tool: it gives the tool's material,
  // sphero-radius, strike plane and wear; the URDF may be replaced by options.urdf_xml), holds
  // the arm at its initial position, prepares the bed as the scene asks (deposition,
  // undercompaction or radius expansion: generate/bed_preparation.h) and keeps it for reset(). Throws Error naming the scene key, URDF, link or joint.
  DigSession(scene::SceneConfig scene, DigSessionOptions options = {});
  ~DigSession();
  DigSession(const DigSession&) = delete;
  DigSession& operator=(const DigSession&) = delete;

  // One engine step (dt()). Throws SimulationError when a guard fires.
  void step();
  // Steps while time() + dt/2 < t.
  void advance_to(double t);

  double time() const;  // s, session time (monotonic)
  double dt() const { return sim_->dt(); }
  // s simulated by the bed preparation (deposition, or the scene's preparation method)
  double deposition_time() const { return deposition_time_; }
  // What the preparation measured (generate/bed_preparation.h), "" without one.
  const std::string& preparation_summary() const { return preparation_summary_; }
  long steps() const { return steps_; }  // engine steps over the whole session

  // Accepts a joint trajectory stamped at absolute session time start_time (the caller maps a
  // zero stamp to time()). Returns the number of past waypoints dropped. An empty trajectory stops
  // the arm where it is now (TrajectoryFollower). Throws Error (naming the joint or waypoint, or
  // both times for a start more than max_start_delay ahead) and keeps the current motion when it
  // is invalid.
  std::size_t command(const tool::JointTrajectory& trajectory, double start_time);

  // Re-prepares the bed (the particle state right after the first preparation; contact history
  // restarts from zero), puts the arm back at its initial position with no command, and starts a
  // new engine run at the current session time. Work and fill restart.
  void reset();

  const Simulation& simulation() const { return *sim_; }
  const tool::RobotModel& robot() const { return *robot_; }
  const ToolBody& bucket() const { return sim_->tools()[tool_index_]; }
  const std::string& world_frame() const { return robot_->base_link(); }

  // The followed joint state at time(): the commanded motion saturated to the URDF velocity limits
  // (DigSessionOptions::enforce_velocity_limits), what the bucket in the engine does.
  tool::JointState joint_state() const;
  // The commanded joint state at time() (the follower's, before the velocity limits).
  tool::JointState commanded_joint_state() const { return follower_.sample(time()); }
  // Joints saturated to (or, not enforcing, commanded above) their URDF velocity limit since the
  // last call: the front end warns with it (throttled by how often it asks).
  std::vector<tool::JointLimitReport> take_limit_report() { return limiter_.take_report(); }
  bool velocity_limits_enforced() const { return limiter_.enforced(); }
  Eigen::Isometry3d bucket_pose() const { return bucket().state().T_world_body; }
  // The current (last step's) wrench, and the mean since the last take_wrench_average() call,
  // which restarts the average.
  WrenchAverage current_wrench() const;
  WrenchAverage take_wrench_average();
  // Joint torques of the current (last step's) wrench at the joint position it acted at:
  // robot().joint_torques(joint_state().position, force_world, torque_world), N m or N, the torque
  // the soil load exerts on each joint (the actuator must counter it). Soil load only: the arm is
  // driven kinematically, so no link gravity or inertia. Zero before the first step of a run.
  const Eigen::VectorXd& joint_efforts() const { return efforts_; }
  // Fill of the bucket now (count, mass, solid and bulk volume, ratios). The bulk volume is a
  // voxel measurement (tens of ms): the result is cached per step.
  const tool::FillResult& fill() const;
  double work() const { return bucket().work; }  // J, by the bucket on the soil since the run began
  double bucket_power() const;  // W, F.v + tau.omega of the bucket on the soil now
  // work() per excavated solid volume (J/m^3); NaN with an empty fill.
  double energy_per_solid_volume() const;
  // The dig figures of the current run (since the start or the last reset(); metrics/dig_metrics.h):
  // what the node logs at shutdown and scripts/soil_dem_log.py prints.
  metrics::DigFigures dig_figures() const { return metrics_.figures(work(), fill()); }

  // Particles that left the domain during the steps since the last call (not those lost during
  // the bed preparation), and restarts the report; the front end warns with it.
  DomainExitReport take_exit_report();
  // Particles that left the domain in the steps of the whole session (resets included).
  long particles_left() const { return particles_left_; }
  // m, the domain box (scene `domain`).
  Vec3 domain_min() const;
  Vec3 domain_max() const;

  const tool::TrajectoryFollower& follower() const { return follower_; }
  // m/s, the bound on the bucket's point speed the time step was chosen for (0: none known).
  double tool_speed_bound() const { return tool_speed_bound_; }
  const Eigen::VectorXd& initial_position() const { return initial_q_; }
  // The URDF the arm was built from (the text given, or the scene's file read), and where it came
  // from (DigSessionOptions::urdf_source, or the file's path): the log keeps both.
  const std::string& urdf_text() const { return urdf_text_; }
  const std::string& urdf_source() const { return robot_->source(); }

 private:
  void build_run(bool prepare);
  void note_exits();
  ToolState tool_state(double engine_time);

  scene::SceneConfig scene_;          // without its tools (the session adds the bucket)
  scene::ToolConfig tool_cfg_;
  DigSessionOptions options_;
  std::unique_ptr<tool::RobotModel> robot_;
  Eigen::VectorXd initial_q_;
  std::string urdf_text_;
  tool::TrajectoryFollower follower_;
  // Between the follower and the bucket: advanced by the engine's calls to the tool driver, once
  // per step and forward in time.
  tool::JointLimiter limiter_;
  std::unique_ptr<Simulation> sim_;
  std::size_t tool_index_ = 0;
  // The prepared bed (particles, clumps, bonds, contact history), saved once after preparation
  // to a private temporary HDF5 bed file that reset() reloads; removed with the session.
  std::string prepared_bed_file_;
  double time_offset_ = 0;   // s, session time at the start of the current engine run
  // m/s, the fastest a bucket point can move within the URDF velocity limits (0 when a joint has
  // none): the critical step counts it as a moving wall's speed.
  double tool_speed_bound_ = 0;
  double deposition_time_ = 0;
  std::string preparation_summary_;
  long steps_ = 0;
  tool::WrenchAverager average_;
  Eigen::VectorXd efforts_;  // N m or N, of the last step's wrench
  metrics::DigMetrics metrics_;
  // Exits: which particles were already removed (by index), the engine's count then, the report.
  std::vector<bool> removed_seen_;
  long removed_count_seen_ = 0;
  long clumps_removed_seen_ = 0;
  long particles_left_ = 0;
  DomainExitReport exits_;
  mutable long fill_step_ = -1;  // steps_ at which fill_ was measured
  mutable tool::FillResult fill_;
};

}  // namespace soil_dem::session
