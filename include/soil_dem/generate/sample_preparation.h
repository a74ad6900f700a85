// Sample preparation to a target porosity (radius expansion) and the porosity measurement used to
// report it. docs/particle-models.md describes the method, its reachable range and its numbers.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem {

class Simulation;

// Number statistics of a set of diameters (weights = how many particles each entry stands for).
struct GradingStats {
  double mean_diameter = 0;  // m
  double delta = 0;          // -, polydispersity: standard deviation / mean
  double skewness = 0;       // -, third standardised moment
  double count = 0;
};
GradingStats grading_stats(const std::vector<std::pair<double, double>>& diameter_weight);

// Diameters (with weights) the scene's particle sources produce; random sources are sampled.
std::vector<std::pair<double, double>> scene_diameters(const scene::SceneConfig& scene);

// Porosities a prepared sample of this grading can hold. 3-D: from random close packing,
// phi_rcp = 0.634 + 0.0658 delta + 0.0857 S delta^2 (Desmond & Weeks, PRE 90, 022204, 2014), up
// to the random loose packing limit phi_rlp = 0.555 (Onoda & Liniger, PRL 64, 2727, 1990).
// 2-D (disks): 0.14 (frictionless random close packing of polydisperse disks, phi ~0.84-0.86,
// O'Hern et al. 2003) to 0.25 (frictional jamming, phi ~0.75-0.77, Shundyak et al. 2007).
struct PorosityBounds {
  double min = 0, max = 1;
  std::string reason_min, reason_max;
};
PorosityBounds reachable_porosity(const GradingStats& g, bool plane_strain);

// 1 - solid volume (2-D: area) of the active particles inside [lo, hi] over the box volume (area);
// grains cut by the box count with the part inside it. Keep the box a few diameters away from
// walls and free surfaces, where the packing thins out.
// `solid_share` (optional, per particle): the factor each sphere's volume counts with; clump
// members overlap, so they count with their body's union volume over the sum of its members'
// volumes (clump_solid_shares), which is exact for a clump inside the box.
double porosity_in_box(const ParticleState& p, const Vec3& lo, const Vec3& hi, bool plane_strain,
                       const std::vector<double>* solid_share = nullptr);

// 1 for free spheres; for clump members the body's solid over the sum of its members': in 3-D
// V_union (mass over density) / sum of sphere volumes, in plane strain the area of the union of
// the member disks (union_area_xz) / sum of disk areas. Unchanged by a uniform scaling.
std::vector<double> clump_solid_shares(const Simulation& sim);

// The default measurement box: the bounding box of the active centres shrunk by two largest
// diameters on every side (x and z only in plane strain).
std::pair<Vec3, Vec3> default_measurement_box(const ParticleState& p, bool plane_strain);

struct PreparationReport {
  double initial_porosity = 0;   // -, before the expansion
  double expanded_porosity = 0;  // -, at the end of the expansion (no gravity, friction lowered)
  double final_porosity = 0;     // -, after restoring friction and gravity and settling
  double radius_scale = 1;       // -, product of all radius changes
  long stages = 0;
  double expansion_time = 0;     // s, simulated
  double settle_time = 0;        // s, simulated
  Vec3 region_min = Vec3::Zero(), region_max = Vec3::Zero();  // m
};

// Runs the radius expansion of `cfg` on the simulation, then restores the scene's friction,
// gravity and damping and settles with `settle` (a DepositionConfig; its friction, if set, is
// used while settling). Clumps grow as bodies: member offsets and radii by s, mass by s^3,
// inertia by s^5, at constant spin. Throws soil_dem::Error when the settled porosity misses the
// target by more than cfg.tolerance.
PreparationReport prepare_sample(Simulation& sim, const scene::RadiusExpansionConfig& cfg,
                                 const scene::DepositionConfig& settle);

// Undercompaction in layers (scene::UndercompactionConfig; docs/particle-models.md).
struct UndercompactionLayer {
  long particles = 0;
  double target_top = 0;       // m, height of the piston stroke: the layers so far at the target
  double loose_top = 0;        // m, top of the layer's grains when the piston starts
  double compression_time = 0; // s, simulated, piston moving down
  double hold_time = 0;        // s, simulated, piston at the stroke until the layer is at rest
  double decompression_time = 0;  // s, simulated, piston rising until it is free
  double placed_porosity = 0;  // -, in the layer's band [previous target_top, target_top] when free
  double final_porosity = 0;   // -, in the same band after the final settle
  double band_min = 0, band_max = 0;  // m, heights of the band (clipped to the measurement box)
};
struct UndercompactionReport {
  std::vector<UndercompactionLayer> layers;
  double final_porosity = 0;   // -, in the default measurement box after the settle
  // -, after the settle, from wall to wall and from the floor to the top of the measurement box:
  // like the strokes' porosity it includes the looser grains along the walls (not the surface).
  double bulk_porosity = 0;
  double layer_spread = 0;     // -, max - min of the layers' final porosities
  double settle_time = 0;      // s, simulated
  double preparation_time = 0; // s, simulated, all layers
  Vec3 region_min = Vec3::Zero(), region_max = Vec3::Zero();  // m
};

// Builds the sample in cfg.layers layers: the moving spheres, sorted by height, are split into
// layers of equal solid volume; layer k is dropped onto the previous ones (its lowest grain just
// above their top) and the piston wall compresses it at piston_speed to the height
// floor + (solid volume of layers 1..k) / ((1 - n) A) (A: the side walls' cross-section, in plane
// strain their width), holds there until the layer is at rest (the kinetic energy criterion of
// `settle`), then rises at decompression_speed until it carries no load. Gravity,
// friction and damping are the scene's. After the last layer the piston returns to its scene
// position and the sample settles with `settle`. The box (a floor facing +z, side walls facing
// +-x, and +-y in 3-D) and the piston come from the scene's walls. Throws soil_dem::Error for
// clumps, gravity not along -z, missing walls, or layers that do not fit below the piston.
UndercompactionReport prepare_undercompaction(Simulation& sim, const scene::UndercompactionConfig& cfg,
                                              const scene::DepositionConfig& settle);

}  // namespace soil_dem
