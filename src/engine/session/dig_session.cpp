#include "soil_dem/session/dig_session.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <utility>

#include "soil_dem/generate/bed_preparation.h"
#include "soil_dem/tool/tool_setup.h"

namespace soil_dem::session {

namespace {

const scene::ToolConfig& the_robot_tool(const scene::SceneConfig& scene) {
  if (scene.tools.size() != 1 || !std::holds_alternative<scene::RobotToolConfig>(scene.tools.front().source))
    throw Error(scene.source + ": tools: a live dig needs exactly one robot tool (the bucket), found " +
                std::to_string(scene.tools.size()) + " tool(s)" +
                (scene.tools.size() == 1 ? " that is not a robot tool" : ""));
  return scene.tools.front();
}

std::unique_ptr<tool::RobotModel> load_robot(const scene::ToolConfig& tool_cfg, const DigSessionOptions& o) {
  const auto& r = std::get<scene::RobotToolConfig>(tool_cfg.source);
  tool::RobotModelOptions mo;
  mo.bucket_link = o.bucket_link.empty() ? r.bucket_link : o.bucket_link;
  mo.tip_link = r.tip_link;
  mo.package_root = o.package_root;
  if (o.urdf_xml.empty()) return std::make_unique<tool::RobotModel>(tool::RobotModel::from_file(r.urdf, mo));
  return std::make_unique<tool::RobotModel>(
      tool::RobotModel::from_string(o.urdf_xml, o.urdf_source, mo, o.urdf_base_dir));
}

Eigen::VectorXd start_position(const scene::ToolConfig& tool_cfg, const tool::RobotModel& robot,
                                 const DigSessionOptions& o) {
  const auto& r = std::get<scene::RobotToolConfig>(tool_cfg.source);
  Eigen::VectorXd q = robot.mid_configuration();
  // The scene's own trajectory (or arc) says where the bucket waits before the dig.
  if (r.trajectory || r.arc) q = tool::robot_tool_start(tool::robot_tool_trajectory(r, robot), robot);
  if (o.initial_joint_names.size() != o.initial_joint_positions.size())
    throw Error("initial joint positions: " + std::to_string(o.initial_joint_names.size()) + " names but " +
                std::to_string(o.initial_joint_positions.size()) + " positions");
  for (std::size_t j = 0; j < o.initial_joint_names.size(); ++j)
    q[static_cast<Eigen::Index>(robot.joint_index(o.initial_joint_names[j]))] = o.initial_joint_positions[j];
  robot.check_limits(q);
  return q;
}

}  // namespace

DigSession::DigSession(scene::SceneConfig scene, DigSessionOptions options)
    : scene_(std::move(scene)),
      tool_cfg_(the_robot_tool(scene_)),
      options_(std::move(options)),
      robot_(load_robot(tool_cfg_, options_)),
      initial_q_(start_position(tool_cfg_, *robot_, options_)),
      follower_(robot_->joints(), initial_q_),
      limiter_(robot_->joints(), options_.enforce_velocity_limits) {
  scene_.tools.clear();
  if (!options_.urdf_xml.empty()) {
    urdf_text_ = options_.urdf_xml;
  } else {
    std::ifstream in(robot_->source());
    std::stringstream text;
    text << in.rdbuf();
    urdf_text_ = text.str();
  }
  // The bucket follows live commands, so its speed is not known when the time step is chosen:
  // bound it by the URDF joint velocity limits (every point of the dilated bucket mesh).
  double reach = 0;
  for (const Vec3& v : robot_->bucket_collision_mesh().vertices) reach = std::max(reach, v.norm());
  const double bound = robot_->max_point_speed(reach + tool_cfg_.sphero_radius);
  tool_speed_bound_ = std::isfinite(bound) ? bound : 0.0;
  build_run(true);
}

DigSession::~DigSession() {
  if (!prepared_bed_file_.empty()) std::remove(prepared_bed_file_.c_str());
}

ToolState DigSession::tool_state(double engine_time) {
  const double t = time_offset_ + engine_time;
  const tool::JointState& s = limiter_.update(follower_.sample(t), t);
  ToolState out;
  out.T_world_body = robot_->bucket_pose(s.position);
  const tool::Twist tw = robot_->bucket_twist(s.position, s.velocity);
  out.v_world = tw.linear;
  out.w_world = tw.angular;
  return out;
}

namespace {

// A file name no other session of this or another process uses.
std::string private_bed_path() {
  static std::atomic<long> counter{0};
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
  if (ec) dir = "/tmp";
  return (dir / ("soil_dem_reset_bed_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".h5"))
      .string();
}

}  // namespace

void DigSession::build_run(bool prepare) {
  limiter_.reset(follower_.sample(time_offset_), time_offset_);
  RunOptions ro;
  ro.threads = options_.threads;
  ro.track_dissipation = false;
  ro.tool_speed_bound = tool_speed_bound_;
  ro.progress = options_.progress;
  // Built aside and swapped in at the end: a reset that fails leaves the previous run intact, so
  // that the front end can still report on it while it stops.
  std::unique_ptr<Simulation> sim;
  if (prepared_bed_file_.empty()) {
    sim = std::make_unique<Simulation>(scene_, ro);
  } else {
    // The saved bed replaces the particle sources, with its clumps, bonds and contact history.
    scene::SceneConfig again = scene_;
    again.particles.clear();
    again.bed_file = prepared_bed_file_;
    again.deposition.enabled = false;
    again.preparation = {};
    sim = std::make_unique<Simulation>(again, ro);
  }
  MaterialId material = 0;
  while (material < scene_.materials.size() && scene_.materials[material].name != tool_cfg_.material) ++material;
  if (material == scene_.materials.size())
    throw Error(scene_.source + ": tool '" + tool_cfg_.name + "': unknown material '" + tool_cfg_.material + "'");
  tool::BuiltTool built =
      tool::build_robot_tool(tool_cfg_, *robot_, material, [this](double t) { return tool_state(t); });
  const std::size_t tool_index = sim->add_tool(std::move(built.body), std::move(built.driver), std::move(built.cavity));
  double deposition_time = 0;
  if (prepare) {
    const BedPreparationResult prep = prepare_bed(*sim, scene_);
    deposition_time = prep.simulated_time;
    preparation_summary_ = prep.summary;
  }
  if (prepared_bed_file_.empty()) {
    const std::string path = private_bed_path();
    sim->save_bed(path);  // throws Error naming the file when it cannot be written
    prepared_bed_file_ = path;
  }
  sim_ = std::move(sim);
  tool_index_ = tool_index;
  deposition_time_ = deposition_time;
  // Grains lost during the preparation are the preparation's business (its summary); from here on
  // every exit is reported.
  const ParticleState& ps = sim_->particles();
  removed_seen_.assign(ps.size(), false);
  for (std::size_t i = 0; i < ps.size(); ++i) removed_seen_[i] = !ps.active(i);
  removed_count_seen_ = sim_->removed_particles();
  clumps_removed_seen_ = sim_->removed_clumps();
  average_.reset();
  efforts_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_->num_joints()));
  metrics_.reset();
  fill_step_ = -1;
}

void DigSession::step() {
  sim_->step();
  ++steps_;
  if (sim_->removed_particles() != removed_count_seen_) note_exits();
  const ToolBody& b = bucket();
  // The step moved the bucket to the pose at time() before computing the forces there.
  efforts_ = robot_->joint_torques(joint_state().position, b.force_world, b.torque_world);
  average_.add(b.force_world, b.torque_world, b.state().T_world_body, sim_->dt(), efforts_);
  metrics_.sample(time(), sim_->dt(), b.force_world, !b.contacts.empty());
}

void DigSession::note_exits() {
  // Only on steps that removed particles: the scan is over the whole bed.
  const ParticleState& ps = sim_->particles();
  if (removed_seen_.size() < ps.size()) removed_seen_.resize(ps.size(), false);
  const Vec3 lo = domain_min(), hi = domain_max();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.active(i) || removed_seen_[i]) continue;
    removed_seen_[i] = true;
    const Vec3& x = ps.position[i];
    int face = 0;
    double beyond = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (lo[a] - x[a] > beyond) beyond = lo[a] - x[a], face = 2 * a;
      if (x[a] - hi[a] > beyond) beyond = x[a] - hi[a], face = 2 * a + 1;
    }
    ++exits_.through_face[static_cast<std::size_t>(face)];
    ++exits_.particles;
    ++particles_left_;
    exits_.min = exits_.min.cwiseMin(x);
    exits_.max = exits_.max.cwiseMax(x);
  }
  exits_.clumps += sim_->removed_clumps() - clumps_removed_seen_;
  clumps_removed_seen_ = sim_->removed_clumps();
  removed_count_seen_ = sim_->removed_particles();
}

DomainExitReport DigSession::take_exit_report() {
  DomainExitReport r = exits_;
  exits_ = DomainExitReport{};
  return r;
}

Vec3 DigSession::domain_min() const { return Vec3(scene_.domain.min.x, scene_.domain.min.y, scene_.domain.min.z); }
Vec3 DigSession::domain_max() const { return Vec3(scene_.domain.max.x, scene_.domain.max.y, scene_.domain.max.z); }

void DigSession::advance_to(double t) {
  while (time() + 0.5 * dt() < t) step();
}

double DigSession::time() const { return time_offset_ + sim_->time(); }

std::size_t DigSession::command(const tool::JointTrajectory& trajectory, double start_time) {
  const double now = time();
  if (!trajectory.points.empty() && options_.max_start_delay > 0 && start_time - now > options_.max_start_delay) {
    char msg[512];
    std::snprintf(msg, sizeof msg,
                  "trajectory: start time %.6f s lies %.6g s after the simulated time now, %.6f s (more than "
                  "max_start_delay = %.6g s): is the sender stamping with wall-clock time instead of the "
                  "simulated /clock (use_sim_time)?",
                  start_time, start_time - now, now, options_.max_start_delay);
    throw Error(msg);
  }
  const std::size_t dropped = follower_.command(trajectory, start_time, now);
  // A stop holds where the arm is (joint_trajectory_controller's hold takes the actual joint
  // positions), which lags the command while a joint is saturated.
  if (trajectory.points.empty()) follower_.hold(limiter_.state().position);
  return dropped;
}

void DigSession::reset() {
  const double now = time();
  const double old_offset = time_offset_;
  const tool::JointLimiter old_limiter = limiter_;
  follower_.hold(initial_q_);
  time_offset_ = now;
  try {
    build_run(false);
  } catch (...) {
    // The previous run stays (build_run swaps only at its end), with its clock; its command is gone.
    time_offset_ = old_offset;
    limiter_ = old_limiter;
    throw;
  }
}

tool::JointState DigSession::joint_state() const { return limiter_.state(); }

WrenchAverage DigSession::current_wrench() const {
  const ToolBody& b = bucket();
  const Eigen::Matrix3d Rt = b.state().T_world_body.linear().transpose();
  WrenchAverage w;
  w.force_world = b.force_world;
  w.torque_world = b.torque_world;
  w.torque_world_origin = b.torque_world + b.state().T_world_body.translation().cross(b.force_world);
  w.force_body = Rt * b.force_world;
  w.torque_body = Rt * b.torque_world;
  w.joint_efforts = efforts_;
  return w;
}

WrenchAverage DigSession::take_wrench_average() {
  if (average_.duration() <= 0) return current_wrench();
  WrenchAverage mean;
  mean.force_world = average_.mean_force_world();
  mean.torque_world = average_.mean_torque_world();
  mean.torque_world_origin = average_.mean_torque_world_origin();
  mean.force_body = average_.mean_force_body();
  mean.torque_body = average_.mean_torque_body();
  mean.joint_efforts = average_.mean_joint_torques();
  mean.duration = average_.duration();
  average_.reset();
  return mean;
}

const tool::FillResult& DigSession::fill() const {
  if (fill_step_ != steps_) {
    fill_ = sim_->tool_fill(tool_index_);
    fill_step_ = steps_;
  }
  return fill_;
}

double DigSession::bucket_power() const {
  const ToolBody& b = bucket();
  return metrics::tool_power(b.force_world, b.torque_world, b.state().v_world, b.state().w_world);
}

double DigSession::energy_per_solid_volume() const {
  const tool::FillResult& f = fill();
  return metrics::energy_per_volume(work(), f.solid_volume);
}

}  // namespace soil_dem::session
