// A cylinder wall whose radius a controller drives (Simulation::set_wall_radius_controller): its
// work on the particles is the integral of their radial push over its radius change and enters
// the energy ledger, which then still closes (total + dissipated - wall work constant) while the
// cylinder squeezes a sample and lets it expand again; a checkpoint carries its radius.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "soil_dem/io/checkpoint.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

// 350 loose spheres of 1.6-2.4 mm in a cylinder of radius 11.3 mm between two fixed plates 20 mm
// apart, frictional, with contact damping and Cundall damping: every dissipation term is booked.
std::string scene_text() {
  return "name: breathing_cylinder\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.3}\n"
         "domain: {min: [-0.03, -0.03, -0.02], max: [0.03, 0.03, 0.04]}\n"
         "particles:\n"
         "  - random: {material: g, region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0101, height: 0.0176}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 350}\n"
         "walls:\n"
         "  - {name: base, material: s, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
         "  - {name: side, material: s, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.0113}}\n"
         "  - {name: cap, material: s, plane: {point: [0, 0, 0.02], normal: [0, 0, -1]}}\n"
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 2, global_damping: 0.05}\n";
}

constexpr std::size_t kSide = 1;

struct Breathing {
  double work_integral = 0;  // J, sum over the steps of -(radial push) x (radius change)
  double squeeze_work = 0;   // J, the cylinder's work at the end of the squeeze
  double peak_stress = 0;    // Pa, largest radial push over 2 pi R H
};

// Closes the radius at 0.05 m/s until the radial stress reaches 30 kPa, holds it 2000 steps,
// then opens it at 0.01 m/s for 2000 steps.
Breathing breathe(Simulation& sim) {
  enum class Stage { close, hold, open } stage = Stage::close;
  double speed = -0.05;
  sim.set_wall_radius_controller(kSide, [&speed](const Wall&, double) { return speed; });
  Breathing b;
  long held = 0;
  const double height = 0.02;
  for (long s = 0; s < 60000; ++s) {
    sim.step();
    const Wall& w = sim.walls()[kSide];
    b.work_integral -= w.radial_load * w.radial_velocity * sim.dt();
    const double stress = w.radial_load / (2 * M_PI * w.radius * height);
    b.peak_stress = std::max(b.peak_stress, stress);
    if (stage == Stage::close && stress > 30e3) {
      stage = Stage::hold;
      speed = 0;
      b.squeeze_work = w.work;
    } else if (stage == Stage::hold && ++held == 2000) {
      stage = Stage::open;
      speed = 0.01;
    } else if (stage == Stage::open && ++held == 4000) {
      break;
    }
  }
  EXPECT_TRUE(stage == Stage::open) << "the squeeze never reached 30 kPa";
  return b;
}

TEST(CylinderRadius, WallWorkIsThePushTimesTheRadiusChangeAndTheLedgerCloses) {
  const auto cfg = scene::parse_scene_text(scene_text(), "breathing_cylinder.yaml");
  Simulation sim(cfg);
  const double r0 = sim.walls()[kSide].radius;
  const double balance0 = sim.energies().balance();
  const Breathing b = breathe(sim);
  const Wall& side = sim.walls()[kSide];
  const EnergyReport e = sim.energies();
  RecordProperty("squeeze_work_J", std::to_string(b.squeeze_work));
  RecordProperty("final_work_J", std::to_string(side.work));
  RecordProperty("balance_drift_J", std::to_string(e.balance() - balance0));
  RecordProperty("radius_mm", std::to_string(side.radius * 1e3));
  EXPECT_LT(side.radius, r0);
  // Squeezing did positive work; the sample pushed the opening wall back (negative work since).
  EXPECT_GT(b.squeeze_work, 0);
  EXPECT_LT(side.work, b.squeeze_work);
  // The cylinder is the only moving wall: its work is all the ledger's, and it is the integral of
  // the push over the radius change.
  EXPECT_DOUBLE_EQ(e.wall_work, side.work);
  EXPECT_NEAR(side.work, b.work_integral, 1e-9 * std::abs(b.work_integral));
  // The energy balance closes: had the kernels not seen the moving surface in the contacts'
  // relative velocity (damping, friction) or booked its work wrongly, it would drift by a
  // sizeable part of the work put in.
  EXPECT_NEAR(e.balance(), balance0, 0.01 * b.squeeze_work);
}

TEST(CylinderRadius, CheckpointCarriesTheRadius) {
  const auto cfg = scene::parse_scene_text(scene_text(), "breathing_cylinder.yaml");
  Simulation sim(cfg);
  sim.set_wall_radius_controller(kSide, [](const Wall&, double) { return -0.02; });
  for (int s = 0; s < 300; ++s) sim.step();
  const Wall& side = sim.walls()[kSide];
  ASSERT_LT(side.radius, 0.0113);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("soil_dem_cylinder_" + std::to_string(::getpid()) + ".h5")).string();
  io::write_checkpoint(path, sim, io::CheckpointOrigin{}, io::OutputSet::ResumePoint{}, {});
  const io::Checkpoint ck = io::read_checkpoint(path);
  std::filesystem::remove(path);
  const WallRecord& w = ck.run.walls.at(kSide);
  EXPECT_EQ(w.radius, side.radius);
  EXPECT_EQ(w.radial_velocity, side.radial_velocity);
  EXPECT_EQ(w.radial_displacement, side.radial_displacement);
  EXPECT_EQ(w.radial_load, side.radial_load);
  EXPECT_EQ(w.work, side.work);
  Simulation again(cfg);
  again.resume(ck.run);
  EXPECT_EQ(again.walls()[kSide].radius, side.radius);
  EXPECT_EQ(again.walls()[kSide].radial_velocity, side.radial_velocity);
  // A controller is not part of the checkpoint: `again` keeps the resumed radius until one is set.
  EXPECT_EQ(ck.run.walls.at(0).radius, 0.0);
}

TEST(CylinderRadius, OnlyACylinderTakesARadiusController) {
  const auto cfg = scene::parse_scene_text(scene_text(), "breathing_cylinder.yaml");
  Simulation sim(cfg);
  EXPECT_THROW(sim.set_wall_radius_controller(0, [](const Wall&, double) { return 0.0; }), Error);
}

}  // namespace
}  // namespace soil_dem
