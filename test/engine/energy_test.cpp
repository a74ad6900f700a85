// Energy bookkeeping of the engine: with no dissipation the total mechanical energy (kinetic +
// gravitational + elastic) is conserved by the velocity-Verlet integrator; with dissipation
// (contact dashpots, Coulomb slip, Cundall global damping) and moving walls the balance
// total + dissipated - wall work stays constant. Every dissipation term is booked where it
// happens (no residual), so the balance checks them against the integration.
// Tolerances are about 3 times the figures measured on 2026-12-17 (printed by each test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/particle_generation.h"

namespace soil_dem {
namespace {

using scene::SceneConfig;

struct BoxSpec {
  long count = 1000;
  double d_min = 0.009, d_max = 0.011;  // m
  double side = 0.13;                   // m, edge of the closed box (and the insertion region)
  double restitution = 1.0;
  double friction = 0.0;
  double global_damping = 0.0;
  double fraction_of_critical = 0.1;
  double speed = 0.5;  // m/s, each velocity component uniform in [-speed, speed]
  double spin = 0.0;   // rad/s, each angular velocity component uniform in [-spin, spin]
  unsigned long seed = 3;
};

// Random non-overlapping spheres in a closed box under gravity, with random initial velocities.
// The spheres are generated once by random insertion and then written as explicit spheres with
// their velocities, so the engine's critical time step sees the real impact speeds.
SceneConfig closed_box_scene(const BoxSpec& s) {
  SceneConfig c;
  c.source = "energy_test";
  c.name = "energy_box";
  c.materials.push_back({"grain", 2600.0, 1e7, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "grain";
  ic.normal = scene::NormalLaw::hertz;
  ic.restitution = s.restitution;
  ic.friction = s.friction;
  c.interactions.push_back(ic);

  scene::RandomParticles rp;
  rp.material = "grain";
  rp.region = scene::BoxRegion{{0, 0, 0}, {s.side, s.side, s.side}};
  rp.grading = scene::UniformGrading{s.d_min, s.d_max};
  rp.count = s.count;
  c.particles.push_back(rp);
  c.simulation.seed = s.seed;
  ParticleState generated;
  generate_particles(c, generated);

  Rng rng(s.seed + 1000);
  scene::ExplicitParticles ex;
  ex.material = "grain";
  for (std::size_t i = 0; i < generated.size(); ++i) {
    scene::ExplicitSphere sp;
    const Vec3& x = generated.position[i];
    sp.position = {x.x(), x.y(), x.z()};
    sp.radius = generated.radius[i];
    sp.velocity = {rng.uniform(-s.speed, s.speed), rng.uniform(-s.speed, s.speed),
                   rng.uniform(-s.speed, s.speed)};
    sp.angular_velocity = {rng.uniform(-s.spin, s.spin), rng.uniform(-s.spin, s.spin),
                           rng.uniform(-s.spin, s.spin)};
    ex.spheres.push_back(sp);
  }
  c.particles.clear();
  c.particles.push_back(ex);

  scene::WallConfig box;
  box.name = "box";
  box.material = "grain";
  box.geometry = scene::BoxWall{{0, 0, 0}, {s.side, s.side, s.side}, {}};
  c.walls.push_back(box);
  // The domain's lowest z is the box floor, so the gravitational energy is measured from it.
  c.domain.min = {-0.01, -0.01, 0.0};
  c.domain.max = {s.side + 0.01, s.side + 0.01, s.side + 0.01};
  c.simulation.gravity = {0, 0, -9.81};
  c.simulation.time_step.fraction_of_critical = s.fraction_of_critical;
  c.simulation.duration = 1.0;
  c.simulation.global_damping = s.global_damping;
  return c;
}

RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  o.track_dissipation = true;
  return o;
}

// (a) Elastic (e = 1), frictionless, gravity on, closed box: the total energy is conserved.
TEST(Energy, ElasticFrictionlessTotalEnergyDriftBelowOnePerMilleOver1e5Steps) {
  BoxSpec spec;
  spec.count = 1000;
  spec.speed = 0.5;
  spec.fraction_of_critical = 0.1;
  Simulation sim(closed_box_scene(spec), one_thread());
  ASSERT_EQ(sim.particles().size(), 1000u);
  ASSERT_FALSE(sim.time_step().unstable);
  const EnergyReport e0 = sim.energies();
  const double total0 = e0.total();
  ASSERT_GT(e0.kinetic(), 0.1 * total0);
  ASSERT_GT(e0.gravitational, 0.1 * total0);

  const long steps = 100000;
  double max_drift = 0;
  long contact_samples = 0, max_contacts = 0;
  for (long s = 1; s <= steps; ++s) {
    sim.step();
    if (s % 500 == 0) {
      const EnergyReport e = sim.energies();
      max_drift = std::max(max_drift, std::abs(e.total() - total0) / total0);
      const long contacts = sim.contact_stats().contacts;
      contact_samples += contacts > 0 ? 1 : 0;
      max_contacts = std::max(max_contacts, contacts);
    }
  }
  const EnergyReport e1 = sim.energies();
  std::printf("[energy a] N=%zu dt=%.3g s (critical %.3g s), %ld steps = %.3g s; E0=%.6g J "
              "E1=%.6g J; max |dE|/E0 = %.3g; max contacts %ld; dissipation %.3g J\n",
              sim.particles().size(), sim.dt(), sim.time_step().critical, steps, sim.time(), total0,
              e1.total(), max_drift, max_contacts, e1.damping_dissipation + e1.friction_dissipation);
  // The run was a real many-body test: contacts all along, the gas collapsed under gravity.
  EXPECT_GT(contact_samples, 150);
  EXPECT_GT(max_contacts, 100);
  EXPECT_EQ(sim.removed_particles(), 0);
  EXPECT_LT(max_drift, 1.5e-4);  // measured 4.84e-5
  EXPECT_LT(std::abs(e1.total() - total0) / total0, 1.5e-4);
  // Nothing dissipates in an elastic frictionless scene.
  EXPECT_LT(std::abs(e1.damping_dissipation) + std::abs(e1.friction_dissipation), 1e-6 * total0);
}

// (b) Hertz with dashpots (e = 0.5) and Coulomb friction (mu = 0.5): most of the energy is
// dissipated, and the balance total + damping + friction stays constant. Until 2026-12-17 the
// friction term was the residual of the balance, which then closed by construction (2.1e-4).
// Booked per contact it closes to 4.7e-3: the dashpots' work is booked with the mid-step
// velocity that sets their force, while the integrator's kinetic energy sees the force act over
// the end-of-step velocity, a first-order difference (+1.4 % of E0 in this box with the
// dashpots alone, friction off; docs/contact-models.md).
TEST(Energy, DampedFrictionalBalanceClosesWithoutResidual) {
  BoxSpec spec;
  spec.count = 500;
  spec.side = 0.11;
  spec.speed = 1.0;
  spec.spin = 50.0;
  spec.restitution = 0.5;
  spec.friction = 0.5;
  spec.fraction_of_critical = 0.1;
  Simulation sim(closed_box_scene(spec), one_thread());
  const EnergyReport e0 = sim.energies();
  const double total0 = e0.total(), balance0 = e0.balance();
  double max_dev = 0;
  while (sim.time() < 0.4) {
    sim.step();
    if (sim.step_count() % 200 == 0)
      max_dev = std::max(max_dev, std::abs(sim.energies().balance() - balance0) / total0);
  }
  const EnergyReport e1 = sim.energies();
  std::printf("[energy b] %ld steps, dt %.3g s: E0=%.5g J -> total %.5g J, damping %.4g J, "
              "friction %.4g J; max |balance - B0|/E0 = %.3g\n",
              sim.step_count(), sim.dt(), total0, e1.total(), e1.damping_dissipation,
              e1.friction_dissipation, max_dev);
  // Most of the energy went: kinetic energy gone, bed collapsed.
  EXPECT_GT(e1.damping_dissipation + e1.friction_dissipation, 0.5 * total0);
  EXPECT_GT(e1.damping_dissipation, 0.05 * total0);
  EXPECT_GT(e1.friction_dissipation, 0.05 * total0);
  EXPECT_LT(e1.kinetic(), 0.02 * total0);
  EXPECT_LT(max_dev, 1.5e-2);  // measured 4.73e-3
  EXPECT_LT(std::abs(e1.balance() - balance0) / total0, 1.5e-2);
}

// (c) Cundall global damping (lambda 0.3) on an otherwise elastic frictionless scene: the only
// dissipation is the global damping, and it is booked so the balance closes.
TEST(Energy, GlobalDampingDissipatesAndBalanceClosesWithinOnePerMille) {
  BoxSpec spec;
  spec.count = 500;
  spec.side = 0.11;
  spec.speed = 1.0;
  spec.spin = 50.0;
  spec.global_damping = 0.3;
  spec.fraction_of_critical = 0.1;
  Simulation sim(closed_box_scene(spec), one_thread());
  const EnergyReport e0 = sim.energies();
  const double total0 = e0.total(), balance0 = e0.balance();
  double max_dev = 0;
  while (sim.time() < 0.3) {
    sim.step();
    if (sim.step_count() % 200 == 0)
      max_dev = std::max(max_dev, std::abs(sim.energies().balance() - balance0) / total0);
  }
  const EnergyReport e1 = sim.energies();
  std::printf("[energy c] %ld steps: E0=%.5g J -> total %.5g J, damping %.4g J, friction %.3g J; "
              "max |balance - B0|/E0 = %.3g\n",
              sim.step_count(), total0, e1.total(), e1.damping_dissipation, e1.friction_dissipation,
              max_dev);
  EXPECT_GT(e1.damping_dissipation, 0.3 * total0);
  EXPECT_LT(e1.total(), 0.7 * total0);
  EXPECT_EQ(e1.friction_dissipation, 0.0);
  EXPECT_LT(max_dev, 1.2e-3);  // measured 4.14e-4
  EXPECT_LT(std::abs(e1.balance() - balance0) / total0, 1.2e-3);
}

// A bed settled in a box (floor and four sides), then rewritten as explicit spheres at rest with
// a lid plane just above its top that moves down at `lid_speed`.
struct LidScene {
  SceneConfig scene;
  std::size_t lid = 0;  // index of the lid in Simulation::walls()
};

LidScene settled_bed_with_lid(double lid_speed) {
  SceneConfig c;
  c.source = "energy_test";
  c.name = "energy_lid";
  c.materials.push_back({"grain", 2600.0, 1e7, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "grain";
  ic.normal = scene::NormalLaw::hertz;
  ic.restitution = 0.5;
  ic.friction = 0.5;
  c.interactions.push_back(ic);
  c.simulation.gravity = {0, 0, -9.81};
  c.simulation.time_step.fraction_of_critical = 0.2;
  c.simulation.duration = 1.0;
  c.simulation.seed = 5;
  // A tall column at solid fraction ~0.22 that settles into a bed a few layers deep.
  scene::RandomParticles rp;
  rp.material = "grain";
  rp.region = scene::BoxRegion{{0, 0, 0}, {0.06, 0.06, 0.2}};
  rp.grading = scene::UniformGrading{0.009, 0.011};
  rp.count = 300;
  c.particles = {rp};
  c.walls.clear();
  scene::WallConfig box;
  box.name = "box";
  box.material = "grain";
  box.geometry = scene::BoxWall{{0, 0, 0}, {0.06, 0.06, 0.2},
                                {scene::BoxFace::xmin, scene::BoxFace::xmax, scene::BoxFace::ymin,
                                 scene::BoxFace::ymax, scene::BoxFace::zmin}};
  c.walls.push_back(box);
  c.domain.min = {-0.01, -0.01, 0.0};
  c.domain.max = {0.07, 0.07, 0.25};
  Simulation settle(c, one_thread());
  scene::DepositionConfig dep;
  dep.enabled = true;
  dep.kinetic_energy_per_particle = 1e-9;
  dep.max_time = 1.0;
  dep.check_interval = 0.02;
  settle.deposit(dep);

  const ParticleState& p = settle.particles();
  scene::ExplicitParticles ex;
  ex.material = "grain";
  double top = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) continue;
    scene::ExplicitSphere sp;
    sp.position = {p.position[i].x(), p.position[i].y(), p.position[i].z()};
    sp.radius = p.radius[i];
    ex.spheres.push_back(sp);
    top = std::max(top, p.position[i].z() + p.radius[i]);
  }
  LidScene out;
  out.scene = c;
  out.scene.particles = {ex};
  scene::WallConfig lid;
  lid.name = "lid";
  lid.material = "grain";
  lid.geometry = scene::PlaneWall{{0, 0, top + 0.0005}, {0, 0, -1}};
  lid.motion = scene::VelocityMotion{{0, 0, -lid_speed}};
  out.scene.walls.push_back(lid);
  out.lid = 5;  // after the five box faces
  return out;
}

// (d) A lid moving down into a settled bed does positive work on it; the work appears in
// wall_work and the balance total + dissipated - wall work closes.
TEST(Energy, MovingWallWorkEntersTheBalance) {
  const LidScene ls = settled_bed_with_lid(0.05);
  Simulation sim(ls.scene, one_thread());
  ASSERT_EQ(sim.walls().size(), 6u);
  ASSERT_EQ(sim.walls()[ls.lid].name, "lid");
  const EnergyReport e0 = sim.energies();
  const double balance0 = e0.balance();
  double max_dev = 0, max_lid_load = 0;
  while (sim.time() < 0.08) {
    sim.step();
    max_lid_load = std::max(max_lid_load, sim.walls()[ls.lid].normal_load());
    if (sim.step_count() % 100 == 0) max_dev = std::max(max_dev, std::abs(sim.energies().balance() - balance0));
  }
  const EnergyReport e1 = sim.energies();
  const double scale = e0.total() + e1.wall_work;
  std::printf("[energy d] %ld steps: E0=%.5g J, wall work %.4g J, damping %.4g J, friction %.4g J, "
              "elastic %.3g J; max lid load %.3g N; max |balance - B0| = %.3g J (%.3g of E0 + W)\n",
              sim.step_count(), e0.total(), e1.wall_work, e1.damping_dissipation,
              e1.friction_dissipation, e1.elastic, max_lid_load, max_dev, max_dev / scale);
  EXPECT_GT(max_lid_load, 1.0);  // the lid really pressed on the bed
  EXPECT_GT(e1.wall_work, 0.0);
  EXPECT_GT(e1.wall_work, 0.01 * e0.total());  // enough work for the check to mean something
  EXPECT_LT(max_dev / scale, 1.2e-4);  // measured 4.03e-5
  EXPECT_LT(std::abs(e1.balance() - balance0) / scale, 1.2e-4);
}

// Wall::work is documented per wall ("cumulative work done by the wall on the particles"): the
// moving lid carries all of the work, the fixed faces none.
TEST(Energy, WallWorkIsRecordedPerWall) {
  const LidScene ls = settled_bed_with_lid(0.05);
  Simulation sim(ls.scene, one_thread());
  while (sim.time() < 0.05) sim.step();
  const EnergyReport e = sim.energies();
  ASSERT_GT(e.wall_work, 0.0);
  double sum = 0;
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    sum += sim.walls()[w].work;
    if (w != ls.lid) {
      EXPECT_EQ(sim.walls()[w].work, 0.0) << "fixed wall " << sim.walls()[w].name;
    }
  }
  EXPECT_NEAR(sim.walls()[ls.lid].work, e.wall_work, 1e-12 * std::abs(e.wall_work));
  EXPECT_NEAR(sum, e.wall_work, 1e-9 * std::abs(e.wall_work));
}

}  // namespace
}  // namespace soil_dem
