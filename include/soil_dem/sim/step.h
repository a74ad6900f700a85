// One step of a run, as a function of the model (through a phase) and the state. In this order
// and only here:
//   first half kick + drift -> wall and tool motion -> neighbour list (only when the skin is
//   used up) -> contact forces (particle-particle, walls, tools, bonds) -> second half kick
//   -> guards.
// The workspace holds what a step needs besides the state (per-thread force buffers and
// accumulators, body caches): made once per model and state size, never part of the state.
#pragma once

#include <memory>

#include "soil_dem/sim/phase.h"
#include "soil_dem/sim/reports.h"
#include "soil_dem/sim/scene_model.h"
#include "soil_dem/sim/simulation_state.h"

namespace soil_dem {

struct StepWorkspace;  // src/engine/sim/step_workspace.h

struct StepWorkspaceDeleter {
  void operator()(StepWorkspace* w) const;
};
using StepWorkspacePtr = std::unique_ptr<StepWorkspace, StepWorkspaceDeleter>;
StepWorkspacePtr make_step_workspace(const SceneModel& model, const SimulationState& state);

// Advances the state by model.dt(). Throws SimulationError when a guard fires (non-finite state,
// energy blow-up); the state is then as it was when the guard fired.
void advance(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws);

// Forces and torques of the current state without advancing time or any contact history (after
// construction, edits, a new tool). Neighbours are rebuilt first.
void evaluate_forces(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws);

// Restarts the energy books and the blow-up guard from the current state.
void reset_ledger(const SceneModel& model, const Phase& phase, SimulationState& state);
// Restarts the blow-up guard alone (the books keep counting).
void restart_guard(const SceneModel& model, const Phase& phase, SimulationState& state);

// Diagnostics of a state (src/engine/sim/diagnostics.cpp).
EnergyReport energies(const SceneModel& model, const Phase& phase, const SimulationState& state);
ContactStats contact_stats(const SimulationState& state);
std::vector<ContactRecord> contact_records(const SceneModel& model, const Phase& phase,
                                           const SimulationState& state);
std::size_t memory_bytes(const SimulationState& state, const StepWorkspace& ws);

}  // namespace soil_dem
