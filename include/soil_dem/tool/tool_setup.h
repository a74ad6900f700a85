// Builds the tools of a scene (scene::ToolConfig) into what the engine runs: the ToolBody (mesh,
// sphero-radius, material), its ToolDriver (pose and twist at time t) and the cavity test for the
// fill measurement. Robot tools: the bucket link's collision mesh from the URDF (RobotModel), the
// pose and twist from KDL forward kinematics of the sampled joint trajectory (or of the joint
// trajectory that inverse kinematics makes of a Cartesian arc). Mesh tools: a mesh file moving
// rigidly at constant linear and angular velocity.
#pragma once

#include <optional>
#include <string>

#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/tool/fill.h"
#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/tool_body.h"
#include "soil_dem/tool/trajectory.h"

namespace soil_dem::tool {

// Strike plane of the buckets of urdf/ in the bucket frame, from the constants of
// scripts/generate_bucket.py (TIP_RADIUS = 1.50 m, PIVOT_ANGLE = 12 deg; docs/bucket.md): it
// passes through the lip (TIP_RADIUS, 0, 0) and the back edge, and its normal, pointing out of
// the mouth, is (sin PIVOT_ANGLE, 0, -cos PIVOT_ANGLE) = (0.2079, 0, -0.9781).
constexpr double kBucketTipRadius = 1.50;                          // m
constexpr double kBucketPivotAngle = 12.0 * 3.14159265358979323846 / 180.0;  // rad
Vec3 bucket_strike_point();
Vec3 bucket_strike_normal();

struct BuiltTool {
  ToolBody body;
  ToolDriver driver;
  std::optional<CavityTest> cavity;  // none: no strike plane, fill reported as 0
  double duration = 0;               // s, end of the trajectory (0 for mesh tools)
};

// `material` is the id of cfg.material in the scene's material list. Throws Error naming the
// tool and the file, joint or waypoint that is wrong.
BuiltTool build_tool(const scene::ToolConfig& cfg, MaterialId material);

// The joint trajectory a robot tool's scene entry describes (its `trajectory`, or its `arc`
// solved by inverse kinematics over `model`), in the model's joint names. Throws Error naming the
// joint, waypoint or arc point that is wrong.
JointTrajectory robot_tool_trajectory(const scene::RobotToolConfig& r, const RobotModel& model);
// Where that trajectory starts: its first waypoint (joints it does not name at the middle of
// their limits). Model joint order.
Eigen::VectorXd robot_tool_start(const JointTrajectory& trajectory, const RobotModel& model);

// A robot tool whose motion comes from the caller (the ROS node follows live commands): the
// bucket link's collision mesh of `model`, the sphero-radius, strike plane (cavity) and wear of
// `cfg`, and `driver` for the pose. Throws Error when the bucket link has no collision mesh.
BuiltTool build_robot_tool(const scene::ToolConfig& cfg, const RobotModel& model, MaterialId material,
                           ToolDriver driver);

}  // namespace soil_dem::tool
