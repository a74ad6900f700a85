// Every scene shipped in config/scenes/ parses, validates and builds into a simulation whose
// time step respects the critical step: a shipped example must never be broken.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

TEST(ShippedScenes, EveryExampleValidatesAndBuilds) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(SOIL_DEM_SOURCE_DIR) / "config" / "scenes";
  std::vector<fs::path> scenes;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".yaml") scenes.push_back(entry.path());
  ASSERT_GE(scenes.size(), 6u) << "expected the impact, incline, settle and dig examples in " << dir;
  for (const auto& path : scenes) {
    SCOPED_TRACE(path.string());
    scene::SceneConfig cfg;
    ASSERT_NO_THROW(cfg = scene::load_scene_file(path.string()));
    RunOptions opt;
    opt.threads = 1;
    try {
      const Simulation sim(cfg, opt);
      EXPECT_GT(sim.particles().size(), 0u);
      EXPECT_LE(sim.dt(), sim.time_step().critical);
      EXPECT_FALSE(sim.time_step().unstable);
      EXPECT_GT(cfg.simulation.duration, 0.0);
    } catch (const Error& e) {
      ADD_FAILURE() << e.what();
    }
  }
}

}  // namespace
}  // namespace soil_dem
