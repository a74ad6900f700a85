// Speed knobs that change the model, not only the numerics (issue 15, docs/speed-accuracy.md):
// stiffness softening and coarse graining, and the presets that set them together with the time
// step. The loader reads them into SimulationConfig (simulation.preset, .softening,
// .coarse_graining) and applies them once to the typed scene, so the engine never sees a knob:
// it runs an ordinary scene with softer contacts or larger grains.
#pragma once

#include <string>

namespace soil_dem::scene {

struct SceneConfig;

enum class Preset { none, accurate, balanced, interactive };

// What a preset sets. Explicit scene keys win over each of them.
struct PresetKnobs {
  double fraction_of_critical;  // -, the time step as a fraction of the critical step
  double softening;             // -, contact stiffness divided by this
  double coarse_graining;       // -, generated grain diameters multiplied by this
  long grain_budget;            // grains; 0: none (simulation.grain_budget)
  bool sleep;                   // sleeping grains with their defaults, in scenes with tools
  double skin_fraction;        // -, the neighbour skin over the smallest radius (speed only)
  // The preset's cost and gain as measured (where, when, with which command): printed by
  // `soil_dem check` and quoted in docs/speed-accuracy.md.
  const char* measured;
};

const PresetKnobs& preset_knobs(Preset preset);
const char* preset_name(Preset preset);

// Applies scene.simulation.softening and .coarse_graining to the materials, interactions,
// particle sources and deposition threshold. Softening s divides every contact stiffness (k_n,
// k_t, Luding's k2 and k_c, and Young's moduli for the E-based laws). Coarse graining f
// multiplies generated diameters by f and divides counts by f^3 (f^2 in plane strain), and
// multiplies linear stiffnesses by f, so that the stiffness number k_n / (p d) and hence the
// packing's response are those of the original (seed 000's scale invariance); the E-based laws
// are size-invariant already. Throws Error naming the key for what has no such scale law yet
// (bonds, cohesion, explicit spheres, saved beds). A grain budget is resolved into coarse graining
// first; a preset's is dropped, with scene.simulation.preset_note saying why, where the scene
// cannot be coarse-grained. A no-op when both knobs are 1.
void apply_model_reduction(SceneConfig& scene);

// The coarse graining that holds the scene's generated grains to `budget` (>= 1; 1 when they
// fit already), from the expected count of its sources (generate/particle_generation.h).
double coarse_graining_for_budget(const SceneConfig& scene, long budget);

// One line per knob in use, for `soil_dem check`; empty when the scene uses none.
std::string describe_model_reduction(const SceneConfig& scene);

}  // namespace soil_dem::scene
