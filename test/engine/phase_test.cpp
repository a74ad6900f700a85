// Phases: the model stays as built while preparation stages override friction, gravity, damping
// and the tools' motion for a while; an override acts on the steps, ends with its scope, and an
// empty one changes no bit.
#include <gtest/gtest.h>

#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

using namespace test_scenes;

// A sphere resting on the floor under gravity, sliding at 1 m/s along x (friction 0.5).
scene::SceneConfig sliding_sphere() {
  const auto sand = material("sand", 2650, 1e8, 0.3);
  const auto steel = rigid_wall_material("steel");
  const double r = 0.01;
  const double overlap_at_rest = 1e-6;  // close to the static overlap: no bounce
  scene::SceneConfig sc = sphere_on_plane(sand, steel, hertz("sand", "steel", 0.3, 0.5), r,
                                          Vec3(1.0, 0, 0), -overlap_at_rest, Vec3(0, 0, -9.81),
                                          Vec3(-1, -1, -1), Vec3(1, 1, 1));
  set_fraction_of_critical(sc, 0.2);
  return sc;
}

TEST(Phase, FrictionOverrideActsOnTheStepsAndLeavesTheModelAsBuilt) {
  Simulation sim(sliding_sphere());
  ASSERT_EQ(sim.model().pairs(0, 1).get<contact::CoulombTangential>().friction, 0.5);
  {
    ScopedPhase frictionless(sim, PhaseOverrides{0.0, std::nullopt, std::nullopt, std::nullopt, false});
    EXPECT_EQ(sim.pairs()(0, 1).get<contact::CoulombTangential>().friction, 0.0);
    EXPECT_EQ(sim.model().pairs(0, 1).get<contact::CoulombTangential>().friction, 0.5);
    sim.particles_edited();  // the forces the next kick uses follow the phase now
    sim.run_until(0.02);
    // No friction: the sphere keeps sliding at 1 m/s (rolling would have slowed it to 5/7).
    EXPECT_NEAR(sim.particles().velocity[0].x(), 1.0, 1e-12);
  }
  EXPECT_EQ(sim.pairs()(0, 1).get<contact::CoulombTangential>().friction, 0.5);
  sim.run_until(0.2);
  // Back to friction 0.5: it ends rolling at 5/7 of its sliding speed (solid sphere).
  EXPECT_NEAR(sim.particles().velocity[0].x(), 5.0 / 7.0, 2e-3);
}

TEST(Phase, FrictionCapTakesTheSmallerValue) {
  Simulation sim(sliding_sphere());
  PhaseOverrides capped;
  capped.friction_cap = 0.2;
  sim.set_phase(capped);
  EXPECT_EQ(sim.pairs()(0, 1).get<contact::CoulombTangential>().friction, 0.2);
  capped.friction_cap = 0.9;
  sim.set_phase(capped);
  EXPECT_EQ(sim.pairs()(0, 1).get<contact::CoulombTangential>().friction, 0.5);
}

TEST(Phase, GravityAndDampingOverridesAndTheEnergyTheySee) {
  scene::SceneConfig sc = sliding_sphere();
  std::get<scene::ExplicitParticles>(sc.particles[0]).spheres[0].velocity = {0, 0, 0};
  // Without gravity the sphere's small initial overlap pushes it off the floor; with strong
  // Cundall damping (which acts against the force, not the motion) it leaves more slowly.
  const auto rebound = [&](std::optional<double> damping) {
    Simulation sim(sc);
    PhaseOverrides weightless;
    weightless.gravity = Vec3::Zero();
    weightless.global_damping = damping;
    {
      ScopedPhase phase(sim, weightless);
      EXPECT_EQ(sim.gravity(), Vec3::Zero());
      EXPECT_EQ(sim.phase().global_damping(), damping.value_or(0.0));
      EXPECT_EQ(sim.energies().gravitational, 0.0);
      sim.particles_edited();
      sim.run_until(0.01);
    }
    EXPECT_EQ(sim.gravity(), Vec3(0, 0, -9.81));
    EXPECT_EQ(sim.model().gravity, Vec3(0, 0, -9.81));
    EXPECT_EQ(sim.phase().global_damping(), 0.0);
    EXPECT_GT(sim.energies().gravitational, 0.0);
    return sim.particles().velocity[0].z();
  };
  const double free = rebound(std::nullopt), damped = rebound(0.5);
  EXPECT_GT(free, 0.0);
  EXPECT_GT(damped, 0.0);
  EXPECT_LT(damped, 0.9 * free);
}

TEST(Phase, AnEmptyOverrideChangesNoBit) {
  Simulation plain(sliding_sphere());
  Simulation phased(sliding_sphere());
  for (int k = 0; k < 500; ++k) {
    plain.step();
    phased.set_phase({});
    phased.step();
  }
  EXPECT_EQ(plain.particles().position[0], phased.particles().position[0]);
  EXPECT_EQ(plain.particles().angular_velocity[0], phased.particles().angular_velocity[0]);
  EXPECT_EQ(plain.energies().balance(), phased.energies().balance());
}

TEST(Phase, DepositionReturnsToTheModelsFrictionAndKeepsTheModel) {
  scene::SceneConfig sc = sliding_sphere();
  std::get<scene::ExplicitParticles>(sc.particles[0]).spheres[0].velocity = {0, 0, 0};
  Simulation sim(sc);
  const double dt = sim.dt();
  scene::DepositionConfig dep;
  dep.enabled = true;
  dep.friction = 0.0;
  dep.max_time = 0.01;
  dep.check_interval = 0.005;
  dep.kinetic_energy_per_particle = 0;  // runs to max_time
  sim.deposit(dep);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_EQ(sim.pairs()(0, 1).get<contact::CoulombTangential>().friction, 0.5);
  EXPECT_FALSE(sim.phase().hold_tools());
  EXPECT_EQ(sim.dt(), dt);
}

// A cemented sample is bonded where the deposition leaves it: the forces the run starts from are
// the bonded bed's, with the scene's friction, not the last deposition step's with the
// deposition's friction added onto them.
TEST(Phase, BondingAfterDepositionStartsFromFreshForces) {
  const std::string yaml =
      "name: cemented_deposition\n"
      "materials: [{name: sand, density: 2650, youngs_modulus: 5e7, poisson_ratio: 0.25},\n"
      "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
      "interactions:\n"
      "  - {materials: [sand, sand], normal: hertz, restitution: 0.4, friction: 0.5,"
      " bond: {gap: 0.001, normal_stiffness: 2e9, shear_stiffness: 1e9, tensile_strength: 2e4,"
      " shear_strength: 3e4}}\n"
      "  - {materials: [sand, steel], normal: hertz, restitution: 0.4, friction: 0.4}\n"
      "domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.2]}\n"
      "walls: [{name: box, material: steel, box: {min: [0, 0, 0], max: [0.06, 0.06, 0.3],"
      " faces: [xmin, xmax, ymin, ymax, zmin]}}]\n"
      "simulation: {duration: 1, threads: 1, seed: 3}\n"
      "deposition: {max_time: 0.05, check_interval: 0.01, friction: 0.1}\n"
      "particles:\n"
      "  - random: {material: sand, region: {box: {min: [0, 0, 0.005], max: [0.06, 0.06, 0.04]}},"
      " grading: {uniform: {min_diameter: 0.005, max_diameter: 0.008}}, count: 120}\n";
  const scene::SceneConfig sc = scene::parse_scene_text(yaml, "cemented_deposition.yaml");
  Simulation sim(sc);
  sim.deposit(sc.deposition);
  ASSERT_GT(sim.bonds().created, 0);
  const std::vector<Vec3> after_deposit = sim.particles().force;
  sim.particles_edited();  // a fresh evaluation of the same state
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < after_deposit.size(); ++i) {
    worst = std::max(worst, (after_deposit[i] - sim.particles().force[i]).norm());
    scale = std::max(scale, sim.particles().force[i].norm());
  }
  EXPECT_LE(worst, 1e-9 * scale) << "largest force " << scale << " N";
  EXPECT_EQ(sim.pairs()(0, 0).get<contact::CoulombTangential>().friction, 0.5);
}

}  // namespace
}  // namespace soil_dem
