// `soil_dem labtest torsional_shear SCENE.yaml`: the dynamic torsional shear test's run and
// report (docs/lab-tests.md); called by labtest_command once the scene is loaded.
#pragma once

#include <string>

#include "soil_dem/scene/scene_config.h"
#include "soil_dem/sim/reports.h"

namespace soil_dem::cli {

// Throws Error (bad input) and SimulationError (a guard stopped it) as labtest_command expects.
int labtest_torsional(const scene::SceneConfig& cfg, const std::string& path, const std::string& out_dir,
                      const RunOptions& opt);

}  // namespace soil_dem::cli
