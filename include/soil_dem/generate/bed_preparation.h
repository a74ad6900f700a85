// The preparation a scene asks for, in one place for every driver (the CLI, the live dig session
// behind the ROS node): undercompaction or radius expansion (each ending in a settle), else a
// gravity deposition, else nothing.
#pragma once

#include <string>

#include "soil_dem/scene/scene_config.h"

namespace soil_dem {

class Simulation;

struct BedPreparationResult {
  std::string method;      // "undercompaction", "radius expansion", "deposition" or "" (none)
  double simulated_time = 0;  // s, all phases
  std::string summary;     // what was measured (porosities, layers), lines ending in '\n'
};

BedPreparationResult prepare_bed(Simulation& sim, const scene::SceneConfig& scene);

}  // namespace soil_dem
