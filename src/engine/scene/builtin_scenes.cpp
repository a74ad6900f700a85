#include "soil_dem/scene/builtin_scenes.h"

#include <cmath>

namespace soil_dem::scene {

SceneConfig settle_scene(const SettleSpec& spec) {
  SceneConfig s;
  s.source = "<built-in settle>";
  s.name = "settle";
  s.materials.push_back({"glass", 2600.0, 1e7, 0.3});
  InteractionConfig ic;
  ic.material_a = ic.material_b = "glass";
  ic.normal = NormalLaw::hertz;
  ic.restitution = 0.5;
  ic.friction = 0.5;
  s.interactions.push_back(ic);

  const int layers = 25;
  const long per_layer = std::max(1L, (spec.particles + layers - 1) / layers);
  const int nx = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(per_layer)))));
  const int ny = static_cast<int>((per_layer + nx - 1) / nx);
  const double spacing = 2.2 * spec.radius;
  LatticeParticles lat;
  lat.material = "glass";
  lat.radius = spec.radius;
  lat.spacing = spacing;
  lat.jitter = 0.05 * spec.radius;
  lat.counts = std::array<int, 3>{nx, ny, layers};
  lat.region.min = {0, 0, 0};
  lat.region.max = {nx * spacing, ny * spacing, layers * spacing};
  s.particles.push_back(lat);

  const double lx = nx * spacing, ly = ny * spacing, lz = (layers + 1) * spacing;
  WallConfig box;
  box.name = "box";
  box.material = "glass";
  box.geometry = BoxWall{{0, 0, 0}, {lx, ly, lz}, {BoxFace::xmin, BoxFace::xmax, BoxFace::ymin,
                                                   BoxFace::ymax, BoxFace::zmin}};
  s.walls.push_back(box);
  s.domain.min = {-spacing, -spacing, -spacing};
  s.domain.max = {lx + spacing, ly + spacing, 2.0 * lz};
  s.simulation.gravity = {0, 0, -9.81};
  s.simulation.time_step.dt = spec.dt;
  s.simulation.duration = 0.44;  // 5000 steps: settle 4000 + window 1000
  s.simulation.seed = spec.seed;
  return s;
}

}  // namespace soil_dem::scene
