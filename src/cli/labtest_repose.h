// `soil_dem labtest repose SCENE.yaml`: the angle of repose's runs over the seeds and their report
// (docs/lab-tests.md); called by labtest_command once the scene is loaded.
#pragma once

#include <string>

#include "soil_dem/scene/scene_config.h"
#include "soil_dem/sim/reports.h"

namespace soil_dem::cli {

// Throws Error (bad input) and SimulationError (a guard stopped it) as labtest_command expects.
int labtest_repose(const scene::SceneConfig& cfg, const std::string& path, const std::string& out_dir,
                   RunOptions opt);

}  // namespace soil_dem::cli
