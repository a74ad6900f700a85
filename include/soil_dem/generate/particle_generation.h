// Builds the initial particles of a scene: explicit lists, lattices and random insertion with a
// grading. Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <vector>

#include "soil_dem/core/rng.h"
#include "soil_dem/generate/clump_template.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem {

// Appends every particle source of the scene to `state`, in file order; ids continue from the
// current size. Throws Error (naming the source) when a random insertion cannot place its spheres.
// Clump sources add their member spheres to `state` (flag kClumpMember) and their bodies to
// `clumps` (required when the scene has clump sources).
void generate_particles(const scene::SceneConfig& scene, ParticleState& state, ClumpState* clumps = nullptr);

// How many spheres generate_particles would make (clumps count their member spheres): exact
// for explicit lists, lattices and counted sources, an estimate for a solid fraction (its
// volume over the grading's mean grain volume). For choosing a coarse graining before generating.
double expected_particle_count(const scene::SceneConfig& scene);

// The spheres of a clump source's template (built-in or given), scaled by its `scale`.
std::vector<ClumpSphere> clump_source_spheres(const scene::ClumpParticles& source);

// Diameters sampled from a grading (m). A sieve curve is by mass: size classes are drawn with
// probability proportional to mass fraction / mean particle volume of the class, then a diameter
// uniformly within the class.
double sample_diameter(const scene::Grading& grading, Rng& rng);

// Mass-weighted percent passing of a set of diameters at diameter d (for tests and reports).
double percent_passing(const std::vector<double>& diameters, double d);

}  // namespace soil_dem
