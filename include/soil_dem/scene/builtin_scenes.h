// Scenes built in code: the standard "settle" benchmark (the same as the shared peer benchmark,
// which is not part of this repository) and helpers for tests. The YAML files in config/scenes/ describe the same scenes for users.
#pragma once

#include "soil_dem/scene/scene_config.h"

namespace soil_dem::scene {

struct SettleSpec {
  long particles = 10000;  // rounded to a whole lattice of 25 layers
  double radius = 0.005;   // m
  double dt = 8.8e-5;      // s
  unsigned long seed = 12345;
};

// N monodisperse spheres (rho 2600 kg/m^3, Hertz-Mindlin E 1e7 Pa, nu 0.3, mu 0.5, e 0.5) on a
// jittered cubic lattice (spacing 2.2 R, jitter 0.05 R, 25 layers) in a box with a floor and four
// side walls, under gravity.
SceneConfig settle_scene(const SettleSpec& spec);

}  // namespace soil_dem::scene
