// Tests of the live trajectory follower (joint_trajectory_controller replacement semantics):
// hold before any command, a command in the future waits for its start time, a replacement
// mid-motion takes over at its start time from the state reached then (continuous position and
// velocity), past waypoints are dropped, an all-past command and invalid commands are rejected
// and leave the motion unchanged, the arm holds after the end, and an empty trajectory stops it.
#include "soil_dem/tool/trajectory_follower.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace soil_dem::tool {
namespace {

using ::testing::HasSubstr;

Eigen::VectorXd q2(double a, double b) {
  Eigen::VectorXd q(2);
  q << a, b;
  return q;
}

std::vector<JointInfo> two_joints() {
  std::vector<JointInfo> j(2);
  j[0].name = "boom";
  j[1].name = "stick";
  for (auto& x : j) x.lower = -2, x.upper = 2;
  return j;
}

JointTrajectory linear_to(double a, double b, double t) {
  JointTrajectory jt;
  jt.joint_names = {"boom", "stick"};
  jt.points.push_back({t, {a, b}, {}, {}});
  return jt;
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

TEST(TrajectoryFollower, HoldsInitialPositionUntilCommanded) {
  TrajectoryFollower f(two_joints(), q2(0.1, -0.2));
  const JointState s = f.sample(5.0);
  EXPECT_EQ(s.position[0], 0.1);
  EXPECT_EQ(s.position[1], -0.2);
  EXPECT_EQ(s.velocity.norm(), 0.0);
  EXPECT_EQ(f.end_time(), -std::numeric_limits<double>::infinity());
}

TEST(TrajectoryFollower, LinearCommandFromNowReachesWaypointAndHolds) {
  TrajectoryFollower f(two_joints(), q2(0.0, 0.0));
  EXPECT_EQ(f.command(linear_to(1.0, -1.0, 2.0), 3.0, 3.0), 0u);
  EXPECT_DOUBLE_EQ(f.sample(4.0).position[0], 0.5);   // halfway along the linear segment
  EXPECT_DOUBLE_EQ(f.sample(4.0).position[1], -0.5);
  EXPECT_DOUBLE_EQ(f.sample(5.0).position[0], 1.0);
  EXPECT_DOUBLE_EQ(f.sample(9.0).position[0], 1.0);   // holds after the end
  EXPECT_EQ(f.sample(9.0).velocity.norm(), 0.0);
  EXPECT_DOUBLE_EQ(f.end_time(), 5.0);
}

TEST(TrajectoryFollower, FutureCommandWaitsForItsStartTime) {
  TrajectoryFollower f(two_joints(), q2(0.0, 0.0));
  f.command(linear_to(1.0, 0.0, 1.0), /*start*/ 10.0, /*now*/ 2.0);
  EXPECT_EQ(f.sample(9.999).position[0], 0.0);
  EXPECT_DOUBLE_EQ(f.sample(10.5).position[0], 0.5);
}

TEST(TrajectoryFollower, ReplacementTakesOverAtItsStartTimeFromTheStateThen) {
  TrajectoryFollower f(two_joints(), q2(0.0, 0.0));
  // First: cubic with velocities from 0 to 1 over [0, 4] s (zero end velocity).
  JointTrajectory first;
  first.joint_names = {"boom", "stick"};
  first.points.push_back({4.0, {1.0, 0.0}, {0.0, 0.0}, {}});
  f.command(first, 0.0, 0.0);
  const JointState at2 = f.sample(2.0);
  const JointState at3 = f.sample(3.0);
  // Replacement stamped at t = 3 s, sent at t = 2 s: the first motion continues until 3 s.
  JointTrajectory second;
  second.joint_names = {"stick", "boom"};  // any order
  second.points.push_back({1.0, {0.5, -1.0}, {0.0, 0.0}, {}});
  f.command(second, 3.0, 2.0);
  EXPECT_EQ(f.sample(2.0).position, at2.position);
  EXPECT_EQ(f.sample(3.0).position, at3.position);
  // Continuous in position and velocity across the switch (a cubic from the state at 3 s).
  const JointState before = f.sample(3.0 - 1e-7), after = f.sample(3.0 + 1e-7);
  EXPECT_NEAR((after.position - before.position).norm(), 0.0, 1e-6);
  EXPECT_NEAR((after.velocity - before.velocity).norm(), 0.0, 1e-5);
  EXPECT_GT(at3.velocity[0], 0.0);
  EXPECT_NEAR(after.velocity[0], at3.velocity[0], 1e-5);
  // It ends at the replacement's waypoint, matched by name.
  EXPECT_DOUBLE_EQ(f.sample(4.0).position[0], -1.0);
  EXPECT_DOUBLE_EQ(f.sample(4.0).position[1], 0.5);
  EXPECT_DOUBLE_EQ(f.end_time(), 4.0);
}

TEST(TrajectoryFollower, PastWaypointsAreDroppedAndAllPastIsRejected) {
  TrajectoryFollower f(two_joints(), q2(0.0, 0.0));
  JointTrajectory jt;
  jt.joint_names = {"boom", "stick"};
  jt.points.push_back({1.0, {0.2, 0.0}, {}, {}});
  jt.points.push_back({2.0, {0.4, 0.0}, {}, {}});
  jt.points.push_back({4.0, {0.8, 0.0}, {}, {}});
  // Stamped at 0, arriving at 2.5 s: waypoints at 1 and 2 s are gone; linear from the held 0 at
  // 2.5 s to 0.8 at 4 s.
  EXPECT_EQ(f.command(jt, 0.0, 2.5), 2u);
  EXPECT_DOUBLE_EQ(f.sample(2.5).position[0], 0.0);
  EXPECT_NEAR(f.sample(3.25).position[0], 0.4, 1e-12);
  const std::string msg = error_of([&] { f.command(jt, 0.0, 5.0); });
  EXPECT_THAT(msg, HasSubstr("in the past"));
  EXPECT_DOUBLE_EQ(f.sample(4.0).position[0], 0.8);  // previous motion kept
}

TEST(TrajectoryFollower, InvalidCommandsAreRejectedAndTheMotionIsKept) {
  TrajectoryFollower f(two_joints(), q2(0.0, 0.0));
  f.command(linear_to(1.0, 1.0, 2.0), 0.0, 0.0);
  const JointState mid = f.sample(1.0);

  JointTrajectory unknown = linear_to(0.5, 0.5, 1.0);
  unknown.joint_names[1] = "wrist";
  EXPECT_THAT(error_of([&] { f.command(unknown, 0.5, 0.5); }), HasSubstr("wrist"));

  JointTrajectory nan = linear_to(std::nan(""), 0.5, 1.0);
  EXPECT_THAT(error_of([&] { f.command(nan, 0.5, 0.5); }), HasSubstr("boom"));

  JointTrajectory order = linear_to(0.5, 0.5, 1.0);
  order.points.push_back({1.0, {0.6, 0.6}, {}, {}});
  EXPECT_THAT(error_of([&] { f.command(order, 0.5, 0.5); }), HasSubstr("increas"));

  JointTrajectory limits = linear_to(3.0, 0.5, 1.0);
  EXPECT_THAT(error_of([&] { f.command(limits, 0.5, 0.5); }), HasSubstr("limit"));

  EXPECT_THAT(error_of([&] { f.command(linear_to(0.1, 0.1, 1.0), std::nan(""), 0.5); }), HasSubstr("start time"));

  EXPECT_EQ(f.sample(1.0).position, mid.position);
  EXPECT_DOUBLE_EQ(f.sample(2.0).position[0], 1.0);
  EXPECT_EQ(f.accepted(), 1);
}

TEST(TrajectoryFollower, EmptyTrajectoryStopsAndHoldsThePositionReachedNow) {
  TrajectoryFollower f(two_joints(), q2(0.0, 0.0));
  f.command(linear_to(1.0, 1.0, 2.0), 0.0, 0.0);
  f.command(linear_to(-1.0, 0.0, 1.0), 1.5, 0.5);  // pending: would take over at 1.5 s
  JointTrajectory stop;
  stop.joint_names = {"boom", "stick"};
  // Stamped in the past; a stop acts now regardless.
  EXPECT_EQ(f.command(stop, 0.0, 1.0), 0u);
  // Linear 0 -> 1 over 2 s is at 0.5 at 1 s: there the arm stays, the pending command is gone.
  for (double t : {1.0, 1.5, 2.0, 10.0}) {
    const JointState s = f.sample(t);
    EXPECT_NEAR(s.position[0], 0.5, 1e-12) << "t = " << t;
    EXPECT_NEAR(s.position[1], 0.5, 1e-12) << "t = " << t;
    EXPECT_EQ(s.velocity.norm(), 0.0) << "t = " << t;
    EXPECT_EQ(s.acceleration.norm(), 0.0) << "t = " << t;
  }
  EXPECT_EQ(f.end_time(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(f.accepted(), 3);
  // Without joint names too (the controller does not look at them), also while holding.
  EXPECT_EQ(f.command(JointTrajectory{}, 0.0, 3.0), 0u);
  EXPECT_EQ(f.accepted(), 4);
  // The next command starts from the held position: linear to stick 1.5 from 4 s to 5 s.
  f.command(linear_to(0.5, 1.5, 1.0), 4.0, 4.0);
  EXPECT_NEAR(f.sample(4.5).position[1], 1.0, 1e-12);
  EXPECT_NEAR(f.sample(4.5).position[0], 0.5, 1e-12);
}

TEST(TrajectoryFollower, HoldDropsCommandsAndInitialPositionIsChecked) {
  TrajectoryFollower f(two_joints(), q2(0.0, 0.0));
  f.command(linear_to(1.0, 1.0, 2.0), 0.0, 0.0);
  f.hold(q2(-0.5, 0.5));
  EXPECT_EQ(f.sample(1.0).position[0], -0.5);
  EXPECT_THAT(error_of([&] { TrajectoryFollower(two_joints(), q2(5.0, 0.0)); }), HasSubstr("boom"));
  EXPECT_THAT(error_of([&] { f.hold(Eigen::VectorXd::Zero(3)); }), HasSubstr("3 joint positions"));
}

}  // namespace
}  // namespace soil_dem::tool
