// Time-weighted mean of the tool wrench over an output interval (tool/wrench_average.h).
#include <gtest/gtest.h>

#include <cmath>

#include "soil_dem/tool/wrench_average.h"

namespace soil_dem {
namespace {

using tool::WrenchAverager;

Eigen::Isometry3d rot_z(double angle, const Vec3& origin = Vec3::Zero()) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = origin;
  return T;
}

TEST(WrenchAverage, ConstantWrenchGivesItself) {
  WrenchAverager a;
  const Vec3 f(120.0, -35.0, 980.0), tau(-4.0, 17.5, 0.25);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Vec3(5, 0, 1);
  double total = 0;
  for (int k = 0; k < 97; ++k) {
    const double dt = 1e-4 * (1 + k % 7);  // uneven steps
    a.add(f, tau, T, dt);
    total += dt;
  }
  EXPECT_EQ(a.samples(), 97);
  EXPECT_NEAR(a.duration(), total, 1e-15);
  EXPECT_LT((a.mean_force_world() - f).norm(), 1e-12 * f.norm());
  EXPECT_LT((a.mean_torque_world() - tau).norm(), 1e-12 * tau.norm());
  // A fixed pose: the body-frame mean is the world mean seen from the body.
  const Eigen::Matrix3d Rt = T.linear().transpose();
  EXPECT_LT((a.mean_force_body() - Rt * f).norm(), 1e-12 * f.norm());
  EXPECT_LT((a.mean_torque_body() - Rt * tau).norm(), 1e-12 * tau.norm());
}

// A ramp f(t) = f0 + f1 t sampled at the middle of each (uneven) step: the time-weighted mean
// over [0, T] is the ramp at T / 2 (the midpoint rule is exact for a linear function).
TEST(WrenchAverage, LinearRampGivesTheMidpoint) {
  WrenchAverager a;
  const Vec3 f0(10, -2, 400), f1(300, 50, -80), t0(1, 1, 1), t1(-6, 2, 0.5);
  double t = 0;
  for (int k = 0; k < 200; ++k) {
    const double dt = 2e-3 * (1 + 0.5 * std::sin(k));
    const double mid = t + 0.5 * dt;
    a.add(f0 + f1 * mid, t0 + t1 * mid, Eigen::Isometry3d::Identity(), dt);
    t += dt;
  }
  const Vec3 f_mid = f0 + f1 * (0.5 * t), t_mid = t0 + t1 * (0.5 * t);
  EXPECT_LT((a.mean_force_world() - f_mid).norm(), 1e-10 * f_mid.norm());
  EXPECT_LT((a.mean_torque_world() - t_mid).norm(), 1e-10 * t_mid.norm());
  EXPECT_LT((a.mean_force_body() - f_mid).norm(), 1e-10 * f_mid.norm());
  // Sampled at the end of each equal step instead, the mean is late by half a step.
  WrenchAverager b;
  const double dt = 1e-3;
  for (int k = 1; k <= 500; ++k) b.add(f0 + f1 * (k * dt), t0, Eigen::Isometry3d::Identity(), dt);
  const Vec3 expected = f0 + f1 * (0.5 * 500 * dt + 0.5 * dt);
  EXPECT_LT((b.mean_force_world() - expected).norm(), 1e-10 * expected.norm());
}

// Joint torques ride along with the same time weights; without them the mean is empty.
TEST(WrenchAverage, JointTorquesAreTimeWeighted) {
  WrenchAverager a;
  const Eigen::Vector3d j0(1000, -250, 40), j1(-300, 90, 12);
  double t = 0;
  for (int k = 0; k < 100; ++k) {
    const double dt = 1e-3 * (1 + 0.5 * std::cos(k));
    a.add(Vec3::Zero(), Vec3::Zero(), Eigen::Isometry3d::Identity(), dt, j0 + j1 * (t + 0.5 * dt));
    t += dt;
  }
  const Eigen::Vector3d mid = j0 + j1 * (0.5 * t);
  ASSERT_EQ(a.mean_joint_torques().size(), 3);
  EXPECT_LT((a.mean_joint_torques() - mid).norm(), 1e-10 * mid.norm());
  EXPECT_THROW(a.add(Vec3::Zero(), Vec3::Zero(), Eigen::Isometry3d::Identity(), 1e-3, Eigen::VectorXd::Zero(2)),
               Error);
  a.reset();
  a.add(Vec3(1, 2, 3), Vec3::Zero(), Eigen::Isometry3d::Identity(), 1e-3);
  EXPECT_EQ(a.mean_joint_torques().size(), 0);
}

// A bucket turning at omega about z under a constant world force F x: in the body frame the force
// is F (cos wt, -sin wt, 0); its mean over [0, T] is F (sin wT, cos wT - 1, 0) / (wT). The
// torque about the (moving) body origin transforms the same way.
TEST(WrenchAverage, BodyFrameMeanOfATurningBucket) {
  const double F = 1500, tau = 80, w = 0.9, T = 2.0;
  const int n = 20000;
  const double dt = T / n;
  WrenchAverager a;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * dt;
    a.add(Vec3(F, 0, 0), Vec3(0, tau, 0), rot_z(w * t, Vec3(3 + t, 0, -0.2 * t)), dt);
  }
  const double wT = w * T;
  const Vec3 f_body = F * Vec3(std::sin(wT), std::cos(wT) - 1, 0) / wT;
  // (0, tau, 0) in a frame turned by wt about z: tau (sin wt, cos wt, 0); mean tau (1 - cos wT, sin wT, 0) / wT.
  const Vec3 t_body = tau * Vec3(1 - std::cos(wT), std::sin(wT), 0) / wT;
  EXPECT_LT((a.mean_force_body() - f_body).norm(), 1e-7 * F);
  EXPECT_LT((a.mean_torque_body() - t_body).norm(), 1e-7 * tau);
  EXPECT_LT((a.mean_force_world() - Vec3(F, 0, 0)).norm(), 1e-9 * F);
  EXPECT_LT((a.mean_torque_world() - Vec3(0, tau, 0)).norm(), 1e-9 * tau);
}

TEST(WrenchAverage, TorqueAboutTheWorldOriginOfAMovingBucket) {
  // A constant force on a bucket whose origin moves along x: the torque about the world origin
  // is the mean of p x f, here (mean p) x f because p is linear in time, plus the body torque.
  WrenchAverager a;
  const Vec3 f(0.0, 0.0, 1000.0), tau(0.0, 50.0, 0.0);
  for (int k = 0; k < 100; ++k) a.add(f, tau, rot_z(0.0, Vec3(5.0 + 0.01 * k, 0.0, -0.1)), 1e-3);
  const Vec3 p_mean(5.0 + 0.01 * 49.5, 0.0, -0.1);
  const Vec3 expect = tau + p_mean.cross(f);
  EXPECT_NEAR((a.mean_torque_world_origin() - expect).norm(), 0.0, 1e-9 * expect.norm());
  EXPECT_NEAR(a.mean_torque_world_origin().y(), 50.0 - 5.495 * 1000.0, 1e-6);  // z up, x out: -y
  EXPECT_NEAR((a.mean_torque_world() - tau).norm(), 0.0, 1e-12);
}

TEST(WrenchAverage, ResetAndEmpty) {
  WrenchAverager a;
  EXPECT_EQ(a.mean_force_world(), Vec3::Zero());
  EXPECT_EQ(a.mean_torque_body(), Vec3::Zero());
  a.add(Vec3(1, 2, 3), Vec3(4, 5, 6), Eigen::Isometry3d::Identity(), 0.0);  // no time: nothing
  a.add(Vec3(1, 2, 3), Vec3(4, 5, 6), Eigen::Isometry3d::Identity(), -1e-3);
  EXPECT_EQ(a.samples(), 0);
  a.add(Vec3(1, 2, 3), Vec3(4, 5, 6), Eigen::Isometry3d::Identity(), 1e-3);
  a.add(Vec3(3, 2, 1), Vec3(6, 5, 4), Eigen::Isometry3d::Identity(), 3e-3);
  EXPECT_LT((a.mean_force_world() - Vec3(2.5, 2, 1.5)).norm(), 1e-12);
  a.reset();
  EXPECT_EQ(a.samples(), 0);
  EXPECT_EQ(a.duration(), 0.0);
  EXPECT_EQ(a.mean_force_world(), Vec3::Zero());
  a.add(Vec3(7, 0, 0), Vec3::Zero(), Eigen::Isometry3d::Identity(), 1e-3);
  EXPECT_EQ(a.mean_force_world(), Vec3(7, 0, 0));
}

}  // namespace
}  // namespace soil_dem
