// Tests of the joint velocity saturation between the trajectory follower and the bucket: a motion
// within the limits passes exactly, a faster one moves at the limit (joint by joint) and catches
// up, and switched off it passes unchanged but is still reported.
#include "soil_dem/tool/joint_limiter.h"

#include <gtest/gtest.h>

#include <vector>

namespace soil_dem::tool {
namespace {

std::vector<JointInfo> joints() {
  std::vector<JointInfo> j(3);
  j[0].name = "a", j[0].velocity_limit = 1.0;
  j[1].name = "b", j[1].velocity_limit = 0.5;
  j[2].name = "c";  // no limit in the URDF
  return j;
}

JointState at(double a, double b, double c, double va = 0, double vb = 0, double vc = 0) {
  JointState s;
  s.position = Eigen::Vector3d(a, b, c);
  s.velocity = Eigen::Vector3d(va, vb, vc);
  s.acceleration = Eigen::Vector3d(0.1, 0.2, 0.3);
  return s;
}

TEST(JointLimiter, MotionWithinTheLimitsPassesUnchanged) {
  JointLimiter l(joints(), true);
  l.reset(at(0, 0, 0), 0.0);
  const JointState& s = l.update(at(0.009, -0.004, 5.0, 0.9, -0.4, 500.0), 0.01);
  EXPECT_EQ(s.position[0], 0.009);
  EXPECT_EQ(s.position[1], -0.004);
  EXPECT_EQ(s.position[2], 5.0);  // an unlimited joint
  EXPECT_EQ(s.velocity[0], 0.9);
  EXPECT_EQ(s.acceleration[1], 0.2);
  EXPECT_TRUE(l.take_report().empty());
}

TEST(JointLimiter, FasterMotionMovesAtTheLimitAndCatchesUp) {
  JointLimiter l(joints(), true);
  l.reset(at(0, 0, 0), 0.0);
  // A jump commanded at 10 rad/s on both limited joints.
  double t = 0;
  for (int k = 0; k < 10; ++k) l.update(at(1.0, -1.0, 0, 10.0, -10.0), t += 0.01);
  EXPECT_NEAR(l.state().position[0], 0.1, 1e-12);
  EXPECT_NEAR(l.state().position[1], -0.05, 1e-12);
  EXPECT_NEAR(l.state().velocity[0], 1.0, 1e-12);
  EXPECT_NEAR(l.state().velocity[1], -0.5, 1e-12);
  // Asking again for the same instant changes nothing.
  l.update(at(1.0, -1.0, 0, 10.0, -10.0), t);
  EXPECT_NEAR(l.state().position[0], 0.1, 1e-12);
  const std::vector<JointLimitReport> r = l.take_report();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].joint, "a");
  EXPECT_EQ(r[0].allowed_speed, 1.0);
  EXPECT_EQ(r[0].asked_speed, 10.0);
  EXPECT_NEAR(r[0].max_lag, 0.99, 1e-12);  // after the first step: 1 - 0.01
  EXPECT_EQ(r[0].saturated_steps, 10);
  EXPECT_EQ(r[1].joint, "b");
  // The command holds; the joints catch up and stop there.
  for (int k = 0; k < 300; ++k) l.update(at(1.0, -1.0, 0), t += 0.01);
  EXPECT_EQ(l.state().position[0], 1.0);
  EXPECT_EQ(l.state().position[1], -1.0);
  EXPECT_EQ(l.state().velocity[1], 0.0);
}

TEST(JointLimiter, SwitchedOffFollowsButStillReports) {
  JointLimiter l(joints(), false);
  l.reset(at(0, 0, 0), 0.0);
  const JointState& s = l.update(at(1.0, 0, 0, 10.0), 0.01);
  EXPECT_EQ(s.position[0], 1.0);
  EXPECT_EQ(s.velocity[0], 10.0);
  const std::vector<JointLimitReport> r = l.take_report();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].asked_speed, 10.0);
  EXPECT_EQ(r[0].allowed_speed, 1.0);
}

}  // namespace
}  // namespace soil_dem::tool
