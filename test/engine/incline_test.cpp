// A sphere on an incline: the plane z = 0 (normal +z) stays put and gravity is tilted instead,
// g (sin theta, 0, -cos theta). The sphere starts at rest in contact, at its Hertz equilibrium
// overlap, so the normal force is steady from the first step. Closed forms:
//   rotation locked, tan(theta) > mu: slides, a = g (sin - mu cos); tan(theta) < mu: stays;
//   rotation free, enough friction: rolls without slipping, a = 5/7 g sin;
//   rolling resistance mu_r: held for tan(theta) < mu_r; above, a = 5/7 g (sin - mu_r cos).
// Accelerations are least-squares slopes of v_x(t) over a window after the start-up transient.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/state/particle_state.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;

constexpr double kG = 9.81;       // m/s^2
constexpr double kRadius = 0.01;  // m

struct InclineCase {
  double tan_theta;
  double friction;
  double rolling_friction = 0.0;
  bool lock_rotation = false;
};

struct InclineRun {
  double acceleration = 0;  // m/s^2, slope of v_x over the window
  double final_speed = 0;   // m/s, |v| at the end
  double displacement = 0;  // m, |x_end - x_0|
  double spin_ratio = 0;    // w_y R / v_x at the end (1: rolling without slip)
};

InclineRun run_incline(const InclineCase& c, double duration, double fit_from, double fit_to) {
  const scene::MaterialConfig mat = ts::material("grain", 2600, 1e7, 0.3);
  const scene::MaterialConfig wall = ts::rigid_wall_material();
  const double theta = std::atan(c.tan_theta);
  const Vec3 g(kG * std::sin(theta), 0, -kG * std::cos(theta));
  // Equilibrium overlap of the Hertz contact under the normal weight m g cos(theta).
  const double m = ts::sphere_mass(mat, kRadius);
  const double delta = std::pow(m * kG * std::cos(theta) /
                                    (4.0 / 3.0 * ts::e_star(mat, wall) * std::sqrt(kRadius)),
                                2.0 / 3.0);
  scene::SceneConfig sc = ts::sphere_on_plane(
      mat, wall, ts::hertz(mat.name, wall.name, 0.5, c.friction, c.rolling_friction, 0.3), kRadius,
      Vec3::Zero(), -delta, g, Vec3(-0.1, -0.1, -0.1), Vec3(2.0, 0.1, 0.1));
  ts::set_dt(sc, 0.02 * ts::rayleigh_time(mat, kRadius));
  Simulation sim(sc);
  if (c.lock_rotation) {
    sim.mutable_particles().flags[0] |= kNoRotation;
    sim.mutable_particles().refresh_inverse(0);
  }
  const auto& p = sim.particles();
  EXPECT_NEAR(sim.walls()[0].normal_load(), m * kG * std::cos(theta), 1e-6 * m * kG)
      << "starts at equilibrium";
  const Vec3 x0 = p.position[0];
  std::vector<double> t, v;
  while (sim.time() < duration) {
    sim.step();
    if (sim.time() >= fit_from && sim.time() <= fit_to) {
      t.push_back(sim.time());
      v.push_back(p.velocity[0].x());
    }
  }
  InclineRun r;
  r.acceleration = ts::fit_slope(t, v);
  r.final_speed = p.velocity[0].norm();
  r.displacement = (p.position[0] - x0).norm();
  r.spin_ratio = p.angular_velocity[0].y() * kRadius / p.velocity[0].x();
  if (c.lock_rotation) {
    EXPECT_EQ(p.angular_velocity[0].norm(), 0.0) << "rotation is locked";
  }
  return r;
}

std::string trace(const InclineCase& c) {
  return "tan(theta) " + std::to_string(c.tan_theta) + ", mu " + std::to_string(c.friction) +
         ", mu_r " + std::to_string(c.rolling_friction);
}

void record(const std::string& key, double measured, double expected) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g vs %.6g", measured, expected);
  ::testing::Test::RecordProperty(key, b);
}

// (a) Rotation locked: a block-like slider.
TEST(InclineLockedRotation, SlidesAboveFrictionAngle) {
  for (double tan_theta : {0.5, 1.0}) {
    const InclineCase c{tan_theta, 0.3, 0.0, true};
    SCOPED_TRACE(trace(c));
    const InclineRun r = run_incline(c, 0.4, 0.1, 0.4);
    const double theta = std::atan(tan_theta);
    const double expected = kG * (std::sin(theta) - c.friction * std::cos(theta));
    record("a_tan" + std::to_string(static_cast<int>(tan_theta * 100)), r.acceleration, expected);
    EXPECT_NEAR(r.acceleration / expected, 1.0, 0.01)
        << "a = " << r.acceleration << " m/s^2, expected g (sin - mu cos) = " << expected;
  }
}

TEST(InclineLockedRotation, StaysBelowFrictionAngle) {
  // tan(theta) = mu / 2: the start-up overshoot of the tangential spring stays below mu f_n.
  const InclineCase c{0.15, 0.3, 0.0, true};
  SCOPED_TRACE(trace(c));
  const InclineRun r = run_incline(c, 0.5, 0.1, 0.5);
  record("final_speed", r.final_speed, 0);
  record("displacement", r.displacement, 0);
  EXPECT_LT(r.final_speed, 1e-6);
  EXPECT_LT(std::abs(r.acceleration), 1e-4);
  EXPECT_LT(r.displacement, 1e-3 * kRadius);
}

// (b) Rotation free with enough friction: rolling without slipping.
TEST(InclineRolling, RollsWithoutSlipping) {
  for (double theta_deg : {10.0, 20.0, 30.0}) {
    const double theta = theta_deg * M_PI / 180.0;
    const InclineCase c{std::tan(theta), 0.8};
    SCOPED_TRACE(trace(c));
    // No slip needs f_t = 2/7 m g sin <= mu m g cos.
    ASSERT_LT(2.0 / 7.0 * c.tan_theta, c.friction);
    const InclineRun r = run_incline(c, 0.4, 0.1, 0.4);
    const double expected = 5.0 / 7.0 * kG * std::sin(theta);
    record("a_" + std::to_string(static_cast<int>(theta_deg)) + "deg", r.acceleration, expected);
    EXPECT_NEAR(r.acceleration / expected, 1.0, 0.01)
        << "a = " << r.acceleration << " m/s^2, expected 5/7 g sin = " << expected;
    EXPECT_NEAR(r.spin_ratio, 1.0, 0.01) << "v = w R when rolling without slip";
  }
}

// (c) Rolling resistance: the elastic-plastic rolling spring caps the torque at mu_r R f_n.
TEST(InclineRollingResistance, HeldBelowRollingFrictionAngle) {
  const InclineCase c{0.04, 0.8, 0.1};  // tan(theta) = 0.4 mu_r
  SCOPED_TRACE(trace(c));
  const InclineRun r = run_incline(c, 0.5, 0.1, 0.5);
  record("displacement", r.displacement, 0);
  record("final_speed", r.final_speed, 0);
  EXPECT_LT(r.displacement, 1e-3 * kRadius);
  EXPECT_LT(r.final_speed, 1e-5);
}

TEST(InclineRollingResistance, RollsAboveRollingFrictionAngle) {
  for (double tan_theta : {0.2, 0.4}) {
    const InclineCase c{tan_theta, 0.8, 0.1};
    SCOPED_TRACE(trace(c));
    const InclineRun r = run_incline(c, 0.4, 0.1, 0.4);
    const double theta = std::atan(tan_theta);
    // I alpha = R f_t - mu_r R f_n with a = alpha R: a = 5/7 g (sin - mu_r cos).
    const double expected = 5.0 / 7.0 * kG * (std::sin(theta) - c.rolling_friction * std::cos(theta));
    record("a_tan" + std::to_string(static_cast<int>(tan_theta * 100)), r.acceleration, expected);
    EXPECT_GT(r.acceleration, 0.5 * expected) << "rolls with a clearly positive acceleration";
    EXPECT_NEAR(r.acceleration / expected, 1.0, 0.01)
        << "a = " << r.acceleration << " m/s^2, expected 5/7 g (sin - mu_r cos) = " << expected;
  }
}

}  // namespace
}  // namespace soil_dem
