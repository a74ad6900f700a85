// The stress-controlled wall of the lab tests (labtest/servo.h): on an elastic bed whose response
// is known in closed form it reaches its target without overshoot and settles where the springs
// say; a gain far above the stiffness rule overshoots (so the first test can fail); and the six
// faces of a cell consolidate a loose pack to the same pressure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/labtest/servo.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

constexpr double kE = 2e7;       // Pa
constexpr double kR = 0.001;     // m
constexpr int kN = 4;            // spheres per column, columns per side

// 4 x 4 columns of 4 touching spheres between the six faces of a cell: each column is a chain of
// 3 sphere-sphere and 2 sphere-wall springs of k = pi/2 E r (scaled linear law).
std::string lattice_bed() {
  const std::string L = std::to_string(2 * kR * kN);
  return "name: bed\n"
         "materials: [{name: g, density: 2650, youngs_modulus: " + std::to_string(kE) + "}]\n"
         "interactions: [{materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5}]\n"
         "domain: {min: [-0.01, -0.01, -0.01], max: [0.02, 0.02, 0.02]}\n"
         "particles:\n"
         "  - lattice: {material: g, region: {min: [0, 0, 0], max: [" + L + ", " + L + ", " + L + "]},"
         " radius: 0.001, spacing: 0.002}\n"
         "walls: [{name: cell, material: g, box: {min: [0, 0, 0], max: [" + L + ", " + L + ", " + L + "]}}]\n"
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1}\n";
}

struct ServoRun {
  double peak_stress = 0;   // Pa, largest stress the top face saw
  double final_stress = 0;  // Pa, mean over the last 200 steps
  double displacement = 0;  // m, top face's travel
  long steps_to_95 = -1;    // first step at 95 % of the target
  double min_stress_after = 1e300;  // Pa, lowest stress once the bottom moves
};

// The bottom face rises at `bottom_speed` (m/s) plus `bottom_acceleration` (m/s^2) times the time
// since it started: to hold its stress the top face must retreat as fast, which a proportional
// servo only does while it trails its target.
ServoRun run_top_servo(double target, double fraction, long steps, double bottom_speed = 0, bool integral = false,
                       long start_integral = 0, double bottom_acceleration = 0) {
  const auto cfg = scene::parse_scene_text(lattice_bed(), "bed.yaml");
  Simulation sim(cfg);
  const auto faces = labtest::find_cell_faces(sim.walls(), "cell");
  const std::size_t top = faces[5];
  const double z0 = sim.walls()[top].point.z();
  labtest::StressServo servo(fraction, 0.05);
  servo.set_target(target);
  const std::size_t bottom = faces[4];
  labtest::CellMeasure cell = labtest::measure_cell(sim.walls(), faces);
  sim.set_wall_controller(top, [&](const Wall& w, double) -> Vec3 {
    return servo.command(labtest::face_stress(w, cell, 2), cell.area.z()) * w.normal;
  });
  ServoRun r;
  double tail = 0;
  for (long s = 0; s < steps; ++s) {
    if (s == start_integral && (bottom_speed != 0 || bottom_acceleration != 0)) {
      servo.set_integral(integral);
      const double t0 = sim.time();
      sim.set_wall_controller(bottom, [=](const Wall& w, double t) -> Vec3 {
        return (bottom_speed + bottom_acceleration * (t - t0)) * w.normal;
      });
    }
    if (s >= start_integral) r.min_stress_after = std::min(r.min_stress_after, sim.walls()[top].normal_load() / cell.area.z());
    cell = labtest::measure_cell(sim.walls(), faces);
    if (s % 10 == 0) {
      const double floor = labtest::share_stiffness(sim.pairs()(0, 0), kR, target);
      servo.set_stiffness(std::max(labtest::wall_contact_stiffness(sim.walls()[top], sim.particles(), sim.pairs()), floor),
                          sim.dt());
    }
    sim.step();
    const double stress = sim.walls()[top].normal_load() / cell.area.z();
    r.peak_stress = std::max(r.peak_stress, stress);
    if (r.steps_to_95 < 0 && stress >= 0.95 * target) r.steps_to_95 = s;
    if (s >= steps - 200) tail += stress / 200;
  }
  r.final_stress = tail;
  r.displacement = z0 - sim.walls()[top].point.z();
  return r;
}

TEST(LabtestServo, HoldsTheTargetOnAnElasticBedWithoutOvershoot) {
  const double target = 50e3;
  const ServoRun r = run_top_servo(target, 0.05, 4000);
  RecordProperty("peak_over_target", std::to_string(r.peak_stress / target));
  RecordProperty("final_over_target", std::to_string(r.final_stress / target));
  RecordProperty("steps_to_95", std::to_string(r.steps_to_95));
  EXPECT_GE(r.steps_to_95, 0) << "never reached 95 % of the target";
  EXPECT_LE(r.peak_stress, 1.01 * target) << "overshoot";
  EXPECT_NEAR(r.final_stress / target, 1.0, 0.005);
  // The travel is what the chains of springs need: each column carries sigma A / 16 through
  // 3 sphere-sphere and 2 sphere-wall springs of k = pi/2 E r in series.
  const double area = std::pow(2 * kR * kN, 2);
  const double k = 0.5 * M_PI * kE * kR;
  const double expected = target * area / (kN * kN) * 5.0 / k;
  EXPECT_NEAR(r.displacement / expected, 1.0, 0.02) << "travel " << r.displacement << " m, springs say " << expected;
}

TEST(LabtestServo, AGainFarAboveTheStiffnessRuleOvershoots) {
  // The rule's gain times 40: a step now asks for twice the error, and the load rings past it.
  const double target = 50e3;
  const ServoRun r = run_top_servo(target, 2.0, 1500);
  RecordProperty("peak_over_target", std::to_string(r.peak_stress / target));
  EXPECT_GT(r.peak_stress, 1.05 * target);
}

TEST(LabtestServo, IntegralActionRemovesTheLagBehindAMovingSample) {
  // The bed held at 50 kPa, then pushed up from below at 10 mm/s; the top face must retreat as fast.
  const double target = 50e3, v = 0.01;
  const ServoRun p_only = run_top_servo(target, 0.05, 6000, v, false, 2000);
  const ServoRun pi = run_top_servo(target, 0.05, 6000, v, true, 2000);
  RecordProperty("p_only_final_over_target", std::to_string(p_only.final_stress / target));
  RecordProperty("pi_final_over_target", std::to_string(pi.final_stress / target));
  RecordProperty("pi_peak_over_target", std::to_string(pi.peak_stress / target));
  RecordProperty("pi_min_over_target", std::to_string(pi.min_stress_after / target));
  // Proportional only: the top trails by v K dt / fraction of force, K = 16 columns x k.
  const auto cfg = scene::parse_scene_text(lattice_bed(), "bed.yaml");
  const double dt = Simulation(cfg).dt();
  const double lag = v * 16 * 0.5 * M_PI * kE * kR * dt / 0.05 / std::pow(2 * kR * kN, 2);
  RecordProperty("p_only_lag_over_formula", std::to_string((p_only.final_stress - target) / lag));
  EXPECT_NEAR((p_only.final_stress - target) / lag, 1.0, 0.1);
  EXPECT_NEAR(pi.final_stress / target, 1.0, 0.005);
  // The error decays without crossing the target.
  EXPECT_GE(pi.min_stress_after, 0.995 * target);
}

TEST(LabtestServo, IntegralActionTrailsAnAcceleratingSampleByTheRampError) {
  // The cause of the lateral faces' lag in the triaxial test (docs/lab-tests.md, "Limits"): a
  // sample whose expansion keeps accelerating asks the wall for a speed that grows at a; the PI
  // loop on the kinematic wall then trails by the constant force K dt^2 a kIntegralSteps /
  // fraction^2, whatever the stiffness of the sample behind (here a fifth of K).
  const double target = 50e3, a = 0.75;
  const ServoRun pi = run_top_servo(target, 0.05, 8000, 0, true, 2000, a);
  const auto cfg = scene::parse_scene_text(lattice_bed(), "bed.yaml");
  const double dt = Simulation(cfg).dt();
  const double K = 16 * 0.5 * M_PI * kE * kR;
  const double lag = K * dt * dt * a * labtest::StressServo::kIntegralSteps / (0.05 * 0.05) / std::pow(2 * kR * kN, 2);
  RecordProperty("lag_over_target", std::to_string((pi.final_stress - target) / target));
  RecordProperty("lag_over_formula", std::to_string((pi.final_stress - target) / lag));
  EXPECT_GT(lag, 0.01 * target) << "the ramp is too gentle to test anything";
  EXPECT_NEAR((pi.final_stress - target) / lag, 1.0, 0.1);
}

std::string loose_cell(const std::string& labtest) {
  return "name: cellpack\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.02, -0.02, -0.02], max: [0.04, 0.04, 0.04]}\n"
         "particles:\n"
         "  - random: {material: g, region: {box: {min: [0.0012, 0.0012, 0.0012], max: [0.0168, 0.0168, 0.0168]}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 250}\n"
         "walls: [{name: cell, material: s, box: {min: [0, 0, 0], max: [0.018, 0.018, 0.018]}}]\n"
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 4, global_damping: 0.1}\n" +
         labtest;
}

TEST(LabtestServo, IsotropicConsolidationReachesTheTargetOnAllSixFaces) {
  const double p = 40e3;
  const auto cfg = scene::parse_scene_text(
      loose_cell("labtest: {kind: triaxial, cell: cell, confining_pressures: [40e3], axial_strain_rate: 1,\n"
                 "          servo: {max_speed: 0.2},\n"
                 "          consolidation: {friction: 0, global_damping: 0.5, tolerance: 0.01}}\n"),
      "cellpack.yaml");
  Simulation sim(cfg);
  const auto faces = labtest::find_cell_faces(sim.walls(), "cell");
  const double v0 = labtest::measure_cell(sim.walls(), faces).volume;
  const labtest::ConsolidationReport rep = labtest::consolidate(sim, *cfg.labtest, p);
  RecordProperty("consolidation_time", std::to_string(rep.time));
  RecordProperty("porosity", std::to_string(rep.porosity));
  EXPECT_LE(rep.max_error, 0.01);
  EXPECT_LE(rep.kinetic_ratio, 1e-4);
  const labtest::CellMeasure cell = labtest::measure_cell(sim.walls(), faces);
  for (int f = 0; f < 6; ++f)
    EXPECT_NEAR(labtest::face_stress(sim.walls()[faces[f]], cell, f / 2) / p, 1.0, 0.01) << "face " << f;
  // The loose pack (solid fraction about 0.25) was compressed into a jammed one.
  EXPECT_LT(cell.volume, 0.6 * v0);
  // Jammed, with the looser layer along the faces of a cell only 9 diameters wide.
  EXPECT_GT(rep.porosity, 0.30);
  EXPECT_LT(rep.porosity, 0.45);
}

TEST(LabtestServo, AConsolidationThatCannotFinishNamesItsKey) {
  const auto cfg = scene::parse_scene_text(
      loose_cell("labtest: {kind: triaxial, cell: cell, confining_pressures: [40e3], axial_strain_rate: 1,\n"
                 "          consolidation: {max_time: 0.002}}\n"),
      "cellpack.yaml");
  Simulation sim(cfg);
  try {
    labtest::consolidate(sim, *cfg.labtest, 40e3);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("labtest.consolidation.max_time"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace soil_dem
