// What a step needs besides the model and the state: per-thread force and torque buffers and
// accumulators, per-thread wall sums, and the clump body caches. Internal to src/engine/sim.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "soil_dem/core/types.h"
#include "soil_dem/sim/step.h"
#include "step_kernels.h"

namespace soil_dem {

struct StepWorkspace {
  std::vector<std::vector<Vec3>> force_buffers;   // [thread][particle], thread >= 1
  std::vector<std::vector<Vec3>> torque_buffers;
  std::vector<detail::ThreadAccumulator> accumulators;
  std::vector<std::vector<Vec3>> wall_forces;     // [thread][wall]
  std::vector<std::vector<double>> wall_works;    // [thread][wall]
  std::vector<std::vector<Vec3>> wall_torques;    // [thread][wall]
  std::vector<std::vector<double>> wall_radial_loads;  // [thread][wall], N
  std::vector<std::int32_t> clump_of;             // body of each particle, -1 for free spheres
  std::vector<Eigen::Matrix3d> body_inv_inertia;  // world frame, per body, this evaluation
  std::vector<detail::ToolShare> tool_shares;     // tool pass ranges, kept for their capacity
};

namespace detail {
// The body of each particle (-1 for free spheres).
void index_bodies(const ClumpState& c, std::size_t particles, std::vector<std::int32_t>& body);
// Makes ws.clump_of current for the state (no-op when it is).
const std::vector<std::int32_t>& bodies_of(const SimulationState& state, StepWorkspace& ws);
void rebuild_neighbors(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws);
void compute_forces(const SceneModel& model, const Phase& phase, SimulationState& state, StepWorkspace& ws,
                    double history_dt);
// Stored elastic energy of the contacts and bonds, J.
struct StoredEnergies {
  double normal = 0, tangential = 0, bond = 0;
};
StoredEnergies stored_energy(const SceneModel& model, const Phase& phase, const SimulationState& state);
}  // namespace detail

}  // namespace soil_dem
