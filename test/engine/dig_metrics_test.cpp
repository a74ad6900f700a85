// The dig figures (include/soil_dem/metrics/dig_metrics.h) from synthetic per-step samples: the
// draft force is the horizontal magnitude; the per-step peak, the peak of interval means and the
// time-weighted mean in the soil are distinct, each against a hand-computed value; energy per
// volume; the names the files carry.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "soil_dem/metrics/dig_metrics.h"

namespace soil_dem::metrics {
namespace {

TEST(DigMetrics, DraftIsTheHorizontalForceMagnitude) {
  DigMetrics m(0.01);
  m.sample(0.001, 0.001, Vec3(3, 4, 100), true);  // the vertical part does not count
  const DigFigures f = m.figures(0, {});
  EXPECT_DOUBLE_EQ(f.draft_peak_step_N, 5);
  EXPECT_DOUBLE_EQ(f.draft_mean_in_soil_N, 5);
  EXPECT_DOUBLE_EQ(f.draft_peak_step_time_s, 0.001);
  EXPECT_DOUBLE_EQ(f.vertical_peak_step_N, 100);
}

TEST(DigMetrics, MeanIsTimeWeightedOverContactStepsOnly) {
  DigMetrics m(1.0);
  EXPECT_DOUBLE_EQ(m.figures(0, {}).draft_mean_in_soil_N, 0);  // never touched the soil
  m.sample(0.1, 0.1, Vec3(0, 0, 0), false);     // in the air
  m.sample(0.2, 0.1, Vec3(-10, 0, 1), true);    // in the soil, pushing backwards
  m.sample(0.4, 0.2, Vec3(0, 20, -5), true);    // a longer step weighs more
  m.sample(0.5, 0.1, Vec3(0.5, 0, 0), false);   // a stale force without contacts: not in the mean
  const DigFigures f = m.figures(0, {});
  EXPECT_NEAR(f.time_in_soil_s, 0.3, 1e-15);
  EXPECT_NEAR(f.draft_mean_in_soil_N, (10 * 0.1 + 20 * 0.2) / 0.3, 1e-12);
  EXPECT_NEAR(f.simulated_s, 0.5, 1e-15);
}

TEST(DigMetrics, PeakOfIntervalMeansIsNotThePerStepPeak) {
  // 1 ms steps: a single-step spike of 1000 N in a 10 ms interval of 100 N.
  DigMetrics m(0.01);
  for (int k = 1; k <= 40; ++k) {
    const double fx = k == 15 ? 1000.0 : 100.0 + (k > 20 && k <= 30 ? 50.0 : 0.0);
    m.sample(0.001 * k, 0.001, Vec3(fx, 0, 0), true);
  }
  const DigFigures f = m.figures(0, {});
  EXPECT_DOUBLE_EQ(f.draft_peak_step_N, 1000);
  EXPECT_NEAR(f.draft_peak_step_time_s, 0.015, 1e-15);
  // Interval [0.01, 0.02): nine steps of 100 N and the spike: mean 190 N; [0.02, 0.03): 150 N.
  EXPECT_NEAR(f.draft_peak_interval_N, 190, 1e-9);
  EXPECT_NEAR(f.draft_peak_interval_time_s, 0.015, 1e-12);
  EXPECT_DOUBLE_EQ(f.draft_interval_s, 0.01);
}

TEST(DigMetrics, AShortLastIntervalDoesNotSetThePeak) {
  DigMetrics m(0.01);
  for (int k = 1; k <= 10; ++k) m.sample(0.001 * k, 0.001, Vec3(10, 0, 0), true);
  m.sample(0.011, 0.001, Vec3(500, 0, 0), true);  // one step into the next interval
  EXPECT_NEAR(m.figures(0, {}).draft_peak_interval_N, 10, 1e-12);
  for (int k = 12; k <= 16; ++k) m.sample(0.001 * k, 0.001, Vec3(500, 0, 0), true);
  EXPECT_NEAR(m.figures(0, {}).draft_peak_interval_N, 500, 1e-9);  // half an interval: it counts
}

TEST(DigMetrics, ResetStartsAFreshRun) {
  DigMetrics m(0.01);
  m.sample(0.001, 0.001, Vec3(50, 0, 0), true);
  m.reset();
  m.sample(5.001, 0.001, Vec3(7, 0, 0), true);
  const DigFigures f = m.figures(0, {});
  EXPECT_DOUBLE_EQ(f.draft_peak_step_N, 7);
  EXPECT_NEAR(f.simulated_s, 0.001, 1e-12);
}

TEST(DigMetrics, EnergyPerVolumeAndFill) {
  EXPECT_DOUBLE_EQ(energy_per_volume(1000, 0.5), 2000);
  EXPECT_TRUE(std::isnan(energy_per_volume(1000, 0)));
  tool::FillResult fill;
  fill.count = 12;
  fill.mass = 30;
  fill.solid_volume = 0.01;
  fill.bulk_volume = 0.02;
  const DigFigures f = DigMetrics().figures(500, fill);
  EXPECT_DOUBLE_EQ(f.energy_per_solid_volume_J_m3, 5e4);
  EXPECT_DOUBLE_EQ(f.energy_per_bulk_volume_J_m3, 2.5e4);
  EXPECT_EQ(f.fill_count, 12);
  EXPECT_DOUBLE_EQ(f.work_J, 500);
}

TEST(DigMetrics, NamesCarryTheirUnitsAndAreUnique) {
  std::set<std::string> names;
  for (const auto& [name, value] : DigFigures{}.named()) {
    EXPECT_TRUE(names.insert(name).second) << name;
    const bool unit = name.size() > 2 && (name.substr(name.size() - 2) == "_N" || name.substr(name.size() - 2) == "_s" ||
                                          name.find("_J") != std::string::npos || name.find("_kg") != std::string::npos ||
                                          name.find("_m3") != std::string::npos || name.find("ratio") != std::string::npos ||
                                          name == "fill_count");
    EXPECT_TRUE(unit) << name << " names no unit";
  }
  EXPECT_EQ(names.size(), 18u);
}

}  // namespace
}  // namespace soil_dem::metrics
