// The critical time step of a built scene and the step chosen from it (simulation.time_step).
#pragma once

#include <vector>

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/geometry/wall.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/sim/reports.h"
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem {

// Used by the scene build and by `soil_dem check`. With clumps, a member's contacts see its
// body's effective mass at the contact point, lower than the body's mass
// (docs/particle-models.md): the estimate takes the lightest.
// tool_speed: m/s, the largest speed of a tool surface point over the run (it counts as a wall's).
TimeStepReport compute_time_step(const scene::SceneConfig& scene, const ParticleState& state,
                                 const PairTable& pairs, const std::vector<Wall>& walls,
                                 const ClumpState* clumps = nullptr, double tool_speed = 0.0);

}  // namespace soil_dem
