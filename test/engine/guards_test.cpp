// Run-time and setup guards: a time step above the critical estimate is refused unless allowed,
// a non-finite state stops the run within the step that produced it with a message naming the
// step, the particle and a contact, an unstable run stops on its energy growth before it can
// leave NaNs behind silently, and particles leaving the domain are removed and counted.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

using scene::SceneConfig;
using ::testing::HasSubstr;

// A small lattice of spheres resting in a box under gravity (the spheres touch their neighbours
// when `spacing` equals the diameter).
SceneConfig lattice_box(double spacing_factor = 2.05) {
  SceneConfig c;
  c.source = "guards_test.yaml";
  c.name = "guards";
  c.materials.push_back({"sand", 2600.0, 1e7, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "sand";
  ic.normal = scene::NormalLaw::hertz;
  c.interactions.push_back(ic);
  const double r = 0.005;
  scene::LatticeParticles lat;
  lat.material = "sand";
  lat.radius = r;
  lat.spacing = spacing_factor * r;
  lat.counts = std::array<int, 3>{5, 5, 5};
  lat.region = {{0, 0, 0}, {5 * lat.spacing, 5 * lat.spacing, 5 * lat.spacing}};
  c.particles.push_back(lat);
  scene::WallConfig box;
  box.name = "box";
  box.material = "sand";
  const double l = 5 * lat.spacing;
  box.geometry = scene::BoxWall{{0, 0, 0}, {l, l, 2 * l},
                                {scene::BoxFace::xmin, scene::BoxFace::xmax, scene::BoxFace::ymin,
                                 scene::BoxFace::ymax, scene::BoxFace::zmin}};
  c.walls.push_back(box);
  c.domain.min = {-0.01, -0.01, -0.01};
  c.domain.max = {l + 0.01, l + 0.01, 3 * l};
  c.simulation.duration = 0.1;
  return c;
}

RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  return o;
}

bool all_finite(const ParticleState& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) continue;
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() ||
        !p.angular_velocity[i].allFinite() || !p.force[i].allFinite() || !p.torque[i].allFinite())
      return false;
  }
  return true;
}

TEST(Guards, TimeStepAboveCriticalIsRefusedWithTheLimitAndItsSource) {
  SceneConfig c = lattice_box();
  c.simulation.time_step.dt = 1e-2;  // far above the ~1e-4 s Rayleigh time of 5 mm sand
  try {
    Simulation sim(c, one_thread());
    FAIL() << "a dt above the critical step was accepted";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_THAT(msg, HasSubstr("guards_test.yaml"));
    EXPECT_THAT(msg, HasSubstr("critical"));
    EXPECT_THAT(msg, HasSubstr("material"));
    EXPECT_THAT(msg, HasSubstr("sand"));  // the material that sets the limit
    EXPECT_THAT(msg, HasSubstr("0.01"));  // the refused dt
    EXPECT_THAT(msg, HasSubstr("allow_unstable"));
  }

  c.simulation.time_step.allow_unstable = true;
  Simulation sim(c, one_thread());
  EXPECT_TRUE(sim.time_step().unstable);
  EXPECT_EQ(sim.dt(), 1e-2);
  EXPECT_GT(sim.dt(), sim.time_step().critical);

  // Just below the limit is accepted without the flag.
  SceneConfig ok = lattice_box();
  ok.simulation.time_step.fraction_of_critical = 1.0;
  Simulation fine(ok, one_thread());
  EXPECT_FALSE(fine.time_step().unstable);
  EXPECT_LE(fine.dt(), fine.time_step().critical);
}

TEST(Guards, NanVelocityStopsTheRunWithinOneStepNamingStepParticleAndContact) {
  // Touching lattice (spacing = diameter minus a hair): every sphere has contacts.
  SceneConfig c = lattice_box(1.999);
  Simulation sim(c, one_thread());
  for (int s = 0; s < 20; ++s) sim.step();
  const long steps_before = sim.step_count();
  // Particle with id 62: the centre of the 5x5x5 lattice.
  const std::size_t victim = 62;
  ASSERT_EQ(sim.particles().id[victim], 62);
  sim.mutable_particles().velocity[victim] = Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  try {
    sim.step();
    FAIL() << "a NaN velocity went through a step unnoticed";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    SCOPED_TRACE(msg);
    const bool names_step = msg.find("step " + std::to_string(steps_before) + " ") != std::string::npos ||
                            msg.find("step " + std::to_string(steps_before + 1) + " ") != std::string::npos;
    EXPECT_TRUE(names_step) << "the message should name step " << steps_before + 1;
    // A state set from outside is caught as the step begins, before it spreads to the contact
    // partners, so the message names the victim itself and says no contact produced it.
    EXPECT_THAT(msg, HasSubstr("particle 62 "));
    EXPECT_THAT(msg, HasSubstr("non-finite"));
    EXPECT_THAT(msg, HasSubstr("no contact is involved"));
    std::printf("[guards nan] %s\n", msg.c_str());
  }
}

TEST(Guards, EnergyBlowUpStopsTheRunBeforeNanIsLeftSilently) {
  SceneConfig c = lattice_box(1.98);  // pre-compressed contacts: the springs push from step 1
  c.materials[0].youngs_modulus = 1e9;
  c.simulation.time_step.allow_unstable = true;
  Simulation probe(c, one_thread());
  const double critical = probe.time_step().critical;
  c.simulation.time_step.dt = 20 * critical;
  Simulation sim(c, one_thread());
  ASSERT_TRUE(sim.time_step().unstable);
  bool stopped = false;
  long completed = 0;
  for (int s = 0; s < 500 && !stopped; ++s) {
    try {
      sim.step();
      ++completed;
      // A step that returned normally left a finite state.
      ASSERT_TRUE(all_finite(sim.particles())) << "step " << sim.step_count() << " left a non-finite state silently";
    } catch (const SimulationError& e) {
      stopped = true;
      const std::string msg = e.what();
      SCOPED_TRACE(msg);
      // The runaway-overlap guard may see the first unstable step before the energy does.
      const bool names_cause = msg.find("energy") != std::string::npos ||
                               msg.find("non-finite") != std::string::npos ||
                               msg.find("NaN") != std::string::npos ||
                               msg.find("runaway overlap") != std::string::npos;
      EXPECT_TRUE(names_cause);
      EXPECT_THAT(msg, HasSubstr("step "));
      // If the state holds non-finite values now, the guard fired in the step that made them:
      // the state was finite after the previous step (checked above).
      std::printf("[guards blow-up] stopped after %ld good steps (dt = %.3g s = %.0f x critical); "
                  "state finite after stop: %d; message: %s\n",
                  completed, sim.dt(), sim.dt() / critical, all_finite(sim.particles()) ? 1 : 0,
                  msg.c_str());
    }
  }
  std::printf("[guards blow-up] after %ld steps: removed %ld of %zu, kinetic %.3g J\n", completed,
              sim.removed_particles(), sim.particles().size(), sim.energies().kinetic());
  EXPECT_TRUE(stopped) << "an unstable run went 500 steps without a guard firing";
  EXPECT_LT(completed, 300);
}

TEST(Guards, ParticlesLeavingTheDomainAreRemovedAndCounted) {
  SceneConfig c;
  c.source = "guards_test.yaml";
  c.materials.push_back({"sand", 2600.0, 1e7, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "sand";
  c.interactions.push_back(ic);
  scene::ExplicitParticles ex;
  ex.material = "sand";
  // Ten spheres flying out through the four side faces, each in its own horizontal plane so they
  // never meet, and ten resting far above them.
  const double r = 0.003;
  const double dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (int k = 0; k < 10; ++k) {
    scene::ExplicitSphere s;
    s.radius = r;
    s.position = {0.05, 0.05, 0.01 + 0.008 * k};
    s.velocity = {2 * dirs[k % 4][0], 2 * dirs[k % 4][1], 0};
    ex.spheres.push_back(s);
  }
  for (int k = 0; k < 10; ++k) {
    scene::ExplicitSphere s;
    s.radius = r;
    s.position = {0.01 + 0.008 * k, 0.05, 0.093};
    ex.spheres.push_back(s);
  }
  c.particles.push_back(ex);
  c.domain.min = {0, 0, 0};
  c.domain.max = {0.1, 0.1, 0.1};
  c.simulation.gravity = {0, 0, 0};
  c.simulation.duration = 1;
  Simulation sim(c, one_thread());
  ASSERT_EQ(sim.particles().size(), 20u);
  EXPECT_EQ(sim.removed_particles(), 0);
  const double t_out = 0.1 / 2.0;  // 2 m/s across at most 0.1 m
  sim.run_until(t_out);
  EXPECT_EQ(sim.removed_particles(), 10);
  const ParticleState& p = sim.particles();
  long removed_flags = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) {
      ++removed_flags;
      EXPECT_LT(p.id[i], 10) << "a resting sphere was removed";
    }
  }
  EXPECT_EQ(removed_flags, 10);
  // Removed spheres no longer count: the remaining ones are at rest, so no kinetic energy.
  EXPECT_EQ(sim.energies().kinetic(), 0.0);
  // Stepping on neither re-counts nor resurrects them.
  for (int s = 0; s < 100; ++s) sim.step();
  EXPECT_EQ(sim.removed_particles(), 10);
}

TEST(Guards, NanBornInAContactNamesStepParticleAndContact) {
  // Two spheres moved onto the same centre: the contact normal is undefined and the force is
  // NaN. The guard must stop the step that produced it and name the pair.
  SceneConfig c = lattice_box(1.999);
  Simulation sim(c, one_thread());
  for (int s = 0; s < 5; ++s) sim.step();
  sim.mutable_particles().position[63] = sim.particles().position[62];
  sim.mutable_particles().velocity[63] = sim.particles().velocity[62];  // still coincident after the drift
  sim.mutable_particles().force[63] = sim.particles().force[62];
  sim.invalidate_neighbors();
  try {
    sim.step();
    FAIL() << "coincident spheres produced no error";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    SCOPED_TRACE(msg);
    EXPECT_THAT(msg, HasSubstr("step 6 "));
    EXPECT_THAT(msg, ::testing::ContainsRegex("particle 6[23] has a non-finite state"));
    EXPECT_THAT(msg, HasSubstr("contact 62-63"));
  }
}

}  // namespace
}  // namespace soil_dem
