// Tests of the excavator description and its kinematic model: URDF -> KDL forward kinematics
// against a pose composed by hand from the numbers of scripts/generate_bucket.py, twist against a
// finite difference, IK round trips, the bucket meshes (triangle counts, bounding boxes, winding,
// scale and origin), resource resolution (package://, file://, paths), and the errors for bad
// input (each must name the file, link or joint).
#include "soil_dem/tool/robot_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "soil_dem/core/types.h"
#include "soil_dem/tool/mesh.h"

namespace soil_dem::tool {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kSource = SOIL_DEM_SOURCE_DIR;
const std::string kPlainUrdf = kSource + "/urdf/excavator_plain.urdf";
const std::string kTeethUrdf = kSource + "/urdf/excavator_teeth.urdf";

// The arm of scripts/generate_bucket.py (BOOM_FOOT, BOOM_LENGTH, STICK_LENGTH, STICK_PITCH,
// BUCKET_PITCH, TIP_RADIUS). Every joint turns about -y: a positive angle is counter-clockwise
// in the x-z plane seen with x to the right and z up; the URDF origin pitches (rpy about +y) are
// clockwise.
constexpr double kFootX = 0.15, kFootZ = 1.95, kBoom = 5.70, kStick = 2.90;
constexpr double kStickPitch = 1.9, kBucketPitch = 0.5, kTipRadius = 1.50;

// Pose of the bucket composed by hand: planar angles add up, positions chain along the links.
Eigen::Isometry3d hand_bucket_pose(const Eigen::Vector3d& q) {
  const double th1 = q[0];
  const double th2 = th1 - kStickPitch + q[1];
  const double th3 = th2 - kBucketPitch + q[2];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << kFootX + kBoom * std::cos(th1) + kStick * std::cos(th2), 0.0,
      kFootZ + kBoom * std::sin(th1) + kStick * std::sin(th2);
  // x axis -> (cos th3, 0, sin th3), z axis -> (-sin th3, 0, cos th3), y unchanged.
  T.linear() << std::cos(th3), 0.0, -std::sin(th3), 0.0, 1.0, 0.0, std::sin(th3), 0.0, std::cos(th3);
  return T;
}

std::vector<Eigen::Vector3d> configurations() {
  return {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.4, -0.3, 0.7), Eigen::Vector3d(1.0, 0.6, -1.5)};
}

// A scratch folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = fs::temp_directory_path() / ("soil_dem_kin_" + std::to_string(stamp) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  std::string write(const std::string& rel, const std::string& text) const {
    const fs::path p = path_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size()) s.replace(pos, from.size(), to);
  return s;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no soil_dem::Error thrown";
  return "";
}

// ---------------------------------------------------------------------------------------------
// Model structure and forward kinematics
// ---------------------------------------------------------------------------------------------
TEST(RobotModel, LoadsTheExcavatorChain) {
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  EXPECT_EQ(model.name(), "excavator_plain");
  EXPECT_EQ(model.base_link(), "base");
  EXPECT_EQ(model.bucket_link(), "bucket");
  EXPECT_EQ(model.tip_link(), "bucket_tip");
  ASSERT_EQ(model.joint_names(), (std::vector<std::string>{"boom_joint", "stick_joint", "bucket_joint"}));
  const auto& j = model.joints();
  EXPECT_DOUBLE_EQ(j[0].lower, -0.55);
  EXPECT_DOUBLE_EQ(j[0].upper, 1.05);
  EXPECT_DOUBLE_EQ(j[1].lower, -0.90);
  EXPECT_DOUBLE_EQ(j[1].upper, 0.75);
  EXPECT_DOUBLE_EQ(j[2].lower, -1.70);
  EXPECT_DOUBLE_EQ(j[2].upper, 1.30);
  EXPECT_DOUBLE_EQ(j[2].velocity_limit, 1.2);
  EXPECT_TRUE(model.bucket_to_tip().isApprox(Eigen::Isometry3d(Eigen::Translation3d(kTipRadius, 0, 0)), 1e-15));
}

TEST(RobotModel, BucketPoseMatchesHandComputedPose) {
  for (const std::string& urdf : {kPlainUrdf, kTeethUrdf}) {
    const RobotModel model = RobotModel::from_file(urdf);
    for (const Eigen::Vector3d& q : configurations()) {
      const Eigen::Isometry3d expected = hand_bucket_pose(q);
      const Eigen::Isometry3d got = model.bucket_pose(q);
      EXPECT_LT((got.translation() - expected.translation()).cwiseAbs().maxCoeff(), 1e-9) << urdf << " q " << q.transpose();
      EXPECT_LT((got.linear() - expected.linear()).cwiseAbs().maxCoeff(), 1e-9) << urdf << " q " << q.transpose();
      const Eigen::Vector3d tip = expected * Eigen::Vector3d(kTipRadius, 0, 0);
      EXPECT_LT((model.tip_pose(q).translation() - tip).cwiseAbs().maxCoeff(), 1e-9);
      const auto planar = model.tip_planar_pose(q);
      EXPECT_NEAR(planar.x, tip.x(), 1e-9);
      EXPECT_NEAR(planar.z, tip.z(), 1e-9);
      EXPECT_NEAR(std::remainder(planar.pitch - (q[0] + q[1] + q[2] - kStickPitch - kBucketPitch), 2 * M_PI), 0.0, 1e-9);
    }
  }
}

TEST(RobotModel, TwistMatchesFiniteDifferenceOfThePose) {
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  const Eigen::Vector3d qdot(0.3, -0.5, 0.8);
  const double h = 1e-6;
  for (const Eigen::Vector3d& q : configurations()) {
    const Eigen::Isometry3d Tp = model.bucket_pose(q + h * qdot), Tm = model.bucket_pose(q - h * qdot);
    const Eigen::Vector3d v_fd = (Tp.translation() - Tm.translation()) / (2 * h);
    const Eigen::AngleAxisd dR(Tp.linear() * Tm.linear().transpose());
    const Eigen::Vector3d w_fd = dR.axis() * dR.angle() / (2 * h);
    const Twist t = model.bucket_twist(q, qdot);
    EXPECT_LT((t.linear - v_fd).norm(), 1e-6) << "q " << q.transpose();
    EXPECT_LT((t.angular - w_fd).norm(), 1e-6) << "q " << q.transpose();
    // Planar arm: the angular velocity is the sum of the joint rates about -y.
    EXPECT_LT((t.angular - Eigen::Vector3d(0, -qdot.sum(), 0)).norm(), 1e-12);
    // Tip: v_tip = v_bucket + w x r, and the tip Jacobian gives the same twist.
    const Eigen::Vector3d r = model.tip_pose(q).translation() - model.bucket_pose(q).translation();
    const Twist tt = model.tip_twist(q, qdot);
    EXPECT_LT((tt.linear - (t.linear + t.angular.cross(r))).norm(), 1e-12);
    const Eigen::VectorXd jt = model.tip_jacobian(q) * qdot;
    EXPECT_LT((jt.head<3>() - tt.linear).norm(), 1e-12);
    EXPECT_LT((jt.tail<3>() - tt.angular).norm(), 1e-12);
  }
}

// Joint positions of the arm composed by hand (x-z plane), base to bucket link origin.
std::vector<Eigen::Vector3d> hand_joint_positions(const Eigen::Vector3d& q) {
  const double th1 = q[0], th2 = th1 - kStickPitch + q[1];
  const Eigen::Vector3d boom(kFootX, 0.0, kFootZ);
  const Eigen::Vector3d stick = boom + kBoom * Eigen::Vector3d(std::cos(th1), 0.0, std::sin(th1));
  const Eigen::Vector3d bucket = stick + kStick * Eigen::Vector3d(std::cos(th2), 0.0, std::sin(th2));
  return {boom, stick, bucket};
}

TEST(RobotModel, JointTorquesAreTheJacobianTransposeOfTheBucketWrench) {
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  const Eigen::Vector3d z(0.0, -1.0, 0.0);  // every joint axis of the plain excavator
  // A load at the lip, given about the tip (the point a hand calculation takes) and handed to the
  // model about the bucket link origin, as the session holds it.
  const Vec3 force(-20000.0, 500.0, 15000.0);    // N
  const Vec3 torque_tip(300.0, -4000.0, 200.0);  // N m about the tip
  for (const Eigen::Vector3d& q : configurations()) {
    const std::vector<Eigen::Vector3d> p = hand_joint_positions(q);
    const Eigen::Isometry3d T = hand_bucket_pose(q);
    const Eigen::Vector3d tip = T * Eigen::Vector3d(kTipRadius, 0, 0);
    const Vec3 torque_origin = torque_tip + (tip - T.translation()).cross(Eigen::Vector3d(force));
    const Eigen::VectorXd tau = model.joint_torques(q, force, torque_origin);
    ASSERT_EQ(tau.size(), 3);
    for (int i = 0; i < 3; ++i) {
      const double expected = z.cross(tip - p[i]).dot(force) + z.dot(torque_tip);
      EXPECT_NEAR(tau[i], expected, 1e-8 * force.norm()) << "joint " << i << " q " << q.transpose();
    }
    // Virtual work: tau . qdot is the power of the wrench on the moving bucket (KDL's twist, a
    // code path apart from the Jacobian).
    const Eigen::Vector3d qdot(0.3, -0.5, 0.8);
    const Twist t = model.bucket_twist(q, qdot);
    EXPECT_NEAR(tau.dot(qdot), force.dot(t.linear) + torque_origin.dot(t.angular), 1e-8 * force.norm());
  }
  // At q = 0 (boom level, tip at x 3.80637 m, z -1.80747 m) a 1 kN downward push on the tip turns
  // the boom clockwise (negative about -y) with its 3.65637 m lever and the stick and bucket,
  // whose joints lie beyond the tip, counter-clockwise.
  const Eigen::VectorXd tau0 = model.joint_torques(Eigen::Vector3d::Zero(), Vec3(0, 0, -1000.0),
                                                   Vec3(model.tip_pose(Eigen::Vector3d::Zero()).translation() -
                                                        model.bucket_pose(Eigen::Vector3d::Zero()).translation())
                                                       .cross(Eigen::Vector3d(0, 0, -1000.0)));
  EXPECT_NEAR(tau0[0], -3656.36968, 1e-4);
  EXPECT_NEAR(tau0[1], 2043.63032, 1e-4);
  EXPECT_NEAR(tau0[2], 1106.09057, 1e-4);
  EXPECT_THROW(model.joint_torques(Eigen::Vector2d::Zero(), force, torque_tip), Error);
  EXPECT_THROW(model.joint_torques(Eigen::Vector3d::Zero(), Vec3(NAN, 0, 0), torque_tip), Error);
}

TEST(RobotModel, MaxPointSpeedBoundsEveryMotionWithinTheVelocityLimits) {
  // Random poses within the joint ranges and joint speeds at +-their URDF limits: the speed of a
  // point within `reach` of the bucket origin never exceeds the bound, which is also not loose.
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  const double reach = 1.2;  // m
  const double bound = model.max_point_speed(reach);
  ASSERT_TRUE(std::isfinite(bound));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const std::size_t n = model.num_joints();
  double fastest = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Eigen::VectorXd q(n), qd(n);
    for (std::size_t k = 0; k < n; ++k) {
      const JointInfo& j = model.joints()[k];
      q[k] = j.lower + (j.upper - j.lower) * u(rng);
      qd[k] = (u(rng) < 0.5 ? -1 : 1) * j.velocity_limit;
    }
    const Twist tw = model.bucket_twist(q, qd);
    // The fastest point at distance `reach` moves at |v + w x r| <= |v| + |w| reach; take the
    // point where w x r lines up with v when it can.
    const Eigen::Vector3d along = tw.angular.cross(tw.linear).normalized();
    const Eigen::Vector3d r = tw.linear.norm() > 0 && tw.angular.norm() > 0 ? Eigen::Vector3d(reach * along) : Eigen::Vector3d::Zero();
    const double v = (tw.linear + tw.angular.cross(r)).norm();
    ASSERT_LE(v, bound) << "q " << q.transpose() << " qdot " << qd.transpose();
    fastest = std::max(fastest, v);
  }
  EXPECT_GT(fastest, 0.5 * bound);  // the bound is of the size the arm reaches (measured 0.58)
  EXPECT_LT(model.max_point_speed(0.0), bound);
}

TEST(RobotModel, InverseKinematicsRoundTrip) {
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  for (const Eigen::Vector3d& q : configurations()) {
    const auto target = model.tip_planar_pose(q);
    const Eigen::VectorXd seed = (q + Eigen::Vector3d(0.15, -0.1, 0.2)).cwiseMax(Eigen::Vector3d(-0.55, -0.9, -1.7))
                                     .cwiseMin(Eigen::Vector3d(1.05, 0.75, 1.3));
    const Eigen::VectorXd sol = model.solve_tip_ik(target, seed);
    const auto got = model.tip_planar_pose(sol);
    EXPECT_NEAR(got.x, target.x, 1e-9);
    EXPECT_NEAR(got.z, target.z, 1e-9);
    EXPECT_NEAR(std::remainder(got.pitch - target.pitch, 2 * M_PI), 0.0, 1e-9);
    EXPECT_LT((sol - q).cwiseAbs().maxCoeff(), 1e-6) << "solution " << sol.transpose() << " for " << q.transpose();
    EXPECT_TRUE(model.within_limits(sol));
  }
}

TEST(RobotModel, InverseKinematicsRejectsUnreachableTargets) {
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  const std::string msg = error_of([&] { model.solve_tip_ik({20.0, 0.0, -1.5}, model.mid_configuration()); });
  EXPECT_THAT(msg, HasSubstr("x 20"));
  EXPECT_THAT(msg, HasSubstr("not reachable"));
  EXPECT_THAT(msg, HasSubstr(kPlainUrdf));
}

// ---------------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------------
TEST(RobotModelErrors, MissingFileNamesIt) {
  const std::string path = kSource + "/urdf/no_such_excavator.urdf";
  const std::string msg = error_of([&] { RobotModel::from_file(path); });
  EXPECT_THAT(msg, HasSubstr(path));
  EXPECT_THAT(msg, HasSubstr("does not exist"));
}

TEST(RobotModelErrors, MalformedUrdfNamesTheFile) {
  TempDir dir;
  const std::string not_xml = dir.write("broken.urdf", "<robot name='x'><link name='a'></robot");
  EXPECT_THAT(error_of([&] { RobotModel::from_file(not_xml); }), HasSubstr(not_xml));
  const std::string bad_joint = dir.write(
      "bad_joint.urdf",
      "<robot name='x'><link name='a'/><link name='b'/>"
      "<joint name='j' type='revolute'><parent link='a'/><child link='nope'/><axis xyz='0 1 0'/>"
      "<limit lower='0' upper='1' effort='1' velocity='1'/></joint></robot>");
  const std::string msg = error_of([&] { RobotModel::from_file(bad_joint); });
  EXPECT_THAT(msg, HasSubstr(bad_joint));
  EXPECT_THAT(msg, HasSubstr("malformed"));
}

TEST(RobotModelErrors, MissingBucketLinkNamesItAndListsTheLinks) {
  RobotModelOptions opt;
  opt.bucket_link = "shovel";
  const std::string msg = error_of([&] { RobotModel::from_file(kPlainUrdf, opt); });
  EXPECT_THAT(msg, HasSubstr("'shovel'"));
  EXPECT_THAT(msg, HasSubstr(kPlainUrdf));
  EXPECT_THAT(msg, HasSubstr("base, boom, bucket, bucket_tip, stick"));
}

TEST(RobotModelErrors, UnknownJointNamesAreNamed) {
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  std::string msg = error_of([&] { model.joint_index("swing_joint"); });
  EXPECT_THAT(msg, HasSubstr("'swing_joint'"));
  EXPECT_THAT(msg, HasSubstr("boom_joint, stick_joint, bucket_joint"));
  msg = error_of([&] { model.joint_vector({"stick_joint", "arm_joint", "boom_joint"}, {0, 0, 0}); });
  EXPECT_THAT(msg, HasSubstr("'arm_joint'"));
  msg = error_of([&] { model.joint_vector({"stick_joint", "boom_joint"}, {0, 0}); });
  EXPECT_THAT(msg, HasSubstr("bucket_joint"));
  // Any order is fine.
  const Eigen::VectorXd q = model.joint_vector({"bucket_joint", "boom_joint", "stick_joint"}, {0.3, 0.1, 0.2});
  EXPECT_EQ(q, Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(RobotModelErrors, JointValuesOutsideLimitsAreNamed) {
  const RobotModel model = RobotModel::from_file(kPlainUrdf);
  std::string msg = error_of([&] { model.check_limits(Eigen::Vector3d(0.0, 0.9, 0.0)); });
  EXPECT_THAT(msg, HasSubstr("'stick_joint'"));
  EXPECT_THAT(msg, HasSubstr("0.9"));
  EXPECT_THAT(msg, HasSubstr("[-0.9, 0.75]"));
  msg = error_of([&] { model.check_limits(Eigen::Vector3d(0.0, 0.0, -2.0)); });
  EXPECT_THAT(msg, HasSubstr("'bucket_joint'"));
  msg = error_of([&] { model.bucket_pose(Eigen::Vector3d(0.0, std::nan(""), 0.0)); });
  EXPECT_THAT(msg, HasSubstr("'stick_joint'"));
  msg = error_of([&] { model.bucket_pose(Eigen::Vector2d(0.0, 0.0)); });
  EXPECT_THAT(msg, HasSubstr("3 joints"));
  model.check_limits(Eigen::Vector3d(1.05, -0.9, 1.3));  // the limits themselves are fine
}

TEST(RobotModelErrors, MissingMeshNamesThePath) {
  TempDir dir;
  const std::string text = replace_all(read_file(kPlainUrdf), "package://soil_dem/urdf/meshes/bucket_plain.stl",
                                       "package://soil_dem/urdf/meshes/no_such_bucket.stl");
  const std::string urdf = dir.write("excavator.urdf", text);
  RobotModelOptions opt;
  opt.package_root = kSource;
  const std::string msg = error_of([&] { RobotModel::from_file(urdf, opt); });
  EXPECT_THAT(msg, HasSubstr(kSource + "/urdf/meshes/no_such_bucket.stl"));
  EXPECT_THAT(msg, HasSubstr("package://soil_dem/urdf/meshes/no_such_bucket.stl"));
  EXPECT_THAT(msg, HasSubstr("does not exist"));
  // Unreadable: a file that is not a mesh.
  const std::string junk = dir.write("junk.stl", "this is not a mesh");
  const std::string text2 = replace_all(read_file(kPlainUrdf), "package://soil_dem/urdf/meshes/bucket_plain.stl", junk);
  const std::string urdf2 = dir.write("excavator2.urdf", text2);
  const std::string msg2 = error_of([&] { RobotModel::from_file(urdf2, opt); });
  EXPECT_THAT(msg2, HasSubstr(junk));
  EXPECT_THAT(msg2, HasSubstr("cannot be read"));
}

// ---------------------------------------------------------------------------------------------
// Meshes
// ---------------------------------------------------------------------------------------------
// Numbers printed by scripts/generate_bucket.py (bbox to its 6 printed decimals; the STL stores
// float32).
constexpr std::size_t kPlainTriangles = 2956, kTeethTriangles = 2996, kMouthEdges = 92;
const Eigen::Vector3d kBboxMin(0.155551, -0.5, -0.270285);
const Eigen::Vector3d kPlainBboxMax(1.5, 0.5, 0.628777);
const Eigen::Vector3d kTeethBboxMax(1.616076, 0.5, 0.628777);
// Centroid of the cavity cross-section (the bucket's inertial origin in the URDF).
const Eigen::Vector3d kCavityCentre(0.69135, 0.0, 0.182397);

TEST(Mesh, BucketMeshesHaveTheGeneratedSizeAndBox) {
  const TriangleMesh plain = load_mesh_file(kSource + "/urdf/meshes/bucket_plain.stl");
  EXPECT_EQ(plain.num_triangles(), kPlainTriangles);
  EXPECT_EQ(plain.num_vertices(), 1525u);  // shared vertices joined, as the script wrote them
  EXPECT_LT((Eigen::Vector3d(plain.bbox_min()) - kBboxMin).cwiseAbs().maxCoeff(), 2e-6);
  EXPECT_LT((Eigen::Vector3d(plain.bbox_max()) - kPlainBboxMax).cwiseAbs().maxCoeff(), 2e-6);
  const TriangleMesh teeth = load_mesh_file(kSource + "/urdf/meshes/bucket_teeth.stl");
  EXPECT_EQ(teeth.num_triangles(), kTeethTriangles);
  EXPECT_EQ(teeth.num_vertices(), 1555u);
  EXPECT_LT((Eigen::Vector3d(teeth.bbox_min()) - kBboxMin).cwiseAbs().maxCoeff(), 2e-6);
  EXPECT_LT((Eigen::Vector3d(teeth.bbox_max()) - kTeethBboxMax).cwiseAbs().maxCoeff(), 2e-6);
  // Visual meshes: the same surface, double-sided.
  EXPECT_EQ(load_mesh_file(kSource + "/urdf/meshes/bucket_plain_visual.stl").num_triangles(), 2 * kPlainTriangles);
}

TEST(Mesh, BucketShellIsConsistentlyWoundOutwardAndOpenOnlyAtTheMouth) {
  const TriangleMesh m = load_mesh_file(kSource + "/urdf/meshes/bucket_plain.stl");
  // Shared vertices were joined: every directed edge once, interior edges in both directions.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : m.triangles) {
    for (int e = 0; e < 3; ++e) EXPECT_EQ(++directed[std::make_pair(t[e], t[(e + 1) % 3])], 1);
  }
  std::size_t boundary = 0;
  for (const auto& kv : directed) {
    if (!directed.count({kv.first.second, kv.first.first})) {
      ++boundary;
      // Open edges lie on the strike plane (the mouth): through the lip (1.5, y, 0) with the
      // mouth normal printed by the script.
      const Eigen::Vector3d n(0.2079, 0.0, -0.9781);
      const Eigen::Vector3d p = Eigen::Vector3d(m.vertices[kv.first.first]) - Eigen::Vector3d(1.5, 0, 0);
      EXPECT_NEAR(p.dot(n.normalized()), 0.0, 2e-4);
    }
  }
  EXPECT_EQ(boundary, kMouthEdges);
  // Convex cavity: every normal points away from its centre line.
  for (std::size_t i = 0; i < m.num_triangles(); ++i) {
    const auto& t = m.triangles[i];
    const Eigen::Vector3d c = (Eigen::Vector3d(m.vertices[t[0]]) + Eigen::Vector3d(m.vertices[t[1]]) +
                               Eigen::Vector3d(m.vertices[t[2]])) / 3.0;
    EXPECT_GT((c - kCavityCentre).dot(Eigen::Vector3d(m.area_normal(i))), 0.0) << "triangle " << i;
  }
}

TEST(Mesh, ScaleAndOriginAreApplied) {
  const TriangleMesh raw = load_mesh_file(kSource + "/urdf/meshes/bucket_plain.stl");
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  origin.translation() << 0.1, 0.2, 0.3;
  origin.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d scale(2.0, 1.0, 0.5);
  const TriangleMesh m = load_urdf_mesh(kSource + "/urdf/meshes/bucket_plain.stl", scale, origin);
  ASSERT_EQ(m.num_vertices(), raw.num_vertices());
  for (std::size_t i = 0; i < m.num_vertices(); ++i) {
    const Eigen::Vector3d v = raw.vertices[i];
    const Eigen::Vector3d expected(0.1 - v.y(), 0.2 + 2.0 * v.x(), 0.3 + 0.5 * v.z());
    EXPECT_LT((Eigen::Vector3d(m.vertices[i]) - expected).norm(), 1e-12);
  }
  EXPECT_LT((Eigen::Vector3d(m.bbox_min()) - Eigen::Vector3d(-0.4, 0.2 + 2 * 0.155551, 0.3 - 0.5 * 0.270285)).cwiseAbs().maxCoeff(), 4e-6);
  EXPECT_LT((Eigen::Vector3d(m.bbox_max()) - Eigen::Vector3d(0.6, 3.2, 0.3 + 0.5 * 0.628777)).cwiseAbs().maxCoeff(), 4e-6);
  // A mirroring scale keeps the normals on the outside (the winding is flipped back).
  const TriangleMesh mirrored = load_urdf_mesh(kSource + "/urdf/meshes/bucket_plain.stl", Eigen::Vector3d(-1, 1, 1),
                                               Eigen::Isometry3d::Identity());
  const Eigen::Vector3d centre(-kCavityCentre.x(), 0, kCavityCentre.z());
  for (std::size_t i = 0; i < mirrored.num_triangles(); i += 37) {
    const auto& t = mirrored.triangles[i];
    const Eigen::Vector3d c = (Eigen::Vector3d(mirrored.vertices[t[0]]) + Eigen::Vector3d(mirrored.vertices[t[1]]) +
                               Eigen::Vector3d(mirrored.vertices[t[2]])) / 3.0;
    EXPECT_GT((c - centre).dot(Eigen::Vector3d(mirrored.area_normal(i))), 0.0) << "triangle " << i;
  }
}

TEST(Mesh, RobotModelExposesTheBucketCollisionMeshInTheBucketFrame) {
  const RobotModel plain = RobotModel::from_file(kPlainUrdf);  // package root found above the URDF
  EXPECT_EQ(plain.bucket_collision_mesh().num_triangles(), kPlainTriangles);
  EXPECT_LT((Eigen::Vector3d(plain.bucket_collision_mesh().bbox_max()) - kPlainBboxMax).cwiseAbs().maxCoeff(), 2e-6);
  const RobotModel teeth = RobotModel::from_file(kTeethUrdf);
  EXPECT_EQ(teeth.bucket_collision_mesh().num_triangles(), kTeethTriangles);

  // A collision <origin> and scale in the URDF are honoured.
  TempDir dir;
  const std::string text = replace_all(
      replace_all(read_file(kPlainUrdf), "bucket_plain.stl\" scale=\"1 1 1\"", "bucket_plain.stl\" scale=\"2 1 0.5\""),
      "<collision>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>",
      "<collision>\n      <origin xyz=\"0.1 0.2 0.3\" rpy=\"0 0 1.5707963267948966\"/>");
  RobotModelOptions opt;
  opt.package_root = kSource;
  const RobotModel moved = RobotModel::from_string(text, "moved.urdf", opt);
  EXPECT_LT((Eigen::Vector3d(moved.bucket_collision_mesh().bbox_max()) - Eigen::Vector3d(0.6, 3.2, 0.3 + 0.5 * 0.628777))
                .cwiseAbs().maxCoeff(), 4e-6);
}

// ---------------------------------------------------------------------------------------------
// Resource resolution
// ---------------------------------------------------------------------------------------------
TEST(Resources, PackageUriResolvesAgainstThePackageRoot) {
  ResourceLocator loc;
  loc.package_root = kSource;
  EXPECT_EQ(package_name_at(kSource), "soil_dem");
  EXPECT_EQ(resolve_resource("package://soil_dem/urdf/meshes/bucket_plain.stl", loc),
            kSource + "/urdf/meshes/bucket_plain.stl");
  EXPECT_EQ(find_package_root(kSource + "/urdf/meshes"), kSource);
  EXPECT_EQ(load_mesh_file(resolve_resource("package://soil_dem/urdf/meshes/bucket_teeth.stl", loc)).num_triangles(),
            kTeethTriangles);
}

TEST(Resources, PackageUriSearchesRosPackagePath) {
  TempDir dir;
  dir.write("ws/src/pkg_a/package.xml", "<?xml version='1.0'?><package format='2'><name>pkg_a</name></package>");
  dir.write("ws/src/group/pkg_b/package.xml",
            "<package format='2'><!-- <name>decoy</name> --><name>pkg_b</name></package>");
  dir.write("ws/src/ignored/CATKIN_IGNORE", "");
  dir.write("ws/src/ignored/pkg_c/package.xml", "<package><name>pkg_c</name></package>");
  const std::string src = (dir.path() / "ws/src").string();
  ResourceLocator loc;
  loc.ros_package_path = "/nonexistent:" + src;
  EXPECT_EQ(resolve_resource("package://pkg_b/meshes/x.stl", loc), src + "/group/pkg_b/meshes/x.stl");
  EXPECT_EQ(resolve_resource("package://pkg_a/x.stl", loc), src + "/pkg_a/x.stl");
  EXPECT_THAT(error_of([&] { resolve_resource("package://pkg_c/x.stl", loc); }), HasSubstr("'pkg_c'"));
  // The environment variable is the default search path.
  const char* old = std::getenv("ROS_PACKAGE_PATH");
  const std::string saved = old ? old : "";
  setenv("ROS_PACKAGE_PATH", (src + "/pkg_a:" + src + "/group").c_str(), 1);
  EXPECT_EQ(resolve_resource("package://pkg_b/meshes/x.stl", {}), src + "/group/pkg_b/meshes/x.stl");
  EXPECT_EQ(resolve_resource("package://pkg_a/x.stl", {}), src + "/pkg_a/x.stl");
  const std::string msg = error_of([&] { resolve_resource("package://missing_pkg/m.stl", {}); });
  EXPECT_THAT(msg, HasSubstr("package://missing_pkg/m.stl"));
  EXPECT_THAT(msg, HasSubstr("'missing_pkg'"));
  if (old) {
    setenv("ROS_PACKAGE_PATH", saved.c_str(), 1);
  } else {
    unsetenv("ROS_PACKAGE_PATH");
  }
}

TEST(Resources, FileUrisAndPlainPaths) {
  const std::string mesh = kSource + "/urdf/meshes/bucket_plain.stl";
  EXPECT_EQ(resolve_resource("file://" + mesh), mesh);
  EXPECT_EQ(resolve_resource(mesh), mesh);
  ResourceLocator loc;
  loc.base_dir = kSource + "/urdf";
  EXPECT_EQ(resolve_resource("meshes/bucket_plain.stl", loc), mesh);
  EXPECT_THAT(error_of([&] { resolve_resource("http://example.com/b.stl", loc); }), HasSubstr("http://example.com/b.stl"));
  // A URDF with a relative and a file:// mesh path loads.
  TempDir dir;
  for (const std::string& uri : {std::string("file://") + mesh, std::string("meshes/bucket_plain.stl")}) {
    const std::string text = replace_all(read_file(kPlainUrdf), "package://soil_dem/urdf/meshes/bucket_plain.stl", uri);
    const std::string urdf = dir.write("urdf/excavator.urdf", text);
    fs::create_directories(dir.path() / "urdf/meshes");
    fs::copy_file(mesh, dir.path() / "urdf/meshes/bucket_plain.stl", fs::copy_options::overwrite_existing);
    EXPECT_EQ(RobotModel::from_file(urdf).bucket_collision_mesh().num_triangles(), kPlainTriangles) << uri;
  }
}

}  // namespace
}  // namespace soil_dem::tool
