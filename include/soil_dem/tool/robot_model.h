// Kinematic model of a digging arm (the excavator of urdf/) loaded from URDF: the chain from a
// base link to the bucket link, its movable joints with their limits, forward kinematics of the
// bucket pose and twist, inverse kinematics of the bucket tip in the arm plane, and the bucket's
// collision mesh. urdfdom parses the file and KDL does the kinematics; no ROS.
//
// "World" below is the frame of the chain's base link. Joint vectors q hold one value per movable
// joint of the chain, in chain order (joints()).
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/tool/mesh.h"

namespace soil_dem::tool {

struct JointInfo {
  std::string name;
  double lower = -std::numeric_limits<double>::infinity();  // rad or m
  double upper = std::numeric_limits<double>::infinity();
  double velocity_limit = 0;  // from the URDF <limit velocity>, 0 when not given
  double effort_limit = 0;
  bool continuous = false;    // no position limits
};

// Linear velocity of a frame's origin and angular velocity, both in world coordinates.
struct Twist {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   // m/s
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  // rad/s
};

struct RobotModelOptions {
  std::string base_link;              // empty: the URDF's root link
  std::string bucket_link = "bucket";
  // Frame whose origin is the bucket tip (IK target, Cartesian paths). Empty: "bucket_tip" when
  // the URDF has such a link below the bucket link, else the bucket link itself.
  std::string tip_link;
  // For package:// mesh URIs: the package root, searched before ROS_PACKAGE_PATH. Empty: the
  // package holding the URDF file (nearest package.xml above it), if any.
  std::string package_root;
  bool load_collision_mesh = true;    // load the bucket link's <collision> meshes
};

// Options of the planar inverse kinematics.
struct IkOptions {
  double position_tolerance = 1e-9;     // m, accepted residual of the tip position
  double orientation_tolerance = 1e-9;  // rad, accepted residual of the pitch
  int max_iterations = 500;
  bool check_limits = true;             // a solution outside the joint limits is an error
};

class RobotModel {
 public:
  // Loads `urdf_path`. Throws Error naming the file when it cannot be read or parsed, naming the
  // link (and listing the links) when the base/bucket/tip link is missing, and naming the mesh
  // when a collision mesh of the bucket link cannot be loaded.
  static RobotModel from_file(const std::string& urdf_path, const RobotModelOptions& options = {});
  // Same from URDF text; `source_name` names it in messages; relative mesh paths resolve against
  // `base_dir`.
  static RobotModel from_string(const std::string& urdf_xml, const std::string& source_name,
                                const RobotModelOptions& options = {}, const std::string& base_dir = "");

  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  RobotModel(const RobotModel&);
  RobotModel& operator=(const RobotModel&);
  ~RobotModel();

  const std::string& name() const;          // <robot name>
  const std::string& source() const;        // the file (or source_name)
  const std::string& base_link() const;
  const std::string& bucket_link() const;
  const std::string& tip_link() const;
  std::vector<std::string> link_names() const;  // every link of the URDF, sorted

  // Movable joints of the chain base -> bucket, in chain order.
  const std::vector<JointInfo>& joints() const;
  std::size_t num_joints() const;
  std::vector<std::string> joint_names() const;
  // Index of joint `name` in joints(); throws Error naming it (and listing the joints) if absent.
  std::size_t joint_index(const std::string& name) const;
  // Maps named values to a q vector (any order, every joint of the chain exactly once); throws
  // naming unknown, duplicate or missing joints.
  Eigen::VectorXd joint_vector(const std::vector<std::string>& names, const std::vector<double>& values) const;
  // Middle of each joint's limits (0 for continuous joints): a safe default configuration.
  Eigen::VectorXd mid_configuration() const;

  // Throws Error naming the joint, its value and limits when q is outside them (or has the wrong
  // size, or is not finite). `tolerance` widens the limits.
  void check_limits(const Eigen::VectorXd& q, double tolerance = 1e-12) const;
  bool within_limits(const Eigen::VectorXd& q, double tolerance = 1e-12) const;

  // Forward kinematics through KDL (ChainFkSolverPos_recursive). Positions are not checked
  // against the limits (call check_limits()), only for size and finiteness.
  Eigen::Isometry3d bucket_pose(const Eigen::VectorXd& q) const;   // T_world_bucket
  Eigen::Isometry3d tip_pose(const Eigen::VectorXd& q) const;      // T_world_tip
  // Pose of the tip frame in the bucket frame (fixed).
  const Eigen::Isometry3d& bucket_to_tip() const;

  // Twist of the bucket frame (velocity of its origin, angular velocity; world coordinates) from
  // joint positions and velocities, through KDL (ChainFkSolverVel_recursive).
  Twist bucket_twist(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;
  Twist tip_twist(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;
  // 6 x n geometric Jacobian (rows vx vy vz wx wy wz, world coordinates) of the tip origin.
  Eigen::Matrix<double, 6, Eigen::Dynamic> tip_jacobian(const Eigen::VectorXd& q) const;
  // The same for the bucket link origin.
  Eigen::Matrix<double, 6, Eigen::Dynamic> bucket_jacobian(const Eigen::VectorXd& q) const;
  // m/s, the largest speed a point within `reach_m` of the bucket link origin can have while each
  // joint moves at most at its URDF velocity limit: max over poses of sum_i w_i (|J_v,i| +
  // |J_w,i| reach), with the poses sampled on a grid of the joint ranges (about 2000 poses; 5 %
  // added for the poses between samples). +inf when a joint of the chain has no velocity limit.
  double max_point_speed(double reach_m) const;

  // Joint torques (N m; N for prismatic joints) that a wrench applied to the bucket exerts on the
  // joints at q: tau = J^T w, with J the bucket link origin's Jacobian. `force_world` (N) and
  // `torque_world` (N m, about the bucket link origin) are in world coordinates, as
  // ToolBody::force_world / torque_world hold the soil's load on the bucket. Sign: tau_i is the
  // torque the load exerts on joint i, positive along the joint's axis (the actuator holds the
  // arm still by exerting -tau_i). A static map: no link gravity, inertia or friction.
  Eigen::VectorXd joint_torques(const Eigen::VectorXd& q, const Vec3& force_world, const Vec3& torque_world) const;

  // Arm-plane description of the tip pose: x and z of the tip origin in the world x-z plane, and
  // the pitch: the angle of the tip frame's x axis in that plane, counter-clockwise from world +x
  // seen with x to the right and z up (a rotation about world -y). For the URDFs of urdf/ the
  // tip x axis points from the bucket pivot to the lip.
  struct PlanarPose {
    double x = 0, z = 0, pitch = 0;
  };
  PlanarPose tip_planar_pose(const Eigen::VectorXd& q) const;
  static Eigen::Isometry3d planar_to_isometry(const PlanarPose& p);
  // 3 x n Jacobian of (x, z, pitch) of the tip: rows vx, vz and the pitch rate (= -wy).
  Eigen::Matrix<double, 3, Eigen::Dynamic> tip_planar_jacobian(const Eigen::VectorXd& q) const;
  // Minimum-norm joint velocities giving the planar tip velocity (vx, vz, pitch rate) at q.
  Eigen::VectorXd planar_joint_velocities(const Eigen::VectorXd& q, const Eigen::Vector3d& planar_velocity) const;

  // Inverse kinematics of the tip in the arm plane (position x, z and pitch) with KDL's
  // ChainIkSolverPos_LMA (weights on x, z and the rotation about y), starting from `q_seed` and,
  // if that fails, from a few other seeds inside the limits. Throws Error (with the target and
  // the residual) when no solution within the tolerances (and, if asked, the limits) is found.
  Eigen::VectorXd solve_tip_ik(const PlanarPose& target, const Eigen::VectorXd& q_seed,
                               const IkOptions& options = {}) const;

  // The bucket link's collision meshes (all <collision> elements with a <mesh>), each with its
  // scale and origin applied, merged, in the bucket link frame. Empty when the link has none or
  // load_collision_mesh was false.
  const TriangleMesh& bucket_collision_mesh() const;

 private:
  struct Impl;
  explicit RobotModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace soil_dem::tool
