// The small dig (config/scenes/small_dig.yaml), shortened: a coarser time step and the run ends
// when the trajectory does. The bucket comes down through the air, digs, curls and lifts out.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

struct Sample {
  double t;
  Vec3 force;
  long fill;
  double fill_mass;
  double tip_z;
};

double total_mass(const ParticleState& s) {
  double m = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.active(i)) m += s.mass[i];
  return m;
}

TEST(SmallDig, DraftFillAndMassConservation) {
  const auto start = std::chrono::steady_clock::now();
  const scene::SceneConfig cfg = scene::load_scene_file(
      std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/small_dig.yaml",
      {"simulation.time_step.fraction_of_critical=0.4", "simulation.duration=5.0", "simulation.threads=2"});
  RunOptions opt;
  opt.track_dissipation = false;
  Simulation sim(cfg, opt);
  ASSERT_EQ(sim.tools().size(), 1u);
  const double mass0 = total_mass(sim.particles());
  const std::size_t n0 = sim.particles().size();
  sim.deposit(cfg.deposition);
  EXPECT_EQ(sim.removed_particles(), 0);
  EXPECT_EQ(sim.tool_fill(0).count, 0);  // the bucket waited in the air

  std::vector<Sample> samples;
  const double interval = 0.1;
  while (sim.time() < cfg.simulation.duration - 0.5 * sim.dt()) {
    sim.run_until(sim.time() + interval);
    const ToolBody& b = sim.tools()[0];
    const tool::FillResult f = sim.tool_fill(0);
    // The lip (bucket_tip) is 1.5 m along the bucket x axis.
    const double tip_z = (b.state().T_world_body * Vec3(1.5, 0, 0)).z();
    samples.push_back({sim.time(), b.force_world, f.count, f.mass, tip_z});
  }
  auto at = [&](double t) {
    return *std::min_element(samples.begin(), samples.end(), [t](const Sample& a, const Sample& b) {
      return std::abs(a.t - t) < std::abs(b.t - t);
    });
  };
  // In the air (the lip is well above the bed until ~0.9 s): no force.
  double air_max = 0;
  for (const auto& s : samples)
    if (s.t < 0.75) air_max = std::max(air_max, s.force.norm());
  EXPECT_LT(air_max, 1.0);
  // In the soil: a draft force against the motion (the bucket drags towards -x, the soil pushes
  // it towards +x), well above the air value.
  double drag_mean = 0;
  int drag_n = 0;
  double peak = 0;
  for (const auto& s : samples) {
    peak = std::max(peak, s.force.norm());
    if (s.t > 1.6 && s.t < 3.2) {
      drag_mean += s.force.x();
      ++drag_n;
    }
  }
  drag_mean /= std::max(drag_n, 1);
  EXPECT_GT(drag_mean, 300.0);
  EXPECT_GT(peak, 1000.0);
  // Fill grows during the dig and stays after the lift-out.
  const Sample entry = at(1.3), mid = at(2.2), late = at(3.4), end = samples.back();
  EXPECT_GT(mid.fill, entry.fill);
  EXPECT_GT(late.fill, mid.fill);
  EXPECT_GT(end.tip_z, 0.6);  // out of the bed
  EXPECT_GT(end.fill, 150);
  long max_fill = 0;
  for (const auto& s : samples) max_fill = std::max(max_fill, s.fill);
  EXPECT_GE(end.fill, 0.9 * max_fill);
  for (const auto& s : samples) {
    if (s.t > 4.5) {
      EXPECT_GE(s.fill, 0.9 * end.fill) << "t " << s.t;
    }
  }
  // Mass conserved: nothing left the domain.
  EXPECT_EQ(sim.removed_particles(), 0);
  EXPECT_EQ(sim.particles().size(), n0);
  EXPECT_NEAR(total_mass(sim.particles()), mass0, 1e-9 * mass0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("wall_seconds", std::to_string(seconds));
  std::printf("small dig: peak |F| %.0f N, mean draft %.0f N, final fill %ld particles %.1f kg, %.1f s\n",
              peak, drag_mean, end.fill, end.fill_mass, seconds);
}

}  // namespace
}  // namespace soil_dem
