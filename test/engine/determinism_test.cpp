// Determinism across runs and threads (step_kernels.h): the pair pass splits the list over threads
// by a fixed schedule and the particle pass sums the thread buffers in thread order, so a run at
// one thread count is bit-identical from run to run; another thread count sums in another order
// and agrees to round-off. Three scenes: a frictional gas collapsing in a box, the same with a
// plate tool driven through it, and a bonded block breaking on a floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/tool/tool_body.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;

// Random non-overlapping spheres written as explicit spheres with random velocities and spins,
// in a closed box under gravity: contacts of every kind from the first steps on.
scene::SceneConfig gas_box() {
  scene::SceneConfig c = ts::base_scene("determinism_gas", Vec3(-0.01, -0.01, 0), Vec3(0.11, 0.11, 0.11),
                                        Vec3(0, 0, -9.81));
  c.materials = {ts::material("grain", 2600, 1e7, 0.3), ts::material("steel", 7800, 2e11, 0.3)};
  c.interactions = {ts::hertz("grain", "grain", 0.5, 0.5, 0.1, 0.3), ts::hertz("grain", "steel", 0.5, 0.4)};
  scene::RandomParticles rp;
  rp.material = "grain";
  rp.region = scene::BoxRegion{{0, 0, 0}, {0.1, 0.1, 0.1}};
  rp.grading = scene::UniformGrading{0.008, 0.011};
  rp.count = 600;
  c.particles = {rp};
  c.simulation.seed = 7;
  ParticleState generated;
  generate_particles(c, generated);
  Rng rng(11);
  scene::ExplicitParticles ex;
  ex.material = "grain";
  for (std::size_t i = 0; i < generated.size(); ++i) {
    const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 w(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50));
    ex.spheres.push_back(ts::sphere(generated.position[i], generated.radius[i], v, w));
  }
  c.particles = {ex};
  scene::WallConfig box;
  box.name = "box";
  box.material = "steel";
  box.geometry = scene::BoxWall{{0, 0, 0}, {0.1, 0.1, 0.1}, {}};
  c.walls = {box};
  ts::set_fraction_of_critical(c, 0.2);
  return c;
}

// A cemented block: a cubic lattice of spheres a hair apart, bonded to their neighbours, thrown at
// the floor with random velocities so that bonds and contacts load and most bonds break.
scene::SceneConfig bonded_block() {
  scene::SceneConfig c = ts::base_scene("determinism_bonds", Vec3(-0.05, -0.05, 0), Vec3(0.1, 0.1, 0.15),
                                        Vec3(0, 0, -9.81));
  c.materials = {ts::material("sand", 2650, 5e7, 0.25), ts::material("steel", 7800, 2e11, 0.3)};
  scene::InteractionConfig sand = ts::hertz("sand", "sand", 0.4, 0.5, 0.1, 0.3);
  scene::BondConfig b;
  b.gap = 1e-4;
  b.normal_stiffness = 2e9;
  b.shear_stiffness = 1e9;
  b.tensile_strength = 2e4;
  b.shear_strength = 3e4;
  sand.bond = b;
  c.interactions = {sand, ts::hertz("sand", "steel", 0.4, 0.4)};
  const double r = 0.004, s = 2 * r + 5e-5;
  Rng rng(5);
  scene::ExplicitParticles ex;
  ex.material = "sand";
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 6; ++k) {
        const Vec3 v(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), -0.8 + rng.uniform(-0.1, 0.1));
        ex.spheres.push_back(ts::sphere(Vec3(0.01 + i * s, 0.01 + j * s, 0.0045 + k * s), r, v));
      }
  c.particles = {ex};
  c.walls = {ts::plane_wall("floor", "steel", Vec3::Zero(), Vec3::UnitZ())};
  ts::set_fraction_of_critical(c, 0.2);
  return c;
}

tool::TriangleMesh plate(double half_width, double half_height) {
  tool::TriangleMesh m;  // in the body's y-z plane, normal x
  m.vertices = {Vec3(0, -half_width, -half_height), Vec3(0, half_width, -half_height),
                Vec3(0, half_width, half_height), Vec3(0, -half_width, half_height)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

struct Runner {
  std::unique_ptr<Simulation> sim;
  Runner(const scene::SceneConfig& sc, int threads, bool tool, bool observe = true) {
    RunOptions o;
    o.threads = threads;
    o.track_dissipation = observe;
    o.parallel_grain = 0;  // these scenes are small: every loop on both threads all the same
    sim = std::make_unique<Simulation>(sc, o);
    if (tool) {
      // A vertical plate swept through the box along x at 1.5 m/s, turning slowly about z.
      sim->add_tool(ToolBody("plate", plate(0.06, 0.04), 0.002, 1), [](double t) {
        ToolState st;
        st.T_world_body.translation() = Vec3(-0.004 + 1.5 * t, 0.05, 0.04);
        st.T_world_body.linear() = Eigen::AngleAxisd(2.0 * t, Vec3::UnitZ()).toRotationMatrix();
        st.v_world = Vec3(1.5, 0, 0);
        st.w_world = Vec3(0, 0, 2.0);
        return st;
      });
    }
  }
  void steps(long n) {
    for (long k = 0; k < n; ++k) sim->step();
  }
};

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!(a[i].x() == b[i].x() && a[i].y() == b[i].y() && a[i].z() == b[i].z())) return false;
  return true;
}

void expect_bit_identical(const Simulation& a, const Simulation& b) {
  const ParticleState &p = a.particles(), &q = b.particles();
  ASSERT_EQ(p.size(), q.size());
  EXPECT_TRUE(same_bits(p.position, q.position));
  EXPECT_TRUE(same_bits(p.velocity, q.velocity));
  EXPECT_TRUE(same_bits(p.angular_velocity, q.angular_velocity));
  EXPECT_TRUE(same_bits(p.force, q.force));
  EXPECT_TRUE(same_bits(p.torque, q.torque));
  const EnergyReport ea = a.energies(), eb = b.energies();
  EXPECT_EQ(ea.balance(), eb.balance());
  EXPECT_EQ(ea.friction_dissipation, eb.friction_dissipation);
  for (std::size_t k = 0; k < a.tools().size(); ++k) {
    EXPECT_TRUE(same_bits({a.tools()[k].force_world}, {b.tools()[k].force_world}));
    EXPECT_EQ(a.tools()[k].work, b.tools()[k].work);
  }
  EXPECT_EQ(a.bonds().broken, b.bonds().broken);
}

// Largest difference of each field over all particles, relative to the field's largest value
// (positions: to the smallest radius).
struct Difference {
  double x = 0, v = 0, w = 0, f = 0, t = 0;
  double max() const { return std::max({x, v, w, f, t}); }
};

double relative(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double scale = 0) {
  double d = 0, s = scale;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d = std::max(d, (a[i] - b[i]).norm());
    if (scale == 0) s = std::max(s, a[i].norm());
  }
  return s > 0 ? d / s : d;
}

Difference difference(const Simulation& a, const Simulation& b) {
  const ParticleState &p = a.particles(), &q = b.particles();
  const double r_min = *std::min_element(p.radius.begin(), p.radius.end());
  return {relative(p.position, q.position, r_min), relative(p.velocity, q.velocity),
          relative(p.angular_velocity, q.angular_velocity), relative(p.force, q.force),
          relative(p.torque, q.torque)};
}

void print(const char* what, long steps, const Difference& d) {
  std::printf("[determinism] %s, 1 vs 2 threads after %ld steps: x %.2g (of r_min), v %.2g, w %.2g, f %.2g, "
              "torque %.2g (of the largest)\n",
              what, steps, d.x, d.v, d.w, d.f, d.t);
}

// Two threads twice: bit for bit. Then one thread against two over a short run: round-off only.
// `tolerance` is a few times the largest relative difference measured (2026-12-17, this test's
// output): summing in another order changes last bits, which the contacts amplify a little.
// `exercised` checks on the first run that the scene did what the test is about.
void check(const scene::SceneConfig& sc, bool tool, long bit_steps, long short_steps, double tolerance,
           const char* what, const std::function<void(const Simulation&)>& exercised) {
  Runner a(sc, 2, tool), b(sc, 2, tool);
  a.steps(bit_steps);
  b.steps(bit_steps);
  exercised(*a.sim);
  expect_bit_identical(*a.sim, *b.sim);
  Runner one(sc, 1, tool), two(sc, 2, tool);
  one.steps(short_steps);
  two.steps(short_steps);
  const Difference d = difference(*one.sim, *two.sim);
  print(what, short_steps, d);
  EXPECT_GT(d.max(), 0.0) << "one and two threads should sum in another order";
  EXPECT_LT(d.x, tolerance);
  EXPECT_LT(d.v, tolerance);
  EXPECT_LT(d.w, tolerance);
  EXPECT_LT(d.f, tolerance);
  EXPECT_LT(d.t, tolerance);
}

// The tolerance: 1 vs 2 threads measured at most 1.3e-13 (positions, 5e-16 m; built with
// -ffp-contract=off, 2026-12-17) after 300 steps; 1.6e-14 with fused multiply-adds, which round
// once where the unfused code rounds twice.
constexpr double kRoundOff = 5e-13;

TEST(Determinism, FrictionalGasIsBitIdenticalAtTwoThreadsAndAgreesWithOne) {
  check(gas_box(), false, 800, 300, kRoundOff, "frictional gas", [](const Simulation& s) {
    EXPECT_GT(s.contact_stats().contacts, 50);
  });
}

TEST(Determinism, MovingToolIsBitIdenticalAtTwoThreadsAndAgreesWithOne) {
  check(gas_box(), true, 800, 300, kRoundOff, "plate through the gas", [](const Simulation& s) {
    EXPECT_GT(s.tools()[0].contacts.size(), 5u) << "the plate must be in the grains";
    EXPECT_GT(s.tools()[0].work, 0.0);
  });
}

TEST(Determinism, BondedBlockIsBitIdenticalAtTwoThreadsAndAgreesWithOne) {
  // The stiff bonds amplify the round-off more: measured 1.9e-11 (force) after 300 steps.
  check(bonded_block(), false, 800, 300, 5e-11, "bonded block", [](const Simulation& s) {
    // Measured: 65 of the block's bonds intact after 800 steps, the others broken.
    EXPECT_GT(s.bonds().broken, 100) << "few bonds broke: the test would miss the break path";
    EXPECT_GT(s.bonds().bonds.size(), 30u) << "no bonds left to load";
  });
}

// The neighbour skin is a pure speed knob (the presets widen it for digs): the list holds every
// contact whatever its margin, a pair out of contact contributes nothing, and a particle's
// contacts are summed in the same order, so a skin of a whole radius gives the same bits as the
// default 0.2 with the plate stirring the gas.
TEST(Determinism, TheSkinChangesNoBit) {
  for (bool tool : {false, true}) {
    scene::SceneConfig wide = gas_box();
    wide.simulation.skin_fraction = 1.0;
    Runner narrow_run(gas_box(), 1, tool, false), wide_run(wide, 1, tool, false);
    narrow_run.steps(600);
    wide_run.steps(600);
    EXPECT_GT(wide_run.sim->neighbors().skin, 4.9 * narrow_run.sim->neighbors().skin);
    const ParticleState &p = narrow_run.sim->particles(), &q = wide_run.sim->particles();
    EXPECT_TRUE(same_bits(p.position, q.position)) << (tool ? "with the plate" : "gas");
    EXPECT_TRUE(same_bits(p.angular_velocity, q.angular_velocity)) << (tool ? "with the plate" : "gas");
  }
}

// Booking the energy terms must not change the run: the kernels that observe them do the same
// arithmetic on the forces as those that do not. (With the compiler's default contraction of
// a * b + c into fused multiply-adds, the two instantiations fused differently and parted after
// a few hundred steps; the package builds with -ffp-contract=off.)
TEST(Determinism, ObservingTheEnergyDoesNotChangeTheRun) {
  for (bool tool : {false, true}) {
    Runner watched(gas_box(), 1, tool, true), plain(gas_box(), 1, tool, false);
    watched.steps(600);
    plain.steps(600);
    const ParticleState &p = watched.sim->particles(), &q = plain.sim->particles();
    EXPECT_TRUE(same_bits(p.position, q.position)) << (tool ? "with the plate" : "gas");
    EXPECT_TRUE(same_bits(p.velocity, q.velocity)) << (tool ? "with the plate" : "gas");
    EXPECT_TRUE(same_bits(p.angular_velocity, q.angular_velocity)) << (tool ? "with the plate" : "gas");
    EXPECT_GT(watched.sim->energies().friction_dissipation, 0.0) << "the watched run books its dissipation";
  }
}

}  // namespace
}  // namespace soil_dem
