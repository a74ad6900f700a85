#include "soil_dem/tool/tool_setup.h"

#include <cmath>
#include <memory>

#include "soil_dem/tool/mesh.h"
#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/trajectory.h"

namespace soil_dem::tool {

namespace {
ToolContactModel contact_model_of(const scene::ToolContactConfig& c) {
  ToolContactModel m;
  m.merge_angle = c.merge_angle;
  m.curvature = c.curvature == scene::ToolCurvature::rounded ? ToolContactModel::Curvature::rounded
                                                             : ToolContactModel::Curvature::flat;
  return m;
}
}  // namespace

namespace {

Vec3 to_vec(const scene::Vec3Config& v) { return Vec3(v.x, v.y, v.z); }

struct RobotDrive {
  RobotModel model;
  Trajectory trajectory;
  ToolState operator()(double t) const {
    const JointState s = trajectory.sample(t);
    ToolState out;
    out.T_world_body = model.bucket_pose(s.position);
    const Twist tw = model.bucket_twist(s.position, s.velocity);
    out.v_world = tw.linear;
    out.w_world = tw.angular;
    return out;
  }
};

JointTrajectory to_joint_trajectory(const scene::JointTrajectoryConfig& c) {
  JointTrajectory jt;
  jt.joint_names = c.joints;
  for (const auto& p : c.points) jt.points.push_back({p.time_from_start, p.positions, p.velocities, p.accelerations});
  return jt;
}

BuiltTool build_scene_robot_tool(const scene::ToolConfig& cfg, const scene::RobotToolConfig& r, MaterialId material) {
  RobotModelOptions opt;
  opt.bucket_link = r.bucket_link;
  opt.tip_link = r.tip_link;
  RobotModel model = RobotModel::from_file(r.urdf, opt);
  if (model.bucket_collision_mesh().empty())
    throw Error(r.urdf + ": link '" + r.bucket_link + "' has no collision mesh");
  const JointTrajectory jt = robot_tool_trajectory(r, model);
  JointState start;
  // The tool starts (and waits until the first waypoint's time) at the first waypoint.
  start.position = robot_tool_start(jt, model);
  Trajectory traj(jt, model.joints(), start);
  const double duration = traj.duration();
  auto drive = std::make_shared<RobotDrive>(RobotDrive{std::move(model), std::move(traj)});
  BuiltTool out = build_robot_tool(cfg, drive->model, material, [drive](double t) { return (*drive)(t); });
  out.duration = duration;
  return out;
}

BuiltTool build_mesh_tool(const scene::ToolConfig& cfg, const scene::MeshToolConfig& m, MaterialId material) {
  TriangleMesh mesh = load_mesh_file(m.file);
  mesh.scale(to_vec(m.scale));
  const Vec3 origin = to_vec(m.motion.origin), v = to_vec(m.motion.velocity),
             w = to_vec(m.motion.angular_velocity);
  ToolDriver driver = [origin, v, w](double t) {
    ToolState s;
    s.T_world_body = Eigen::Isometry3d::Identity();
    s.T_world_body.translation() = origin + t * v;
    const double angle = w.norm() * t;
    if (angle > 0) s.T_world_body.linear() = Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
    s.v_world = v;
    s.w_world = w;
    return s;
  };
  BuiltTool out{ToolBody(cfg.name, mesh, cfg.sphero_radius, material), std::move(driver), std::nullopt, 0.0};
  if (cfg.strike_plane) out.cavity.emplace(mesh, to_vec(cfg.strike_plane->point), to_vec(cfg.strike_plane->normal));
  out.body.wear = {cfg.wear.coefficient, cfg.wear.hardness};
  out.body.set_contact_model(contact_model_of(cfg.contact));
  return out;
}

}  // namespace

Vec3 bucket_strike_point() { return Vec3(kBucketTipRadius, 0, 0); }
Vec3 bucket_strike_normal() { return Vec3(std::sin(kBucketPivotAngle), 0, -std::cos(kBucketPivotAngle)); }

JointTrajectory robot_tool_trajectory(const scene::RobotToolConfig& r, const RobotModel& model) {
  if (r.trajectory) return to_joint_trajectory(*r.trajectory);
  if (!r.arc) throw Error(r.urdf + ": robot tool has neither a trajectory nor an arc");
  const scene::ArcConfig& a = *r.arc;
  ArcPath path;
  path.centre_x = a.centre_x;
  path.centre_z = a.centre_z;
  path.radius = a.radius;
  path.start_angle = a.start_angle;
  path.sweep = a.sweep;
  path.tip_speed = a.tip_speed;
  path.pitch_mode = a.pitch_follows_arc ? ArcPath::PitchMode::follow_arc : ArcPath::PitchMode::fixed;
  path.pitch_offset = a.pitch_offset;
  path.sample_interval = a.sample_interval;
  path.start_time = a.start_time;
  Eigen::VectorXd seed = model.mid_configuration();
  if (!a.seed_joints.empty()) seed = model.joint_vector(a.seed_joints, a.seed_positions);
  return arc_trajectory(model, path, seed);
}

Eigen::VectorXd robot_tool_start(const JointTrajectory& jt, const RobotModel& model) {
  Eigen::VectorXd q = model.mid_configuration();
  if (jt.points.empty()) return q;
  for (std::size_t j = 0; j < jt.joint_names.size() && j < jt.points.front().positions.size(); ++j)
    q[static_cast<Eigen::Index>(model.joint_index(jt.joint_names[j]))] = jt.points.front().positions[j];
  return q;
}

BuiltTool build_robot_tool(const scene::ToolConfig& cfg, const RobotModel& model, MaterialId material,
                           ToolDriver driver) {
  if (model.bucket_collision_mesh().empty())
    throw Error(model.source() + ": link '" + model.bucket_link() + "' has no collision mesh");
  const TriangleMesh& mesh = model.bucket_collision_mesh();
  BuiltTool out{ToolBody(cfg.name, mesh, cfg.sphero_radius, material), std::move(driver), std::nullopt, 0.0};
  const Vec3 p = cfg.strike_plane ? to_vec(cfg.strike_plane->point) : bucket_strike_point();
  const Vec3 n = cfg.strike_plane ? to_vec(cfg.strike_plane->normal) : bucket_strike_normal();
  out.cavity.emplace(mesh, p, n);
  out.body.wear = {cfg.wear.coefficient, cfg.wear.hardness};
  out.body.set_contact_model(contact_model_of(cfg.contact));
  return out;
}

BuiltTool build_tool(const scene::ToolConfig& cfg, MaterialId material) {
  try {
    if (const auto* r = std::get_if<scene::RobotToolConfig>(&cfg.source)) return build_scene_robot_tool(cfg, *r, material);
    return build_mesh_tool(cfg, std::get<scene::MeshToolConfig>(cfg.source), material);
  } catch (const Error& e) {
    throw Error("tool '" + cfg.name + "': " + e.what());
  }
}

}  // namespace soil_dem::tool
