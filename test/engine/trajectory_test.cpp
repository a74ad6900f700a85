// Tests of joint trajectory sampling (joint_trajectory_controller semantics): linear, cubic
// (Hermite) and quintic segments against the analytic polynomials at and between waypoints, the
// hold before the start and after the end, joint matching by name, and each bad input (the
// message must name the waypoint and/or joint); and of the Cartesian arc path solved by IK.
#include "soil_dem/tool/trajectory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/tool/robot_model.h"

namespace soil_dem::tool {
namespace {

using ::testing::HasSubstr;

std::vector<JointInfo> three_joints() {
  std::vector<JointInfo> j(3);
  j[0].name = "a";
  j[1].name = "b";
  j[2].name = "c";
  for (auto& x : j) x.lower = -10, x.upper = 10;
  return j;
}

JointState state(const Eigen::VectorXd& p, const Eigen::VectorXd& v = {}, const Eigen::VectorXd& a = {}) {
  JointState s;
  s.position = p;
  s.velocity = v;
  s.acceleration = a;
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

// Independent reference: the polynomial of degree 2k-1 matching position (and velocity, and
// acceleration) at both ends, from a linear solve.
struct Poly {
  Eigen::VectorXd c;
  double p(double t) const {
    double s = 0;
    for (int k = c.size() - 1; k >= 0; --k) s = s * t + c[k];
    return s;
  }
  double v(double t) const {
    double s = 0;
    for (int k = c.size() - 1; k >= 1; --k) s = s * t + k * c[k];
    return s;
  }
  double a(double t) const {
    double s = 0;
    for (int k = c.size() - 1; k >= 2; --k) s = s * t + k * (k - 1) * c[k];
    return s;
  }
};

Poly fit(double T, const std::vector<double>& start, const std::vector<double>& end) {
  const int m = static_cast<int>(start.size());  // conditions per end: 1, 2 or 3
  const int n = 2 * m;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b(n);
  for (int d = 0; d < m; ++d) {
    for (int k = d; k < n; ++k) {
      double f = 1;
      for (int i = 0; i < d; ++i) f *= (k - i);
      A(d, k) = (k == d) ? f : 0.0;                    // at t = 0
      A(m + d, k) = f * std::pow(T, k - d);            // at t = T
    }
    b[d] = start[d];
    b[m + d] = end[d];
  }
  return {A.fullPivLu().solve(b)};
}

// ---------------------------------------------------------------------------------------------
// Sampling
// ---------------------------------------------------------------------------------------------
TEST(Trajectory, LinearSegmentsAndHolds) {
  JointTrajectory jt;
  jt.joint_names = {"a", "b", "c"};
  jt.points = {{1.0, {1.0, 2.0, 3.0}, {}, {}}, {3.0, {2.0, 0.0, 3.5}, {}, {}}};
  const Trajectory tr(jt, three_joints(), state(Eigen::Vector3d(0.5, 0.5, 0.5)));
  ASSERT_EQ(tr.segments().size(), 2u);
  EXPECT_EQ(tr.segments()[0].order, Trajectory::Order::linear);
  EXPECT_EQ(tr.segments()[0].from_waypoint, -1);
  EXPECT_DOUBLE_EQ(tr.duration(), 3.0);
  // From the current state to waypoint 0, then between the waypoints.
  for (double t : {0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 2.999}) {
    const JointState s = tr.sample(t);
    const Eigen::Vector3d p0 = t < 1 ? Eigen::Vector3d(0.5, 0.5, 0.5) : Eigen::Vector3d(1, 2, 3);
    const Eigen::Vector3d p1 = t < 1 ? Eigen::Vector3d(1, 2, 3) : Eigen::Vector3d(2, 0, 3.5);
    const double t0 = t < 1 ? 0 : 1, T = t < 1 ? 1 : 2;
    EXPECT_LT((s.position - (p0 + (p1 - p0) * (t - t0) / T)).norm(), 1e-12) << t;
    EXPECT_LT((s.velocity - (p1 - p0) / T).norm(), 1e-12) << t;
    EXPECT_LT(s.acceleration.norm(), 1e-12) << t;
  }
  EXPECT_LT((tr.sample(1.0).position - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  // Before the start: the current position; after the end: the last one, at rest.
  const JointState before = tr.sample(-1.0), after = tr.sample(10.0), at_end = tr.sample(3.0);
  EXPECT_EQ(before.position, Eigen::Vector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(before.velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(after.position, Eigen::Vector3d(2, 0, 3.5));
  EXPECT_EQ(after.velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(after.acceleration, Eigen::Vector3d::Zero());
  EXPECT_EQ(at_end.position, Eigen::Vector3d(2, 0, 3.5));
}

TEST(Trajectory, CubicHermiteSegments) {
  JointTrajectory jt;
  jt.joint_names = {"a", "b", "c"};
  jt.points = {{0.5, {1.0, 2.0, 3.0}, {0.5, -1.0, 0.0}, {}},
               {2.0, {2.0, 0.0, 3.5}, {-0.3, 0.2, 1.0}, {}},
               {2.7, {1.5, 0.5, 3.0}, {0.0, 0.0, 0.0}, {}}};
  const Eigen::Vector3d p_cur(0.0, 1.0, 2.0), v_cur(0.2, 0.0, -0.4);
  const Trajectory tr(jt, three_joints(), state(p_cur, v_cur));
  ASSERT_EQ(tr.segments().size(), 3u);
  for (const auto& s : tr.segments()) EXPECT_EQ(s.order, Trajectory::Order::cubic);
  struct Knot {
    double t;
    Eigen::Vector3d p, v;
  };
  std::vector<Knot> knots{{0.0, p_cur, v_cur}};
  for (const auto& pt : jt.points) {
    knots.push_back({pt.time_from_start, Eigen::Vector3d(pt.positions.data()), Eigen::Vector3d(pt.velocities.data())});
  }
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const Knot &A = knots[k], &B = knots[k + 1];
    const double T = B.t - A.t;
    for (double f : {0.0, 0.1, 0.33, 0.5, 0.8, 0.999}) {
      const double tau = f * T;
      // Hermite basis
      const double h00 = 2 * f * f * f - 3 * f * f + 1, h10 = f * f * f - 2 * f * f + f;
      const double h01 = -2 * f * f * f + 3 * f * f, h11 = f * f * f - f * f;
      const Eigen::Vector3d p = h00 * A.p + h10 * T * A.v + h01 * B.p + h11 * T * B.v;
      const JointState s = tr.sample(A.t + tau);
      EXPECT_LT((s.position - p).norm(), 1e-12) << "segment " << k << " f " << f;
      for (int j = 0; j < 3; ++j) {
        const Poly ref = fit(T, {A.p[j], A.v[j]}, {B.p[j], B.v[j]});
        EXPECT_NEAR(s.velocity[j], ref.v(tau), 1e-10);
        EXPECT_NEAR(s.acceleration[j], ref.a(tau), 1e-9);
      }
    }
    // At the waypoints: positions and velocities as given.
    const JointState at = tr.sample(B.t);
    if (k + 2 < knots.size()) {
      EXPECT_LT((at.position - B.p).norm(), 1e-12);
      EXPECT_LT((at.velocity - B.v).norm(), 1e-12);
    }
  }
}

TEST(Trajectory, QuinticSegments) {
  JointTrajectory jt;
  jt.joint_names = {"a", "b", "c"};
  jt.points = {{0.0, {1.0, 2.0, 3.0}, {0.5, -1.0, 0.0}, {0.0, 1.0, -2.0}},
               {1.5, {2.0, 0.0, 3.5}, {-0.3, 0.2, 1.0}, {1.0, 0.0, 0.5}},
               {2.5, {1.5, 0.5, 3.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}};
  // First waypoint at t = 0: no segment from the current state.
  const Trajectory tr(jt, three_joints(), state(Eigen::Vector3d(7, 7, 7)));
  ASSERT_EQ(tr.segments().size(), 2u);
  EXPECT_EQ(tr.segments()[0].from_waypoint, 0);
  for (std::size_t k = 0; k + 1 < jt.points.size(); ++k) {
    const TrajectoryPoint &A = jt.points[k], &B = jt.points[k + 1];
    EXPECT_EQ(tr.segments()[k].order, Trajectory::Order::quintic);
    const double T = B.time_from_start - A.time_from_start;
    for (int j = 0; j < 3; ++j) {
      const Poly ref = fit(T, {A.positions[j], A.velocities[j], A.accelerations[j]},
                           {B.positions[j], B.velocities[j], B.accelerations[j]});
      for (double f : {0.0, 0.2, 0.5, 0.77, 1.0}) {
        const double tau = f * T;
        const double t = A.time_from_start + tau;
        if (f == 1.0 && k + 2 == jt.points.size()) continue;  // the end holds at rest
        const JointState s = tr.sample(t);
        EXPECT_NEAR(s.position[j], ref.p(tau), 1e-12) << k << " " << j << " " << f;
        EXPECT_NEAR(s.velocity[j], ref.v(tau), 1e-11) << k << " " << j << " " << f;
        EXPECT_NEAR(s.acceleration[j], ref.a(tau), 1e-10) << k << " " << j << " " << f;
      }
    }
  }
  // Before the first waypoint (t < 0): its position, at rest (the current state plays no part).
  EXPECT_EQ(tr.sample(-0.5).position, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(tr.sample(-0.5).velocity, Eigen::Vector3d::Zero());
  // Acceleration boundary values are met at the waypoints.
  EXPECT_LT((tr.sample(1.5).acceleration - Eigen::Vector3d(1.0, 0.0, 0.5)).norm(), 1e-10);
}

TEST(Trajectory, MixedDerivativesUseTheLowerOrder) {
  JointTrajectory jt;
  jt.joint_names = {"a", "b", "c"};
  jt.points = {{1.0, {1, 1, 1}, {0, 0, 0}, {0, 0, 0}}, {2.0, {2, 2, 2}, {0, 0, 0}, {}}, {3.0, {3, 3, 3}, {}, {}}};
  const Trajectory tr(jt, three_joints(), state(Eigen::Vector3d::Zero()));  // current: positions only
  ASSERT_EQ(tr.segments().size(), 3u);
  EXPECT_EQ(tr.segments()[0].order, Trajectory::Order::linear);
  EXPECT_EQ(tr.segments()[1].order, Trajectory::Order::cubic);
  EXPECT_EQ(tr.segments()[2].order, Trajectory::Order::linear);
  const Trajectory tr2(jt, three_joints(), state(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()));
  EXPECT_EQ(tr2.segments()[0].order, Trajectory::Order::quintic);
}

TEST(Trajectory, JointsAreMatchedByNameInAnyOrderAndUnnamedJointsHold) {
  JointTrajectory jt;
  jt.joint_names = {"c", "a"};  // b is not named
  jt.points = {{1.0, {3.0, 1.0}, {}, {}}, {2.0, {5.0, -1.0}, {}, {}}};
  const Trajectory tr(jt, three_joints(), state(Eigen::Vector3d(0.0, 0.25, 1.0)));
  EXPECT_EQ(tr.joint_names(), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_LT((tr.sample(1.0).position - Eigen::Vector3d(1.0, 0.25, 3.0)).norm(), 1e-12);
  EXPECT_LT((tr.sample(1.5).position - Eigen::Vector3d(0.0, 0.25, 4.0)).norm(), 1e-12);
  EXPECT_LT((tr.sample(0.5).position - Eigen::Vector3d(0.5, 0.25, 2.0)).norm(), 1e-12);
  EXPECT_EQ(tr.sample(9.0).position, Eigen::Vector3d(-1.0, 0.25, 5.0));
}

// ---------------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------------
JointTrajectory good() {
  JointTrajectory jt;
  jt.joint_names = {"a", "b", "c"};
  jt.points = {{0.5, {1, 1, 1}, {0, 0, 0}, {}}, {1.0, {2, 2, 2}, {0, 0, 0}, {}}, {1.5, {3, 3, 3}, {0, 0, 0}, {}}};
  return jt;
}

std::string build_error(const JointTrajectory& jt, const JointState& cur = state(Eigen::Vector3d::Zero())) {
  return error_of([&] { Trajectory(jt, three_joints(), cur); });
}

TEST(TrajectoryErrors, TimesMustIncreaseStrictly) {
  JointTrajectory jt = good();
  jt.points[2].time_from_start = 1.0;
  std::string msg = build_error(jt);
  EXPECT_THAT(msg, HasSubstr("waypoint 2"));
  EXPECT_THAT(msg, HasSubstr("waypoint 1"));
  EXPECT_THAT(msg, HasSubstr("increase strictly"));
  jt = good();
  jt.points[1].time_from_start = 0.2;
  EXPECT_THAT(build_error(jt), HasSubstr("waypoint 1"));
  jt = good();
  jt.points[0].time_from_start = -0.1;
  EXPECT_THAT(build_error(jt), HasSubstr("waypoint 0: time_from_start -0.1 is negative"));
  jt = good();
  jt.points[1].time_from_start = std::nan("");
  EXPECT_THAT(build_error(jt), HasSubstr("waypoint 1: time_from_start is not finite"));
}

TEST(TrajectoryErrors, NonFiniteValuesNameWaypointAndJoint) {
  JointTrajectory jt = good();
  jt.points[1].positions[2] = std::nan("");
  std::string msg = build_error(jt);
  EXPECT_THAT(msg, HasSubstr("waypoint 1"));
  EXPECT_THAT(msg, HasSubstr("positions of joint 'c'"));
  jt = good();
  jt.points[2].velocities[0] = INFINITY;
  msg = build_error(jt);
  EXPECT_THAT(msg, HasSubstr("waypoint 2"));
  EXPECT_THAT(msg, HasSubstr("velocities of joint 'a'"));
  jt = good();
  jt.points[0].accelerations = {0, std::nan(""), 0};
  msg = build_error(jt);
  EXPECT_THAT(msg, HasSubstr("waypoint 0"));
  EXPECT_THAT(msg, HasSubstr("accelerations of joint 'b'"));
}

TEST(TrajectoryErrors, SizesMustMatch) {
  JointTrajectory jt = good();
  jt.points[1].positions = {1, 2};
  EXPECT_THAT(build_error(jt), HasSubstr("waypoint 1: positions has 2 values, expected 3"));
  jt = good();
  jt.points[2].velocities = {1, 2, 3, 4};
  EXPECT_THAT(build_error(jt), HasSubstr("waypoint 2: velocities has 4 values, expected 3"));
  jt = good();
  jt.points[0].velocities.clear();
  jt.points[0].accelerations = {0, 0, 0};
  EXPECT_THAT(build_error(jt), HasSubstr("waypoint 0: accelerations are given without velocities"));
  jt = good();
  jt.points.clear();
  EXPECT_THAT(build_error(jt), HasSubstr("no waypoints"));
  jt = good();
  jt.joint_names.clear();
  EXPECT_THAT(build_error(jt), HasSubstr("no joint names"));
  EXPECT_THAT(build_error(good(), state(Eigen::Vector2d::Zero())), HasSubstr("current state position has 2 values"));
}

TEST(TrajectoryErrors, JointNamesMustExistOnce) {
  JointTrajectory jt = good();
  jt.joint_names[1] = "swing";
  std::string msg = build_error(jt);
  EXPECT_THAT(msg, HasSubstr("joint 'swing' is not a joint of the model"));
  EXPECT_THAT(msg, HasSubstr("a, b, c"));
  jt = good();
  jt.joint_names[2] = "a";
  EXPECT_THAT(build_error(jt), HasSubstr("joint 'a' is named twice"));
}

TEST(TrajectoryErrors, JointLimitsAreEnforced) {
  JointTrajectory jt = good();
  jt.points[1].positions[1] = 10.5;
  std::string msg = build_error(jt);
  EXPECT_THAT(msg, HasSubstr("waypoint 1: joint 'b' position 10.5 is outside its limits [-10, 10]"));
  // Between waypoints: a cubic overshoot.
  jt = good();
  jt.points[1].positions = {9.5, 2, 2};
  jt.points[1].velocities = {60, 0, 0};
  msg = build_error(jt);
  EXPECT_THAT(msg, HasSubstr("joint 'a'"));
  EXPECT_THAT(msg, HasSubstr("between waypoint"));
  EXPECT_THAT(msg, HasSubstr("outside its limits"));
  EXPECT_THAT(build_error(good(), state(Eigen::Vector3d(0, -11, 0))), HasSubstr("current state: joint 'b' position -11"));
}

// ---------------------------------------------------------------------------------------------
// Cartesian arc ("Excavator buckets" n.d.: radius 3.20 m, tip speed 0.41 m/s; docs/references.md)
// ---------------------------------------------------------------------------------------------
ArcPath dig_arc() {
  ArcPath p;
  p.centre_x = 6.0;
  p.centre_z = 2.7;  // the lowest point is 0.5 m below the ground (z = 0 at the base origin)
  p.radius = 3.20;
  p.start_angle = -1.0;
  p.sweep = -1.14;  // clockwise: from the far side under the centre towards the machine
  p.tip_speed = 0.41;
  p.pitch_mode = ArcPath::PitchMode::follow_arc;
  p.pitch_offset = -0.35;
  p.sample_interval = 0.05;
  return p;
}

TEST(ArcTrajectory, FollowsTheArcAtTheTipSpeed) {
  const RobotModel model = RobotModel::from_file(std::string(SOIL_DEM_SOURCE_DIR) + "/urdf/excavator_plain.urdf");
  const ArcPath path = dig_arc();
  const JointTrajectory jt = arc_trajectory(model, path, model.mid_configuration());
  const double T = arc_duration(path);
  EXPECT_NEAR(T, 3.2 * 1.14 / 0.41, 1e-12);
  ASSERT_EQ(jt.points.size(), static_cast<std::size_t>(std::ceil(T / 0.05)) + 1);
  EXPECT_EQ(jt.joint_names, model.joint_names());
  for (std::size_t i = 0; i < jt.points.size(); ++i) {
    const auto& pt = jt.points[i];
    const auto target = arc_point(path, pt.time_from_start);
    const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(pt.positions.data(), 3);
    const auto got = model.tip_planar_pose(q);
    EXPECT_NEAR(got.x, target.x, 1e-9);
    EXPECT_NEAR(got.z, target.z, 1e-9);
    EXPECT_NEAR(std::remainder(got.pitch - target.pitch, 2 * M_PI), 0.0, 1e-9);
    const Eigen::VectorXd qd = Eigen::Map<const Eigen::VectorXd>(pt.velocities.data(), 3);
    const Twist tw = model.tip_twist(q, qd);
    EXPECT_NEAR(tw.linear.norm(), 0.41, 1e-9);
    EXPECT_NEAR(tw.angular.y(), 0.41 / 3.2, 1e-9);  // clockwise pitch rate: +y
  }
  // Sampled with the controller semantics between the waypoints, the tip stays on the circle.
  const Trajectory tr(jt, model.joints(), state(Eigen::Map<const Eigen::VectorXd>(jt.points[0].positions.data(), 3)));
  double worst = 0;
  for (double t = 0; t <= T; t += 0.0123) {
    const auto p = model.tip_planar_pose(tr.sample(t).position);
    worst = std::max(worst, std::abs(std::hypot(p.x - path.centre_x, p.z - path.centre_z) - path.radius));
  }
  EXPECT_LT(worst, 1e-5);
  const auto start = model.tip_planar_pose(tr.sample(0).position);
  EXPECT_NEAR(start.x, 6.0 + 3.2 * std::cos(-1.0), 1e-9);
}

TEST(ArcTrajectory, UnreachablePointIsNamed) {
  const RobotModel model = RobotModel::from_file(std::string(SOIL_DEM_SOURCE_DIR) + "/urdf/excavator_plain.urdf");
  ArcPath path = dig_arc();
  path.centre_x = 9.0;  // the far end of the arc is out of reach
  const std::string msg = error_of([&] { arc_trajectory(model, path, model.mid_configuration()); });
  EXPECT_THAT(msg, HasSubstr("arc path point 0 of"));
  EXPECT_THAT(msg, HasSubstr("not reachable"));
  path = dig_arc();
  path.radius = -1;
  EXPECT_THAT(error_of([&] { arc_trajectory(model, path, model.mid_configuration()); }), HasSubstr("radius"));
  path = dig_arc();
  path.tip_speed = 0;
  EXPECT_THAT(error_of([&] { arc_trajectory(model, path, model.mid_configuration()); }), HasSubstr("tip_speed"));
}

}  // namespace
}  // namespace soil_dem::tool
