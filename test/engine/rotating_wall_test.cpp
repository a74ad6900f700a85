// Walls that turn about their own normal (geometry/wall.h, `motion: {angular_velocity}`): the
// scene key's checks, a sphere dragged by a turning plate at the Coulomb limit and then carried
// along rolling, the plate's torque against force times arm, and the energy balance with the
// turning wall's work.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

constexpr double kG = 9.81;
constexpr double kMu = 0.4;
constexpr double kArm = 0.05;  // m, the sphere's distance from the plate's axis
constexpr double kRadius = 0.005;
constexpr double kStiffness = 1.0e4;  // N/m
// The sphere starts at its resting overlap m g / k_n, so the normal contact does not ring.
const double kRestingOverlap = 2500 * 4.0 / 3.0 * M_PI * kRadius * kRadius * kRadius * kG / kStiffness;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// One sphere resting on a plate (normal +z) that turns about z through the origin at omega.
std::string plate_scene(double omega, double friction = kMu, double rolling = 0, const std::string& extra = "") {
  return "name: spin\n"
         "materials: [{name: g, density: 2500, youngs_modulus: 1e8}, {name: p, density: 7800, youngs_modulus: 1e8}]\n"
         "interactions:\n"
         "  - {materials: [g, p], normal: linear, normal_stiffness: 1.0e4, restitution: 0.5, friction: " + num(friction) +
         ", rolling_friction: " + num(rolling) + "}\n"
         "  - {materials: [g, g], normal: linear, normal_stiffness: 1.0e4, restitution: 0.5, friction: 0.3}\n"
         "domain: {min: [-0.1, -0.1, -0.01], max: [0.1, 0.1, 0.05]}\n"
         "particles:\n"
         "  - explicit: {material: g, spheres: [{position: [" + num(kArm) + ", 0, " +
         num(kRadius - kRestingOverlap) + "], radius: " + num(kRadius) + "}" + extra + "]}\n"
         "walls:\n"
         "  - {name: plate, material: p, plane: {point: [0, 0, 0], normal: [0, 0, 1]},\n"
         "     motion: {angular_velocity: [0, 0, " + num(omega) + "]}}\n"
         "simulation: {gravity: [0, 0, -9.81], duration: 1, threads: 1, global_damping: 0,\n"
         "             time_step: {fraction_of_critical: 0.1}}\n";
}

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "spin.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

RunOptions observed() {
  RunOptions o;
  o.threads = 1;
  o.track_dissipation = true;
  return o;
}

TEST(RotatingWall, SceneKeyAndItsChecks) {
  const auto cfg = scene::parse_scene_text(plate_scene(2.0), "spin.yaml");
  ASSERT_EQ(cfg.walls.size(), 1u);
  EXPECT_EQ(cfg.walls[0].angular_velocity.z, 2.0);
  EXPECT_TRUE(std::holds_alternative<scene::FixedMotion>(cfg.walls[0].motion));
  const std::string base = plate_scene(0.0);
  const auto with_motion = [&](const std::string& motion, const std::string& geometry = "plane: {point: [0, 0, 0], normal: [0, 0, 1]}") {
    std::string s = base;
    const auto at = s.find("  - {name: plate");
    s = s.substr(0, at) + "  - {name: plate, material: p, " + geometry + ", motion: " + motion + "}\n" +
        s.substr(s.find("simulation:"));
    return s;
  };
  EXPECT_THAT(load_error(with_motion("{angular_velocity: [1, 0, 0]}")),
              HasSubstr("walls.0.motion.angular_velocity: must be parallel to the wall's normal"));
  EXPECT_THAT(load_error(with_motion("{angular_velocity: [1, 0, 0]}",
                                     "cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.09}")),
              HasSubstr("must be parallel to the wall's axis_direction"));
  EXPECT_THAT(load_error(with_motion("{angular_velocity: [0, 0, 1]}", "box: {min: [-0.09, -0.09, 0], max: [0.09, 0.09, 0.04]}")),
              HasSubstr("a box cannot rotate"));
  EXPECT_THAT(load_error(with_motion("{}")), HasSubstr("needs at least one of 'velocity', 'servo', 'angular_velocity'"));
  // Translation and rotation together.
  const auto both = scene::parse_scene_text(with_motion("{velocity: [0, 0, 0.01], angular_velocity: [0, 0, -3]}"), "spin.yaml");
  EXPECT_TRUE(std::holds_alternative<scene::VelocityMotion>(both.walls[0].motion));
  EXPECT_EQ(both.walls[0].angular_velocity.z, -3.0);
}

// The plate's surface moves at U = omega R under the resting sphere. While the contact slips, the
// friction force is mu m g along the surface velocity, so v = mu g t; the slip decays at
// (1 + m R^2 / I) mu g = 7/2 mu g, so it stops at t_s = 2 U / (7 mu g) and the sphere then rolls
// with the plate at v = 2 U / 7 (the ball on a moving belt). The torque on the plate about its
// axis is the friction force times the arm, against the turn.
TEST(RotatingWall, SphereIsDraggedAtTheCoulombLimitThenRollsWithThePlate) {
  const double omega = 2.0;  // rad/s: U = 0.1 m/s
  const double u = omega * kArm;
  Simulation sim(scene::parse_scene_text(plate_scene(omega), "spin.yaml"), observed());
  // Settle the contact first (the plate's turn already acts: the slip phase starts at t = 0).
  const double t_slip = 2 * u / (7 * kMu * kG);
  double max_force_error = 0, max_torque_error = 0, force_sum = 0;
  int samples = 0;
  while (sim.time() < 0.5 * t_slip) {
    sim.step();
    if (sim.time() < 0.1 * t_slip) continue;  // the normal contact rings down first
    const Wall& w = sim.walls()[0];
    const Vec3 f_t(w.force.x(), w.force.y(), 0);   // the particle's friction on the plate
    const double n = -w.force.z();
    max_force_error = std::max(max_force_error, std::abs(f_t.norm() - kMu * n) / (kMu * n));
    // Torque about the axis: arm x force on the plate (the sphere's contact point at radius R).
    const Vec3 x = sim.particles().position[0];
    const double expected_tz = x.x() * w.force.y() - x.y() * w.force.x();
    max_torque_error = std::max(max_torque_error, std::abs(w.torque.z() - expected_tz) / std::abs(expected_tz));
    force_sum += f_t.norm() / n;
    ++samples;
  }
  const Vec3 v = sim.particles().velocity[0];
  const double v_expected = kMu * kG * sim.time();
  std::printf("[spin] t_slip %.4g s; at t %.4g s: v = (%.4g, %.4g) m/s (mu g t = %.4g); |F_t|/N mean %.4f, max err %.3g;"
              " torque err %.3g; plate torque %.4g N m\n",
              t_slip, sim.time(), v.x(), v.y(), v_expected, force_sum / samples, max_force_error, max_torque_error,
              sim.walls()[0].torque.z());
  EXPECT_LT(max_force_error, 0.02);
  EXPECT_LT(max_torque_error, 1e-6);
  // Dragged along the surface velocity (+y at x = R for omega about +z), at mu g t within 5 %.
  EXPECT_NEAR(v.y(), v_expected, 0.05 * v_expected);
  EXPECT_LT(std::abs(v.x()), 0.05 * v_expected);
  // Against the turn: the friction on the plate points -y at +x, torque about +z negative.
  EXPECT_LT(sim.walls()[0].torque.z(), 0.0);
  while (sim.time() < 3 * t_slip) sim.step();
  const Vec3 v2 = sim.particles().velocity[0];
  std::printf("[spin] at t %.4g s: v_y = %.4g m/s (rolling: 2 U / 7 = %.4g)\n", sim.time(), v2.y(), 2 * u / 7);
  EXPECT_NEAR(v2.y(), 2 * u / 7, 0.03 * 2 * u / 7);
}

// The energy balance total + dissipated - wall work stays put with a turning plate: the plate's
// work omega . (r x F) (and the rolling torque's) is what the slip dissipates and the spheres
// gain. A few spheres, with rolling resistance.
TEST(RotatingWall, TurningWallWorkEntersTheEnergyBalance) {
  const std::string more =
      ", {position: [-0.03, 0.02, 0.004], radius: 0.004}, {position: [0.0, -0.04, 0.006], radius: 0.006}";
  Simulation sim(scene::parse_scene_text(plate_scene(3.0, kMu, 0.1, more), "spin.yaml"), observed());
  const double b0 = sim.energies().balance();
  double max_dev = 0;
  while (sim.time() < 0.1) {
    sim.step();
    if (sim.step_count() % 50 == 0) max_dev = std::max(max_dev, std::abs(sim.energies().balance() - b0));
  }
  const EnergyReport e = sim.energies();
  std::printf("[spin energy] %ld steps: wall work %.4g J, friction %.4g J, damping %.4g J, kinetic %.4g J;"
              " max |balance - B0| %.3g J (%.3g of the wall work)\n",
              sim.step_count(), e.wall_work, e.friction_dissipation, e.damping_dissipation, e.kinetic(), max_dev,
              max_dev / e.wall_work);
  EXPECT_GT(e.wall_work, 0.0);
  EXPECT_GT(e.friction_dissipation, 0.1 * e.wall_work);
  EXPECT_NEAR(sim.walls()[0].work, e.wall_work, 1e-12 * e.wall_work);
  EXPECT_LT(max_dev / e.wall_work, 2e-3);  // measured 6.6e-4 (2026-12-17)
}

}  // namespace
}  // namespace soil_dem
