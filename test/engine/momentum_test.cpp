// Conservation of linear and angular momentum in a colliding cloud without gravity or walls: the
// contact forces (normal, tangential with Coulomb slip, rolling resistance) act in equal and
// opposite pairs through a common contact point, so velocity Verlet conserves
// P = sum m v and L = sum (m x cross v + I w) to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/particle_generation.h"

namespace soil_dem {
namespace {

using scene::SceneConfig;

// ~500 spheres inserted at solid fraction 0.3 in a cube around the origin, given random
// velocities and spins, in a domain far larger than the cloud. No gravity, no walls.
SceneConfig cloud_scene(scene::NormalLaw law, unsigned long seed) {
  SceneConfig c;
  c.source = "momentum_test";
  c.name = "cloud";
  c.materials.push_back({"grain", 2600.0, 1e7, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "grain";
  ic.normal = law;
  if (law == scene::NormalLaw::linear) {
    ic.normal_stiffness = 2e4;
    ic.tangential_stiffness = 2e4 * 2.0 / 7.0;
  }
  ic.restitution = 0.5;
  ic.friction = 0.5;
  ic.rolling_friction = 0.1;
  ic.rolling_damping = 0.3;
  c.interactions.push_back(ic);

  const double h = 0.0475;  // half edge of the insertion cube, m
  scene::RandomParticles rp;
  rp.material = "grain";
  rp.region = scene::BoxRegion{{-h, -h, -h}, {h, h, h}};
  rp.grading = scene::UniformGrading{0.009, 0.011};
  rp.solid_fraction = 0.3;
  rp.max_attempts_per_particle = 100000;
  c.particles.push_back(rp);
  c.simulation.seed = seed;
  ParticleState generated;
  generate_particles(c, generated);

  Rng rng(seed * 7 + 1);
  scene::ExplicitParticles ex;
  ex.material = "grain";
  for (std::size_t i = 0; i < generated.size(); ++i) {
    scene::ExplicitSphere s;
    const Vec3& x = generated.position[i];
    s.position = {x.x(), x.y(), x.z()};
    s.radius = generated.radius[i];
    // Velocities converge on the centre a little, so the cloud collides before it disperses.
    s.velocity = {rng.uniform(-1, 1) - 5 * x.x(), rng.uniform(-1, 1) - 5 * x.y(),
                  rng.uniform(-1, 1) - 5 * x.z()};
    s.angular_velocity = {rng.uniform(-200, 200), rng.uniform(-200, 200), rng.uniform(-200, 200)};
    ex.spheres.push_back(s);
  }
  c.particles = {ex};
  c.domain.min = {-1, -1, -1};
  c.domain.max = {1, 1, 1};
  c.simulation.gravity = {0, 0, 0};
  c.simulation.time_step.fraction_of_critical = 0.2;
  c.simulation.duration = 1.0;
  return c;
}

struct Momenta {
  Vec3 linear = Vec3::Zero();
  Vec3 angular = Vec3::Zero();
  double linear_scale = 0;   // sum |m v|
  double angular_scale = 0;  // sum |m x cross v| + |I w|
};

Momenta momenta(const ParticleState& p) {
  Momenta m;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.moving(i)) continue;
    const Vec3 mv = p.mass[i] * p.velocity[i];
    const Vec3 orbital = p.position[i].cross(mv);
    const Vec3 spin = p.angular_velocity[i] / p.inv_inertia[i];
    m.linear += mv;
    m.angular += orbital + spin;
    m.linear_scale += mv.norm();
    m.angular_scale += orbital.norm() + spin.norm();
  }
  return m;
}

void check_conservation(scene::NormalLaw law, const char* label) {
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(cloud_scene(law, 11), opt);
  const std::size_t n = sim.particles().size();
  ASSERT_GT(n, 400u);
  ASSERT_LT(n, 650u);
  // inv_inertia is that of a solid sphere, I = 0.4 m r^2.
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = sim.particles();
    ASSERT_NEAR(1.0 / p.inv_inertia[i], 0.4 * p.mass[i] * p.radius[i] * p.radius[i],
                1e-12 * p.mass[i] * p.radius[i] * p.radius[i]);
  }
  const Momenta m0 = momenta(sim.particles());
  double max_dp = 0, max_dl = 0;
  long max_contacts = 0, contact_steps = 0;
  for (int s = 1; s <= 2000; ++s) {
    sim.step();
    const Momenta m = momenta(sim.particles());
    max_dp = std::max(max_dp, (m.linear - m0.linear).norm() / m0.linear_scale);
    max_dl = std::max(max_dl, (m.angular - m0.angular).norm() / m0.angular_scale);
    if (s % 20 == 0) {
      const long c = sim.contact_stats().contacts;
      max_contacts = std::max(max_contacts, c);
      contact_steps += c > 0 ? 1 : 0;
    }
  }
  const EnergyReport e = sim.energies();
  std::printf("[momentum %s] N=%zu, 2000 steps of %.3g s: max |dP|/sum|mv| = %.3g, "
              "max |dL|/sum|L_i| = %.3g; max contacts %ld; damping %.3g J, friction %.3g J\n",
              label, n, sim.dt(), max_dp, max_dl, max_contacts, e.damping_dissipation,
              e.friction_dissipation);
  EXPECT_EQ(sim.removed_particles(), 0);
  // The cloud really collided, slid and rolled.
  EXPECT_GT(max_contacts, 50);
  EXPECT_GT(contact_steps, 50);  // of 100 samples
  EXPECT_GT(e.friction_dissipation, 0.0);
  EXPECT_GT(e.damping_dissipation, 0.0);
  EXPECT_LT(max_dp, 1e-10);
  EXPECT_LT(max_dl, 1e-10);
}

TEST(Momentum, HertzCloudConservesLinearAndAngularMomentum) {
  check_conservation(scene::NormalLaw::hertz, "hertz");
}

TEST(Momentum, LinearCloudConservesLinearAndAngularMomentum) {
  check_conservation(scene::NormalLaw::linear, "linear");
}

}  // namespace
}  // namespace soil_dem
