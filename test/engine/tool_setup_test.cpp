// Scene tools (tool/tool_setup.h): robot and mesh tools built from their config, errors at setup,
// and the Simulation constructor adding the scene's tools.
#include "soil_dem/tool/tool_setup.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/timeseries_writer.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/tool/robot_model.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

const std::string kSource = SOIL_DEM_SOURCE_DIR;
const std::string kUrdf = kSource + "/urdf/excavator_plain.urdf";
const std::string kStl = kSource + "/urdf/meshes/bucket_plain.stl";

scene::ToolConfig robot_tool() {
  scene::ToolConfig t;
  t.name = "bucket";
  t.material = "steel";
  scene::RobotToolConfig r;
  r.urdf = kUrdf;
  scene::JointTrajectoryConfig jt;
  jt.joints = {"bucket_joint", "boom_joint", "stick_joint"};  // any order
  jt.points.push_back({0.0, {0.2, 0.1, -0.4}, {}, {}});
  jt.points.push_back({1.0, {0.0, 0.0, -0.2}, {0, 0, 0}, {}});
  jt.points.push_back({2.0, {-0.2, 0.0, 0.0}, {0, 0, 0}, {}});
  r.trajectory = jt;
  t.source = r;
  return t;
}

Eigen::VectorXd q_of(double boom, double stick, double bucket) {
  Eigen::VectorXd q(3);
  q << boom, stick, bucket;
  return q;
}

TEST(ToolSetup, RobotToolFollowsForwardKinematics) {
  const tool::BuiltTool b = tool::build_tool(robot_tool(), 1);
  const tool::RobotModel model = tool::RobotModel::from_file(kUrdf);
  EXPECT_EQ(b.body.name(), "bucket");
  EXPECT_EQ(b.body.material(), 1);
  EXPECT_DOUBLE_EQ(b.body.sphero_radius(), 0.01);
  EXPECT_EQ(b.body.mesh().num_triangles(), 2956u);
  EXPECT_DOUBLE_EQ(b.duration, 2.0);
  ASSERT_TRUE(b.cavity.has_value());
  const struct {
    double t;
    Eigen::VectorXd q;
  } at[] = {{0.0, q_of(0.1, -0.4, 0.2)}, {1.0, q_of(0.0, -0.2, 0.0)}, {2.0, q_of(0.0, 0.0, -0.2)},
            {5.0, q_of(0.0, 0.0, -0.2)}};
  for (const auto& a : at) {
    const ToolState s = b.driver(a.t);
    const Eigen::Isometry3d T = model.bucket_pose(a.q);
    EXPECT_LT((s.T_world_body.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "t " << a.t;
  }
  const ToolState after = b.driver(5.0);  // after the last waypoint: held, at rest
  EXPECT_LT(after.v_world.norm() + after.w_world.norm(), 1e-12);
  // Between waypoints the twist is the KDL twist of the sampled joint velocities; check it
  // against a finite difference of the pose.
  const double t = 1.5, h = 1e-6;
  const ToolState s = b.driver(t), s1 = b.driver(t + h), s0 = b.driver(t - h);
  const Vec3 v_fd = (s1.T_world_body.translation() - s0.T_world_body.translation()) / (2 * h);
  EXPECT_LT((s.v_world - v_fd).norm(), 1e-6 * std::max(1.0, v_fd.norm()));
  EXPECT_GT(v_fd.norm(), 0.01);
}

// The Cartesian arc of docs/bucket.md, solved by IK: the lip starts at the arc's start point and
// moves at the tip speed.
TEST(ToolSetup, ArcToolStartsOnTheArc) {
  scene::ToolConfig t = robot_tool();
  auto& r = std::get<scene::RobotToolConfig>(t.source);
  r.trajectory.reset();
  scene::ArcConfig arc;
  arc.centre_x = 6.0;
  arc.centre_z = 2.7;
  arc.start_angle = -1.0;
  arc.sweep = -1.14;
  arc.pitch_offset = -0.35;
  r.arc = arc;
  const tool::BuiltTool b = tool::build_tool(t, 1);
  const Vec3 lip0 = b.driver(0.0).T_world_body * Vec3(1.5, 0, 0);
  EXPECT_NEAR(lip0.x(), 6.0 + 3.2 * std::cos(-1.0), 1e-6);
  EXPECT_NEAR(lip0.z(), 2.7 + 3.2 * std::sin(-1.0), 1e-6);
  const double T = 3.2 * 1.14 / 0.41;
  EXPECT_NEAR(b.duration, T, 1e-9);
  const Vec3 lip1 = b.driver(T).T_world_body * Vec3(1.5, 0, 0);
  EXPECT_NEAR(lip1.x(), 6.0 + 3.2 * std::cos(-2.14), 1e-6);
  EXPECT_NEAR(lip1.z(), 2.7 + 3.2 * std::sin(-2.14), 1e-6);
  // Tip speed along the way (the lip's velocity from the bucket twist).
  const ToolState s = b.driver(0.5 * T);
  const Vec3 lip = s.T_world_body * Vec3(1.5, 0, 0);
  const Vec3 v = s.v_world + s.w_world.cross(lip - s.T_world_body.translation());
  EXPECT_NEAR(v.norm(), 0.41, 0.01);
}

// tip_link picks the frame the arc drives: the toothed bucket's middle tooth tip instead of its lip.
TEST(ToolSetup, ArcDrivesTheNamedTipLink) {
  scene::ToolConfig t = robot_tool();
  auto& r = std::get<scene::RobotToolConfig>(t.source);
  r.urdf = kSource + "/urdf/excavator_teeth.urdf";
  r.trajectory.reset();
  scene::ArcConfig arc;
  arc.centre_x = 6.0;
  arc.centre_z = 2.7;
  arc.start_angle = -1.0;
  arc.sweep = -1.14;
  arc.pitch_offset = -0.35;
  r.arc = arc;
  const Vec3 lip_in_bucket(1.5, 0, 0), tooth_in_bucket(1.616076, 0, -0.110119);
  const auto distance_from_circle = [&](const Vec3& p) {
    return std::hypot(p.x() - 6.0, p.z() - 2.7) - 3.2;
  };
  const tool::BuiltTool lip_driven = tool::build_tool(t, 1);
  r.tip_link = "teeth_tip";
  const tool::BuiltTool tooth_driven = tool::build_tool(t, 1);
  const double T = 3.2 * 1.14 / 0.41;
  for (const double at : {0.0, 0.5 * T, T}) {
    const Eigen::Isometry3d A = lip_driven.driver(at).T_world_body, B = tooth_driven.driver(at).T_world_body;
    EXPECT_NEAR(distance_from_circle(A * lip_in_bucket), 0.0, 1e-6) << "t " << at;
    EXPECT_NEAR(distance_from_circle(B * tooth_in_bucket), 0.0, 1e-6) << "t " << at;
    // The tooth reaches 0.16 m past the lip: driven by the lip it cuts outside the circle.
    EXPECT_GT(distance_from_circle(A * tooth_in_bucket), 0.05) << "t " << at;
  }
  const Vec3 tooth0 = tooth_driven.driver(0.0).T_world_body * tooth_in_bucket;
  EXPECT_NEAR(tooth0.x(), 6.0 + 3.2 * std::cos(-1.0), 1e-6);
  EXPECT_NEAR(tooth0.z(), 2.7 + 3.2 * std::sin(-1.0), 1e-6);
  r.tip_link = "no_such_link";
  try {
    tool::build_tool(t, 1);
    ADD_FAILURE() << "an unknown tip link was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no link 'no_such_link' (tip link)"));
  }
}

TEST(ToolSetup, MeshToolMovesRigidly) {
  scene::ToolConfig t;
  t.name = "plate";
  t.material = "steel";
  scene::MeshToolConfig m;
  m.file = kStl;
  m.scale = {0.5, 0.5, 0.5};
  m.motion.origin = {1, 2, 3};
  m.motion.velocity = {0.1, 0, -0.2};
  m.motion.angular_velocity = {0, 0, 0.5};
  t.source = m;
  const tool::BuiltTool b = tool::build_tool(t, 0);
  EXPECT_FALSE(b.cavity.has_value());  // no strike plane: no fill
  EXPECT_NEAR(b.body.mesh().bbox_max().x(), 0.75, 1e-9);
  const ToolState s = b.driver(2.0);
  EXPECT_LT((s.T_world_body.translation() - Vec3(1.2, 2, 2.6)).norm(), 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(s.T_world_body.linear()).angle(), 1.0, 1e-12);
  EXPECT_LT((s.v_world - Vec3(0.1, 0, -0.2)).norm(), 1e-15);
}

TEST(ToolSetup, ErrorsNameToolAndCause) {
  scene::ToolConfig t = robot_tool();
  std::get<scene::RobotToolConfig>(t.source).urdf = kSource + "/urdf/no_such.urdf";
  try {
    tool::build_tool(t, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("tool 'bucket'"));
    EXPECT_THAT(e.what(), HasSubstr("no_such.urdf"));
  }
  // An arc the arm cannot reach.
  scene::ToolConfig a = robot_tool();
  auto& r = std::get<scene::RobotToolConfig>(a.source);
  r.trajectory.reset();
  scene::ArcConfig arc;
  arc.centre_x = 30;
  arc.centre_z = 0;
  arc.radius = 1;
  arc.start_angle = 0;
  arc.sweep = -1;
  r.arc = arc;
  try {
    tool::build_tool(a, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("tool 'bucket'"));
  }
}

TEST(ToolSetup, SimulationAddsTheSceneTools) {
  const std::string text =
      "materials: [{name: sand}, {name: steel}]\n"
      "interactions:\n"
      "  - {materials: [sand, sand], normal: linear, normal_stiffness: 1e4}\n"
      "  - {materials: [sand, steel], normal: linear, normal_stiffness: 4e6}\n"
      "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
      "particles: [{explicit: {material: sand, spheres: [{position: [0, 0, 0.5], radius: 0.01}]}}]\n"
      "tools:\n"
      "  - {name: plate, material: steel, mesh: {file: " + kStl + ", scale: [0.1, 0.1, 0.1],"
      " motion: {velocity: [0, 0, 0.1]}}, strike_plane: {point: [0.15, 0, 0], normal: [0.2079, 0, -0.9781]}}\n"
      "simulation: {duration: 0.01, time_step: {fraction_of_critical: 0.5}}\n";
  const scene::SceneConfig cfg = scene::parse_scene_text(text, "tools.yaml");
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(cfg, opt);
  ASSERT_EQ(sim.tools().size(), 1u);
  EXPECT_EQ(sim.tools()[0].name(), "plate");
  // The stiff particle-tool pair sets the critical step.
  EXPECT_THAT(sim.time_step().critical_source, HasSubstr("wall contact"));  // no walls: the tool
  const double m = 2600 * 4.0 / 3.0 * M_PI * 1e-6;
  EXPECT_NEAR(sim.time_step().stability, 2.0 / std::sqrt(4e6 / m), 0.2 * 2.0 / std::sqrt(4e6 / m));
  sim.run_until(0.01);
  EXPECT_NEAR(sim.tools()[0].state().T_world_body.translation().z(), 0.1 * sim.time(), 1e-12);
  EXPECT_EQ(sim.tool_fill(0).count, 0);
  using scene::SeriesQuantity;
  const auto cols = io::TimeSeriesWriter::column_names(
      {SeriesQuantity::tool_forces, SeriesQuantity::tool_torques, SeriesQuantity::tool_forces_body,
       SeriesQuantity::tool_work, SeriesQuantity::tool_fill},
      sim);
  EXPECT_EQ(cols, (std::vector<std::string>{
                      "tool.plate.fx_N", "tool.plate.fy_N", "tool.plate.fz_N", "tool.plate.tx_Nm",
                      "tool.plate.ty_Nm", "tool.plate.tz_Nm", "tool.plate.body_fx_N", "tool.plate.body_fy_N",
                      "tool.plate.body_fz_N", "tool.plate.work_J", "tool.plate.fill_count",
                      "tool.plate.fill_mass_kg", "tool.plate.fill_solid_volume_m3",
                      "tool.plate.fill_bulk_volume_m3", "tool.plate.fill_ratio_struck", "tool.plate.fill_ratio_heaped"}));
}

}  // namespace
}  // namespace soil_dem
