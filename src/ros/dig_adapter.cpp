#include "dig_adapter.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/package.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <visualization_msgs/Marker.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>

#include "msg_conversions.h"
#include "soil_dem/BucketFill.h"
#include "soil_dem/DigEnergy.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem::ros_node {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string fmt(double v, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

std::string fmt_vec(const Vec3& v) { return "[" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]"; }

constexpr double kRejectionLogPeriod = 1.0;    // s of wall time, per cause
constexpr std::size_t kMaxRejectionCauses = 64;
constexpr uint32_t kCommandQueue = 1000;       // messages
constexpr double kPreparationLogPeriod = 5.0;  // s of wall time between bed preparation reports
constexpr double kReportPeriod = 2.0;          // s of wall time between velocity-limit / lost-particle warnings

volatile std::sig_atomic_t g_stop = 0;  // set by the node's signal handler

// The kind of a rejection: its message without digits, so that the same fault in successive
// commands (whose times and values differ) is one cause, while another joint or check is another.
std::string rejection_cause(const std::string& why) {
  std::string key;
  for (char c : why)
    if (c < '0' || c > '9') key += c;
  return key;
}

}  // namespace

void request_stop() { g_stop = 1; }
bool stop_requested() { return g_stop != 0; }

DigNode::DigNode(ros::NodeHandle nh, ros::NodeHandle pnh, NodeParams params)
    : nh_(nh), pnh_(pnh), p_(std::move(params)) {
  // Advertised first, latched, so that a controller started with the simulator knows from the
  // topic (not from the log) when the bed is ready and when to begin.
  status_pub_ = pnh_.advertise<std_msgs::String>("status", 1, true);
  set_status("preparing");
  scene::SceneConfig scene;
  try {
    scene = scene::load_scene_file(p_.scene, p_.scene_overrides);
  } catch (...) {
    set_status("failed");
    throw;
  }
  scene_text_ = read_text(p_.scene);
  session::DigSessionOptions o;
  o.urdf_xml = p_.urdf_xml;
  o.urdf_source = p_.urdf_source;
  o.package_root = ros::package::getPath("soil_dem");
  o.bucket_link = p_.bucket_link;
  o.initial_joint_names = p_.initial_joint_names;
  o.initial_joint_positions = p_.initial_joint_positions;
  o.threads = p_.threads;
  o.enforce_velocity_limits = p_.enforce_velocity_limits;
  o.max_start_delay = p_.max_start_delay;
  // The bed preparation takes minutes on large beds: say how far it is, every few seconds, and
  // stop it when the node is asked to (Ctrl-C, SIGTERM, rosnode kill): it checks at every
  // deposition check interval.
  struct PreparationLog {
    std::string phase;
    ros::WallTime phase_start, last;
  };
  auto prep = std::make_shared<PreparationLog>();
  o.progress = [prep](const PhaseProgress& pr) {
    const ros::WallTime now = ros::WallTime::now();
    if (pr.phase != prep->phase) {
      prep->phase = pr.phase;
      prep->phase_start = now;
      prep->last = ros::WallTime();  // the first report of a phase at once
    }
    if ((now - prep->last).toSec() >= kPreparationLogPeriod) {
      prep->last = now;
      ROS_INFO("soil_dem_node: preparing the bed: %s",
               format_progress(pr, (now - prep->phase_start).toSec()).c_str());
    }
    return keep_running();
  };
  ROS_INFO("soil_dem_node: preparing scene '%s' (%s)", scene.name.c_str(), p_.scene.c_str());
  const ros::WallTime t0 = ros::WallTime::now();
  try {
    session_ = std::make_unique<session::DigSession>(std::move(scene), o);
  } catch (const Cancelled&) {
    set_status("stopped");
    throw;
  } catch (...) {
    set_status("failed");
    throw;
  }
  const auto& sim = session_->simulation();
  ROS_INFO("soil_dem_node: %zu particles, dt %.4g s (critical %.4g s: %s), %d threads; bed prepared in %.4g s of "
           "simulated time (%.3g s wall); world frame '%s', bucket link '%s'",
           sim.particles().size(), sim.dt(), sim.time_step().critical, sim.time_step().critical_source.c_str(),
           sim.threads(), session_->deposition_time(), (ros::WallTime::now() - t0).toSec(),
           session_->world_frame().c_str(), session_->robot().bucket_link().c_str());
  // The node stamps everything with the simulated time it publishes on /clock; a controller that
  // is not on that clock stamps its commands with the wall clock (~1.7e9 s) and they never start.
  if (!p_.use_sim_time)
    ROS_WARN("soil_dem_node: /use_sim_time is not true: nodes started with it unset stamp with wall-clock time "
             "(about %.3g s) while this node's time is the simulated /clock (from 0 s); commands stamped so %s "
             "(send a zero stamp for \"now\", or set /use_sim_time true before starting the controllers)",
             ros::WallTime::now().toSec(),
             p_.max_start_delay > 0
                 ? ("are rejected as starting more than ~max_start_delay = " + fmt(p_.max_start_delay) + " s ahead").c_str()
                 : "wait for that time (~max_start_delay is 0: no bound)");
  if (!p_.enforce_velocity_limits)
    ROS_WARN("soil_dem_node: ~enforce_velocity_limits is false: commands are followed however fast, but the time step "
             "was chosen for bucket point speeds up to %.3g m/s (the URDF joint velocity limits); a faster motion is "
             "not covered by it (contacts may be missed or blow up)",
             session_->tool_speed_bound());
  ROS_INFO("soil_dem_node: robot '%s' from %s: %s", session_->robot().name().c_str(), p_.urdf_choice.c_str(),
           session_->urdf_source().c_str());
  std::istringstream preparation(session_->preparation_summary());
  for (std::string line; std::getline(preparation, line);) ROS_INFO("soil_dem_node: %s", line.c_str());
  if (!p_.log_file.empty()) {
    try {
      session::DigLogOptions log_options;
      log_options.compression = p_.log_compression;
      log_options.frame_interval = p_.log_interval;
      log_options.series_interval = 1.0 / p_.log_series_rate;
      log_options.parameters = p_.as_read;
      log_options.scene_text = scene_text_;
      log_ = std::make_unique<session::DigLog>(p_.log_file, *session_, log_options);
    } catch (...) {
      set_status("failed");
      throw;
    }
    ROS_INFO("soil_dem_node: logging to %s (frames every %.4g s, XDMF sidecar %s)", log_->path().c_str(),
             p_.log_interval, log_->xdmf_path().c_str());
  }

  // /clock is absolute: two simulators on one master would interleave their times.
  if (p_.publish_clock) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  joint_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
  wrench_pub_ = pnh_.advertise<geometry_msgs::WrenchStamped>("bucket_wrench", 10);
  if (p_.publish_world_wrench) wrench_world_pub_ = pnh_.advertise<geometry_msgs::WrenchStamped>("bucket_wrench_world", 10);
  fill_pub_ = pnh_.advertise<soil_dem::BucketFill>("bucket_fill", 10);
  energy_pub_ = pnh_.advertise<soil_dem::DigEnergy>("dig_energy", 10);
  if (p_.viz_rate > 0 && p_.viz_mode != "markers") cloud_pub_ = pnh_.advertise<sensor_msgs::PointCloud2>("particles", 1);
  if (p_.viz_rate > 0 && p_.viz_mode != "cloud")
    marker_pub_ = pnh_.advertise<visualization_msgs::Marker>("particle_markers", 1);
  diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  // Callbacks run between engine steps: a controller's burst (a 100 Hz stream catching up after a
  // hiccup) must not overflow the queue, where roscpp would drop commands without a word.
  command_sub_ = nh_.subscribe(p_.command_topic, kCommandQueue, &DigNode::on_command, this);
  pause_srv_ = pnh_.advertiseService("pause", &DigNode::on_pause, this);
  resume_srv_ = pnh_.advertiseService("resume", &DigNode::on_resume, this);
  reset_srv_ = pnh_.advertiseService("reset", &DigNode::on_reset, this);
  step_srv_ = pnh_.advertiseService("step", &DigNode::on_step, this);

  clock_s_.interval = 1.0 / p_.clock_rate;
  joint_s_.interval = 1.0 / p_.joint_state_rate;
  wrench_s_.interval = 1.0 / p_.wrench_rate;
  fill_s_.interval = 1.0 / p_.fill_rate;
  energy_s_.interval = 1.0 / p_.energy_rate;
  log_frame_s_.interval = p_.log_interval;
  log_series_s_.interval = 1.0 / p_.log_series_rate;
  paused_ = p_.start_paused;
  ROS_INFO("soil_dem_node: following %s on '%s' (joints: %s); real-time factor %s%s",
           "trajectory_msgs/JointTrajectory", command_sub_.getTopic().c_str(),
           [&] {
             std::string j;
             for (const auto& n : session_->robot().joint_names()) j += (j.empty() ? "" : ", ") + n;
             return j;
           }().c_str(),
           p_.real_time_factor > 0 ? fmt(p_.real_time_factor).c_str() : "unlimited",
           paused_ ? "; paused (call ~resume or ~step)" : "");
}

DigNode::~DigNode() {
  if (log_) {
    try {
      log_->close();
    } catch (const std::exception& e) {
      ROS_ERROR("soil_dem_node: closing the log: %s", e.what());
    }
  }
}

// Controllers stream commands at their own rate: acceptance is ROS_DEBUG (counted in
// /diagnostics), a stop that ends a motion is ROS_INFO, rejections are ROS_ERROR per cause.
void DigNode::on_command(const trajectory_msgs::JointTrajectory::ConstPtr& msg) {
  const double now = session_->time();
  const double start = msg->header.stamp.isZero() ? now : to_seconds(msg->header.stamp);
  const bool was_moving = session_->follower().end_time() > now;
  try {
    const std::size_t dropped = session_->command(to_engine(*msg), start);
    ++commands_ok_;
    if (msg->points.empty()) {
      ++commands_stop_;
      const tool::JointState s = session_->joint_state();
      std::string q;
      for (Eigen::Index j = 0; j < s.position.size(); ++j) q += (j ? ", " : "") + fmt(s.position[j], 6);
      if (was_moving)
        ROS_INFO("soil_dem_node: empty trajectory at t = %.4f s: stopped, holding [%s] rad", now, q.c_str());
      else
        ROS_DEBUG("soil_dem_node: empty trajectory at t = %.4f s: holding [%s] rad", now, q.c_str());
      return;
    }
    ROS_DEBUG("soil_dem_node: trajectory with %zu waypoints accepted at t = %.4f s, starting at %.4f s%s",
              msg->points.size(), now, std::max(start, now),
              dropped ? (", " + std::to_string(dropped) + " waypoint(s) in the past dropped").c_str() : "");
  } catch (const Error& e) {
    ++commands_rejected_;
    last_rejection_ = e.what();
    log_rejection(e.what());
  }
}

void DigNode::set_status(const std::string& status) {
  if (status == status_) return;
  status_ = status;
  std_msgs::String m;
  m.data = status;
  status_pub_.publish(m);
  ROS_DEBUG("soil_dem_node: status %s", status.c_str());
}

void DigNode::log_rejection(const std::string& why) {
  const ros::WallTime now = ros::WallTime::now();
  const std::string key = rejection_cause(why);
  auto it = rejection_causes_.find(key);
  if (it == rejection_causes_.end()) {
    if (rejection_causes_.size() >= kMaxRejectionCauses) rejection_causes_.clear();  // bounded memory
    it = rejection_causes_.emplace(key, RejectionCause{}).first;
  } else if ((now - it->second.last_logged).toSec() < kRejectionLogPeriod) {
    ++it->second.unlogged;
    return;
  }
  const long unlogged = it->second.unlogged;
  it->second = RejectionCause{now, 0};
  ROS_ERROR("soil_dem_node: trajectory rejected (the arm keeps its current motion): %s%s", why.c_str(),
            unlogged ? (" (" + std::to_string(unlogged) + " more of this kind since its last report, not logged)").c_str()
                     : "");
}

double DigNode::running_wall_seconds() const {
  const ros::WallTime now = ros::WallTime::now();
  double paused = paused_wall_s_;
  if (paused_) paused += (now - std::max(paused_since_, run_start_wall_)).toSec();
  return std::max(0.0, (now - run_start_wall_).toSec() - paused);
}

bool DigNode::on_pause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (!paused_) paused_since_ = ros::WallTime::now();
  paused_ = true;
  set_status("paused");
  res.success = true;
  res.message = "paused at t = " + fmt(session_->time(), 9) + " s";
  ROS_INFO("soil_dem_node: %s", res.message.c_str());
  return true;
}

bool DigNode::on_resume(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (paused_) paused_wall_s_ += (ros::WallTime::now() - std::max(paused_since_, run_start_wall_)).toSec();
  paused_ = false;
  set_status("running");
  reanchor();
  res.success = true;
  res.message = "running from t = " + fmt(session_->time(), 9) + " s";
  ROS_INFO("soil_dem_node: %s", res.message.c_str());
  return true;
}

bool DigNode::on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  try {
    session_->reset();
    if (log_) log_->append_reset();
    joint_average_.reset();
    reanchor();
    publish_due(true);
    res.success = true;
    res.message = "bed restored, arm at its initial position, t = " + fmt(session_->time(), 9) + " s";
    ROS_INFO("soil_dem_node: reset: %s", res.message.c_str());
  } catch (const std::exception& e) {
    res.success = false;
    res.message = std::string("reset failed, the node stops: ") + e.what();
    fail_from_handler("~reset");
  }
  return true;
}

bool DigNode::on_step(soil_dem::StepSimulation::Request& req, soil_dem::StepSimulation::Response& res) {
  if (!paused_) {
    res.success = false;
    res.message = "the simulation is running: call ~pause first";
    res.time = session_->time();
    return true;
  }
  try {
    const ros::WallTime begun = ros::WallTime::now();
    for (std::uint32_t k = 0; k < req.steps && keep_running(); ++k) {
      step_once();
      publish_due(false);
    }
    paused_wall_s_ -= (ros::WallTime::now() - begun).toSec();  // stepping is running time
    // Everything at the reached time, so that the caller sees the clock and the state it asked for.
    publish_due(true);
    res.success = true;
    res.message = "advanced " + std::to_string(req.steps) + " steps";
  } catch (const std::exception& e) {
    res.success = false;
    res.message = std::string("the simulation stopped, the node stops: ") + e.what();
    fail_from_handler("~step");
  }
  res.time = session_->time();
  return true;
}

void DigNode::fail_from_handler(const std::string& what) {
  ROS_ERROR("soil_dem_node: %s failed; stopping", what.c_str());
  if (!handler_failure_) handler_failure_ = std::current_exception();
}

void DigNode::rethrow_handler_failure() {
  if (handler_failure_) std::rethrow_exception(std::exchange(handler_failure_, nullptr));
}

void DigNode::step_once() {
  const ros::WallTime t0 = ros::WallTime::now();
  session_->step();
  step_seconds_ += (ros::WallTime::now() - t0).toSec();
  ++diag_steps_;
  const ToolBody& b = session_->bucket();
  if (log_) log_->accumulate();
  joint_average_.add(b.force_world, b.torque_world, b.state().T_world_body, session_->dt(), session_->joint_efforts());
}

void DigNode::publish_due(bool force_all, bool force_log) {
  const double t = session_->time();
  const double h = 0.5 * session_->dt();
  if (force_all || clock_s_.due(t, h)) publish_clock(), clock_s_.advance(t, h);
  if (force_all || joint_s_.due(t, h)) publish_joint_states(), joint_s_.advance(t, h);
  if (force_all || wrench_s_.due(t, h)) publish_wrench(), wrench_s_.advance(t, h);
  if (force_all || fill_s_.due(t, h)) publish_fill(), fill_s_.advance(t, h);
  if (force_all || energy_s_.due(t, h)) publish_energy(), energy_s_.advance(t, h);
  if (log_ && (force_log || log_series_s_.due(t, h))) log_->append(), log_series_s_.advance(t, h);
  if (log_ && (force_log || log_frame_s_.due(t, h))) log_->write_frame(), log_frame_s_.advance(t, h);
}

void DigNode::publish_clock() {
  if (!clock_pub_) return;
  rosgraph_msgs::Clock c;
  c.clock = to_ros_time(session_->time());
  clock_pub_.publish(c);
}

void DigNode::publish_joint_states() {
  const tool::JointState s = session_->joint_state();
  sensor_msgs::JointState m;
  m.header.stamp = to_ros_time(session_->time());
  m.name = session_->robot().joint_names();
  m.position.assign(s.position.data(), s.position.data() + s.position.size());
  m.velocity.assign(s.velocity.data(), s.velocity.data() + s.velocity.size());
  // Mean over the steps since the previous message, as ~bucket_wrench is over its interval (a
  // single step's DEM wrench is contact noise); without steps since (paused), the current one.
  const Eigen::VectorXd effort =
      joint_average_.duration() > 0 ? joint_average_.mean_joint_torques() : session_->joint_efforts();
  joint_average_.reset();
  m.effort.assign(effort.data(), effort.data() + effort.size());
  joint_pub_.publish(m);
}

void DigNode::publish_wrench() {
  const session::WrenchAverage w = session_->take_wrench_average();
  geometry_msgs::WrenchStamped m;
  // A mean over the interval belongs to its middle (a filter reading the stamp as the sample's
  // time would otherwise lag the load by half an interval); without steps since (paused), now.
  m.header.stamp = to_ros_time(std::max(0.0, session_->time() - 0.5 * w.duration));
  m.header.frame_id = session_->robot().bucket_link();
  m.wrench = to_wrench(w.force_body, w.torque_body);
  wrench_pub_.publish(m);
  if (wrench_world_pub_) {
    // The torque about the world frame's origin (a wrench in a frame is taken about its origin).
    m.header.frame_id = session_->world_frame();
    m.wrench = to_wrench(w.force_world, w.torque_world_origin);
    wrench_world_pub_.publish(m);
  }
}

void DigNode::publish_fill() {
  const tool::FillResult& f = session_->fill();
  soil_dem::BucketFill m;
  m.header.stamp = to_ros_time(session_->time());
  m.header.frame_id = session_->robot().bucket_link();
  m.particle_count = f.count;
  m.mass = f.mass;
  m.solid_volume = f.solid_volume;
  m.bulk_volume = f.bulk_volume;
  m.fill_ratio_struck = f.ratio_struck;
  m.fill_ratio_heaped = f.ratio_heaped;
  fill_pub_.publish(m);
}

void DigNode::publish_energy() {
  const tool::FillResult& f = session_->fill();
  soil_dem::DigEnergy m;
  m.header.stamp = to_ros_time(session_->time());
  m.work = session_->work();
  m.power = session_->bucket_power();
  m.excavated_solid_volume = f.solid_volume;
  m.energy_per_solid_volume = session_->energy_per_solid_volume();
  m.energy_per_bulk_volume =
      f.bulk_volume > 0 ? m.work / f.bulk_volume : std::numeric_limits<double>::quiet_NaN();
  energy_pub_.publish(m);
}

void DigNode::publish_particles() {
  const bool cloud = cloud_pub_ && cloud_pub_.getNumSubscribers() > 0;
  const bool markers = marker_pub_ && marker_pub_.getNumSubscribers() > 0;
  if (!cloud && !markers) return;  // nothing is built for nobody
  const ros::Time stamp = to_ros_time(session_->time());
  if (cloud) {
    sensor_msgs::PointCloud2Ptr m(new sensor_msgs::PointCloud2);
    m->header.stamp = stamp;
    m->header.frame_id = session_->world_frame();
    fill_particle_cloud(session_->simulation().particles(), *m);
    cloud_pub_.publish(m);
  }
  if (markers) {
    visualization_msgs::MarkerPtr m(new visualization_msgs::Marker);
    m->header.stamp = stamp;
    m->header.frame_id = session_->world_frame();
    m->ns = "soil_dem_particles";
    fill_particle_markers(session_->simulation().particles(), p_.viz_max_speed, *m);
    marker_pub_.publish(m);
  }
}

void DigNode::publish_diagnostics() {
  const ros::WallTime now = ros::WallTime::now();
  const double wall = (now - diag_wall_).toSec();
  const double sim = session_->time() - diag_sim_;
  const double rtf = wall > 0 ? sim / wall : 0;
  const double step_ms = diag_steps_ > 0 ? 1e3 * step_seconds_ / static_cast<double>(diag_steps_) : 0;
  const ContactStats cs = session_->simulation().contact_stats();
  const std::size_t particles = session_->simulation().particles().size() - session_->simulation().removed_particles();
  ROS_INFO("soil_dem_node: t = %.3f s, real-time factor %.3g%s, %zu particles, %ld contacts (+%zu bucket), step "
           "%.3g ms",
           session_->time(), rtf, paused_ ? " (paused)" : "", particles, cs.contacts, session_->bucket().contacts.size(),
           step_ms);
  diagnostic_msgs::DiagnosticArray arr;
  arr.header.stamp = to_ros_time(session_->time());
  diagnostic_msgs::DiagnosticStatus st;
  // Named by the node's full name: two simulators on one master report apart.
  st.name = ros::this_node::getName() + ": simulation";
  st.hardware_id = "soil_dem";
  const bool slow = !paused_ && p_.real_time_factor > 0 && rtf < 0.9 * p_.real_time_factor;
  st.level = slow ? diagnostic_msgs::DiagnosticStatus::WARN : diagnostic_msgs::DiagnosticStatus::OK;
  st.message = paused_ ? "paused" : slow ? "slower than the requested real-time factor" : "running";
  auto kv = [&](const std::string& k, const std::string& v) {
    diagnostic_msgs::KeyValue x;
    x.key = k;
    x.value = v;
    st.values.push_back(x);
  };
  kv("simulated time (s)", fmt(session_->time(), 9));
  kv("real-time factor", fmt(rtf));
  kv("requested real-time factor", fmt(p_.real_time_factor));
  kv("particles", std::to_string(particles));
  kv("contacts", std::to_string(cs.contacts));
  kv("bucket contacts", std::to_string(session_->bucket().contacts.size()));
  kv("step time (ms)", fmt(step_ms));
  kv("time step (s)", fmt(session_->dt()));
  kv("trajectories accepted", std::to_string(commands_ok_));
  kv("trajectories rejected", std::to_string(commands_rejected_));
  kv("stops (empty trajectories, counted as accepted)", std::to_string(commands_stop_));
  kv("last rejection", last_rejection_.empty() ? "none" : last_rejection_);
  kv("particles that left the domain", std::to_string(session_->particles_left()));
  kv("last lost-particle report", last_exits_.empty() ? "none" : last_exits_);
  kv("velocity limits", session_->velocity_limits_enforced() ? "enforced (URDF)" : "not enforced");
  kv("joint steps at or above a velocity limit", std::to_string(limited_steps_));
  kv("last velocity-limit report", last_limited_.empty() ? "none" : last_limited_);
  arr.status.push_back(st);
  diag_pub_.publish(arr);
  diag_wall_ = now;
  diag_sim_ = session_->time();
  diag_steps_ = 0;
  step_seconds_ = 0;
}

void DigNode::report_limits() {
  for (const tool::JointLimitReport& r : session_->take_limit_report()) {
    limited_steps_ += r.saturated_steps;
    const double seconds = static_cast<double>(r.saturated_steps) * session_->dt();
    std::ostringstream os;
    os << "joint '" << r.joint << "' commanded at up to " << fmt(r.asked_speed) << " rad/s, URDF velocity limit "
       << fmt(r.allowed_speed) << " rad/s";
    if (session_->velocity_limits_enforced())
      os << ": followed at the limit for " << fmt(seconds) << " s of simulated time since the last report (lagging "
         << "the command by up to " << fmt(r.max_lag) << " rad)";
    else
      os << ": followed as commanded for " << fmt(seconds) << " s (~enforce_velocity_limits is false); the time "
         << "step, chosen for bucket point speeds up to " << fmt(session_->tool_speed_bound())
         << " m/s, does not cover this motion";
    last_limited_ = os.str();
    ROS_WARN("soil_dem_node: %s", last_limited_.c_str());
  }
}

void DigNode::report_exits() {
  const session::DomainExitReport r = session_->take_exit_report();
  if (r.particles == 0) return;
  std::ostringstream os;
  os << r.particles << " particle(s)";
  if (r.clumps > 0) os << " (" << r.clumps << " whole clump(s))";
  os << " left the domain " << fmt_vec(session_->domain_min()) << " - " << fmt_vec(session_->domain_max())
     << " m since the last report, through";
  bool first = true;
  for (std::size_t f = 0; f < r.through_face.size(); ++f) {
    if (r.through_face[f] == 0) continue;
    os << (first ? " " : ", ") << session::DomainExitReport::kFaceNames[f] << ": " << r.through_face[f];
    first = false;
  }
  os << "; removed at centres within " << fmt_vec(r.min) << " - " << fmt_vec(r.max) << " m; "
     << session_->particles_left() << " in all since start-up";
  last_exits_ = os.str();
  ROS_WARN("soil_dem_node: %s", last_exits_.c_str());
}

void DigNode::reanchor() {
  anchor_wall_ = ros::WallTime::now();
  anchor_sim_ = session_->time();
}

void DigNode::pace() {
  if (p_.real_time_factor <= 0) return;
  const ros::WallTime target = anchor_wall_ + ros::WallDuration((session_->time() - anchor_sim_) / p_.real_time_factor);
  const ros::WallTime now = ros::WallTime::now();
  if (target > now) {
    // Sleep in short slices so that commands and services stay responsive.
    const double ahead = (target - now).toSec();
    if (ahead > 1e-3) ros::WallDuration(std::min(ahead, 0.01)).sleep();
  } else if ((now - target).toSec() > 1.0) {
    // Far behind (the physics is slower than asked): do not try to catch up in a burst.
    reanchor();
  }
}

int DigNode::run() {
  reanchor();
  run_start_wall_ = ros::WallTime::now();
  run_start_sim_ = session_->time();
  diag_wall_ = ros::WallTime::now();
  diag_sim_ = session_->time();
  next_viz_ = next_diag_ = next_limit_report_ = ros::WallTime::now();
  publish_due(true, true);
  set_status(paused_ ? "ready" : "running");
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  int status = 0;
  try {
    while (keep_running()) {
      queue->callAvailable();
      rethrow_handler_failure();
      if (p_.max_sim_time > 0 && session_->time() + 0.5 * session_->dt() >= p_.max_sim_time) {
        ROS_INFO("soil_dem_node: reached ~max_sim_time = %.4g s", p_.max_sim_time);
        break;
      }
      if (paused_) {
        queue->callAvailable(ros::WallDuration(0.01));
        rethrow_handler_failure();
        // A paused simulator still answers for its state: late subscribers (rviz,
        // robot_state_publisher) get the clock and the joints at a low wall-clock rate.
        const ros::WallTime w = ros::WallTime::now();
        if (w >= next_paused_publish_) {
          publish_clock();
          publish_joint_states();
          next_paused_publish_ = w + ros::WallDuration(0.1);
        }
      } else {
        // Steps until the next real-time target; pace() sleeps when ahead.
        step_once();
        publish_due(false);
        pace();
      }
      const ros::WallTime now = ros::WallTime::now();
      if (p_.viz_rate > 0 && now >= next_viz_) {
        publish_particles();
        next_viz_ = now + ros::WallDuration(1.0 / p_.viz_rate);
      }
      if (now >= next_limit_report_) {
        report_limits();
        report_exits();
        next_limit_report_ = now + ros::WallDuration(kReportPeriod);
      }
      if (now >= next_diag_) {
        if (now > diag_wall_) publish_diagnostics();
        next_diag_ = now + ros::WallDuration(p_.diagnostics_period);
      }
    }
    if (stop_requested()) ROS_INFO("soil_dem_node: SIGINT or SIGTERM at t = %.4f s: stopping", session_->time());
    publish_due(true, true);
  } catch (const SimulationError& e) {
    ROS_FATAL("soil_dem_node: the simulation stopped: %s", e.what());
    status = 3;
  } catch (const Error& e) {
    ROS_FATAL("soil_dem_node: %s", e.what());
    status = 3;
  } catch (const std::exception& e) {  // e.g. HDF5 or allocation failures inside a handler
    ROS_FATAL("soil_dem_node: %s", e.what());
    status = 3;
  }
  set_status(status ? "failed" : "stopped");
  // The run in one line (make demo reads it back from the log).
  const double wall = (ros::WallTime::now() - run_start_wall_).toSec();
  const double running = running_wall_seconds();
  const double simulated = session_->time() - run_start_sim_;
  // Steps taken while paused (~step) count as simulated time and their wall time as running.
  const double rtf = running > 0 ? simulated / running : 0;
  ROS_INFO("soil_dem_node: simulated %.4g s in %.4g s of wall-clock time, %.4g s of it running (real-time factor "
           "%.3g, %ld steps); bucket work %.5g J, fill %ld particles %.4g kg",
           simulated, wall, running, rtf, session_->steps(), session_->work(), session_->fill().count,
           session_->fill().mass);
  if (log_) {
    try {
      log_->set_attribute("run_wall_time_s", fmt(wall, 9));
      log_->set_attribute("run_running_wall_time_s", fmt(running, 9));
      log_->set_attribute("run_simulated_time_s", fmt(simulated, 9));
      log_->set_attribute("run_real_time_factor", fmt(rtf, 6));
      log_->set_attribute("run_requested_real_time_factor", fmt(p_.real_time_factor, 6));
      log_->set_attribute("run_threads", std::to_string(session_->simulation().threads()));
      // The dig figures, computed once in the engine (metrics/dig_metrics.h): the script reads them.
      for (const auto& [name, value] : session_->dig_figures().named())
        log_->set_attribute("dig:" + name, fmt(value, 9));
      log_->close();
      ROS_INFO("soil_dem_node: log %s closed with %ld frames and %ld series rows", log_->path().c_str(), log_->frames(),
               log_->rows());
    } catch (const std::exception& e) {
      ROS_ERROR("soil_dem_node: closing the log: %s", e.what());
      status = status ? status : 4;
    }
  }
  return status;
}

}  // namespace soil_dem::ros_node
