// Sleeping grains (simulation.sleep): a grain at rest stops being integrated and its pairs with
// other sleepers stop being evaluated. Until a grain sleeps the sleeping kernels give the same
// bits as the plain ones; a bed at rest falls asleep and stays put with its springs as they
// were; a fast grain wakes what it hits and does not pass through; the kinetic energy taken out
// closes the energy balance; runs stay bit-identical; scenes it cannot serve are refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <utility>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

const std::string kHead =
    "name: sleep\n"
    "materials:\n"
    "  - {name: sand, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
    "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
    "interactions:\n"
    "  - {materials: [sand, sand], normal: linear, normal_stiffness: 4.0e4, tangential_stiffness: 1.0e4,"
    " restitution: 0.4, friction: 0.5}\n"
    "  - {materials: [sand, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5}\n"
    "domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.3]}\n"
    "walls:\n"
    "  - {name: bin, material: steel, box: {min: [0, 0, 0], max: [0.06, 0.06, 0.3],"
    " faces: [xmin, xmax, ymin, ymax, zmin]}}\n";

class Sleep : public ::testing::Test {
 protected:
  // One settled bed of 400 grains for every test (deposited once).
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() / "soil_dem_sleep_test";
    std::filesystem::create_directories(dir_);
    bed_ = (dir_ / "bed.h5").string();
    const std::string text = kHead +
                             "particles:\n"
                             "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.06, 0.06, 0.12]}},\n"
                             "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 400}\n"
                             "simulation: {duration: 0.1, threads: 1}\n"
                             "deposition: {kinetic_energy_per_particle: 1.0e-9}\n";
    const scene::SceneConfig scene = scene::parse_scene_text(text, "bed.yaml");
    Simulation sim(scene);
    sim.deposit(scene.deposition);
    sim.save_bed(bed_);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static scene::SceneConfig scene(const std::string& sleep, int threads = 1) {
    return scene::parse_scene_text(kHead + "particles: {from_file: " + bed_ + "}\n" +
                                       "simulation: {duration: 0.1, threads: " + std::to_string(threads) +
                                       (sleep.empty() ? "" : ", sleep: " + sleep) + "}\n",
                                   "sleep.yaml");
  }

  static long asleep(const Simulation& sim) {
    long n = 0;
    for (auto f : sim.particles().flags) n += (f & kAsleep) != 0;
    return n;
  }

  static inline std::filesystem::path dir_;
  static inline std::string bed_;
};

std::string error_of(const std::string& text) {
  try {
    scene::parse_scene_text(text, "sleep.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(Sleep, TheSleepingKernelsChangeNoBitUntilAGrainSleeps) {
  Simulation plain(scene(""));
  // A threshold no grain of the settling bed is below: the sleeping kernels run, nobody sleeps.
  Simulation watched(scene("{speed: 1.0e-12, rest_time: 0.01}"));
  for (int k = 0; k < 2000; ++k) {
    plain.step();
    watched.step();
  }
  EXPECT_EQ(asleep(watched), 0);
  EXPECT_GT(watched.state().sleep.steps, 0);
  ASSERT_EQ(plain.particles().size(), watched.particles().size());
  for (std::size_t i = 0; i < plain.particles().size(); ++i) {
    ASSERT_EQ(plain.particles().position[i], watched.particles().position[i]) << i;
    ASSERT_EQ(plain.particles().velocity[i], watched.particles().velocity[i]) << i;
  }
}

TEST_F(Sleep, ABedAtRestFallsAsleepAndStaysPutWithItsSprings) {
  Simulation sim(scene("{speed: 0.01, rest_time: 0.01}"));
  sim.run_until(0.05);
  // All but the deposited bed's few rattlers (a grain or two spinning in its cage, docs).
  const long n = static_cast<long>(sim.particles().size());
  EXPECT_GE(asleep(sim), n - n / 50);
  EXPECT_EQ(sim.state().sleep.asleep, asleep(sim));
  EXPECT_GT(sim.state().ledger.sleep, 0.0);
  const std::vector<Vec3> x = sim.particles().position;
  const std::vector<std::uint8_t> flags = sim.particles().flags;
  const auto sleeping_springs = [&](const Simulation& s) {
    std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> springs;
    const NeighborList& nl = s.neighbors();
    for (std::size_t i = 0; i < s.particles().size(); ++i)
      for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) {
        const std::size_t j = nl.j[k];
        if ((flags[i] & kAsleep) && (flags[j] & kAsleep))
          springs[{i, j}].assign(nl.history.begin() + k * nl.history_stride,
                                 nl.history.begin() + (k + 1) * nl.history_stride);
      }
    return springs;
  };
  const auto springs = sleeping_springs(sim);
  EXPECT_GT(springs.size(), 100u);
  const long sleeps = sim.state().sleep.sleeps;
  sim.run_until(0.1);
  for (std::size_t i = 0; i < x.size(); ++i)
    if (flags[i] & kAsleep) {
      EXPECT_EQ(sim.particles().position[i], x[i]) << i;
      EXPECT_TRUE(sim.particles().flags[i] & kAsleep) << i;  // nothing woke it
    }
  EXPECT_EQ(sleeping_springs(sim), springs);
  EXPECT_GE(sim.state().sleep.sleeps, sleeps);
  // A phase that holds the tools (a deposition) wakes every grain; their springs are the ones
  // they fell asleep with.
  PhaseOverrides hold;
  hold.hold_tools = true;
  sim.set_phase(hold);
  sim.step();
  EXPECT_EQ(asleep(sim), 0);
  EXPECT_EQ(sim.state().sleep.asleep, 0);
}

TEST_F(Sleep, AFastGrainWakesWhatItHitsAndDoesNotPassThrough) {
  Simulation sim(scene("{speed: 0.01, rest_time: 0.01, wake_speed: 0.05}"));
  sim.run_until(0.05);
  const long n = static_cast<long>(sim.particles().size());
  ASSERT_GE(asleep(sim), n - n / 50);
  // The highest grain is woken and thrown down into the sleeping bed at 1 m/s.
  ParticleState& p = sim.mutable_particles();
  std::size_t top = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.position[i].z() > p.position[top].z()) top = i;
  const double z0 = p.position[top].z();
  p.flags[top] = static_cast<std::uint8_t>(p.flags[top] & ~kAsleep);
  p.velocity[top] = Vec3(0, 0, -1.0);
  sim.particles_edited();
  const long wakes_before = sim.state().sleep.wakes;
  sim.run_until(0.08);
  EXPECT_GT(sim.state().sleep.wakes - wakes_before, 3);
  // Stopped by the grains below (woken, then pushed): it sank less than a grain diameter.
  EXPECT_GT(sim.particles().position[top].z(), z0 - 0.006);
  EXPECT_LT(sim.contact_stats().max_overlap_ratio, 0.2);
}

// With wake_speed out of reach only the balance check can wake a sleeper: a grain thrown into the
// sleeping bed wakes what it loads through it, and without the check nothing wakes.
TEST_F(Sleep, TheBalanceCheckWakesWhatALoadReaches) {
  for (const bool check : {true, false}) {
    Simulation sim(scene(std::string("{speed: 0.01, rest_time: 0.01, wake_speed: 1000") +
                         (check ? ", balance_interval: 10, unbalance: 20}" : "}")));
    sim.run_until(0.05);
    ParticleState& p = sim.mutable_particles();
    std::size_t top = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.position[i].z() > p.position[top].z()) top = i;
    p.flags[top] = static_cast<std::uint8_t>(p.flags[top] & ~kAsleep);
    p.velocity[top] = Vec3(0, 0, -1.0);
    sim.particles_edited();
    const long wakes = sim.state().sleep.wakes;
    sim.run_until(0.08);
    if (check) EXPECT_GT(sim.state().sleep.wakes - wakes, 1) << "with the balance check";
    else EXPECT_EQ(sim.state().sleep.wakes - wakes, 0) << "without it";
  }
}

TEST_F(Sleep, TheEnergyTakenOutClosesTheBalance) {
  Simulation sim(scene("{speed: 0.01, rest_time: 0.01}"));
  const double b0 = sim.energies().balance();
  const double scale = std::abs(sim.energies().total());
  sim.run_until(0.05);
  EXPECT_GT(sim.state().ledger.sleep, 0.0);
  EXPECT_NEAR(sim.energies().balance(), b0, 1e-3 * scale);
}

TEST_F(Sleep, RunsAreBitIdenticalAtAFixedThreadCount) {
  Simulation a(scene("{speed: 0.01, rest_time: 0.01}", 2)), b(scene("{speed: 0.01, rest_time: 0.01}", 2));
  a.run_until(0.03);
  b.run_until(0.03);
  EXPECT_GT(a.state().sleep.sleeps, 0);
  EXPECT_EQ(a.state().sleep.sleeps, b.state().sleep.sleeps);
  EXPECT_EQ(a.particles().position, b.particles().position);
  EXPECT_EQ(a.particles().flags, b.particles().flags);
}

TEST_F(Sleep, AResumedRunSleepsAsTheOneThatNeverStopped) {
  const scene::SceneConfig s = scene("{speed: 0.01, rest_time: 0.01}");
  Simulation whole(s), first(s);
  whole.run_until(0.02);
  first.run_until(0.02);
  ASSERT_GT(first.state().sleep.asleep, 0);
  const std::string bed = (dir_ / "resume.h5").string();
  first.save_bed(bed);
  const RunRecord record = first.run_record();
  scene::SceneConfig again = s;
  again.bed_file = bed;
  Simulation resumed(again);
  resumed.resume(record);
  EXPECT_EQ(resumed.state().sleep.asleep, first.state().sleep.asleep);
  whole.run_until(0.04);
  resumed.run_until(0.04);
  EXPECT_EQ(resumed.particles().position, whole.particles().position);
  EXPECT_EQ(resumed.particles().flags, whole.particles().flags);
  EXPECT_EQ(resumed.state().sleep.sleeps, whole.state().sleep.sleeps);
}

TEST_F(Sleep, ScenesItCannotServeAreRefusedNamingTheKey) {
  const std::string particles =
      "particles:\n"
      "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.06, 0.06, 0.12]}},\n"
      "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 10}\n";
  EXPECT_THAT(error_of(kHead + particles + "simulation: {duration: 0.1, plane_strain: true, sleep: {}}\n"),
              HasSubstr("simulation.sleep: sleeping grains cannot be used with simulation.plane_strain"));
  EXPECT_THAT(error_of(kHead + particles + "simulation: {duration: 0.1, sleep: {speed: 0.01, wake_speed: 0.001}}\n"),
              HasSubstr("simulation.sleep.wake_speed"));
  EXPECT_THAT(error_of(kHead + particles + "simulation: {duration: 0.1, sleep: {speed: 0.01, nap: 1}}\n"),
              HasSubstr("nap"));
}

}  // namespace
}  // namespace soil_dem
