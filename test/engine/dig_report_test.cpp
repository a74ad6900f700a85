// The dig figures of the `run` summary (src/cli/dig_report.h): peak and mean draft force from
// synthetic per-step samples, and the energy per excavated volume.
#include <gtest/gtest.h>

#include <cmath>

#include "../../src/cli/dig_report.h"

namespace soil_dem::cli {
namespace {

TEST(DigReport, DraftIsTheHorizontalForceMagnitude) {
  DraftStats d;
  d.sample(Vec3(3, 4, 100), true, 0.1);  // the vertical part does not count
  EXPECT_DOUBLE_EQ(d.peak_N, 5);
  EXPECT_DOUBLE_EQ(d.mean_N(), 5);
  EXPECT_DOUBLE_EQ(d.peak_time_s, 0.1);
}

TEST(DigReport, MeanIsOverContactStepsOnly) {
  DraftStats d;
  EXPECT_DOUBLE_EQ(d.mean_N(), 0);  // never touched the soil
  d.sample(Vec3(0, 0, 0), false, 0.1);   // in the air
  d.sample(Vec3(-10, 0, 1), true, 0.2);  // in the soil, pushing backwards
  d.sample(Vec3(0, 20, -5), true, 0.3);
  d.sample(Vec3(30, 0, 0), true, 0.4);
  d.sample(Vec3(0.5, 0, 0), false, 0.5);  // a stale force without contacts: not in the mean
  EXPECT_EQ(d.steps, 5);
  EXPECT_EQ(d.contact_steps, 3);
  EXPECT_DOUBLE_EQ(d.mean_N(), 20);
  EXPECT_DOUBLE_EQ(d.peak_N, 30);
  EXPECT_DOUBLE_EQ(d.peak_time_s, 0.4);
}

TEST(DigReport, KeepsOneRecordPerTool) {
  DigReport r(2);
  r.sample(0, Vec3(1, 0, 0), 3, 0.1);
  r.sample(1, Vec3(0, 7, 0), 0, 0.1);
  EXPECT_EQ(r.tool_count(), 2u);
  EXPECT_DOUBLE_EQ(r.draft(0).mean_N(), 1);
  EXPECT_EQ(r.draft(1).contact_steps, 0);
  EXPECT_DOUBLE_EQ(r.draft(1).peak_N, 7);
  EXPECT_THROW(r.sample(2, Vec3::Zero(), 0, 0.1), std::out_of_range);
}

TEST(DigReport, EnergyPerVolume) {
  EXPECT_DOUBLE_EQ(energy_per_volume(1500, 0.03), 50000);
  EXPECT_TRUE(std::isnan(energy_per_volume(1500, 0)));
}

}  // namespace
}  // namespace soil_dem::cli
