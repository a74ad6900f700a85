// A checkpoint of a run in progress (`outputs.checkpoint`, `soil_dem run --resume`): a bed file
// (io/bed_file.h: particles, contact history, clumps, bonds; so it also loads as `particles:
// {from_file: ...}`) with what else the run needs to go on bit for bit from where it was written.
// Root attribute checkpoint_format "soil_dem checkpoint 1", and:
//   /checkpoint/run      attributes time_s, steps, removed, removed_clumps, neighbor_builds,
//                        force_rebuild; ledger (J, names in ledger_names); per wall (wall_names
//                        order) wall_point, wall_normal, wall_velocity, wall_force,
//                        wall_displacement, wall_angular_velocity, wall_torque (W x 3; m, 1, m/s,
//                        N, m, rad/s, N m), wall_work (W, J), wall_rotation (W, rad), and the
//                        cylinders' breathing (0 for a plane): wall_radius (W, m),
//                        wall_radial_velocity (W, m/s), wall_radial_displacement (W, m),
//                        wall_radial_load (W, N)
//   /checkpoint/tools/K  attribute name; pose (4 x 4, world <- body, column-major), velocity,
//                        angular_velocity, force, torque (3; m/s, rad/s, N, N m), attributes work (J),
//                        displacement_bound (m), surface_elapsed (s); the contacts (particle,
//                        triangle, feature, sliding, point_body, point_world, force, overlap),
//                        contact_history, the surface loads (normal_impulse, tangential_impulse
//                        (N s), friction_work (J), time_at_limit (s)) and the candidates
//   /checkpoint/outputs  where each output file stood (bytes, rows, frames) and the schedule
//   /checkpoint/dig      per tool K, tool_K: the dig figures' running sums (names in tool_K_names)
//   /checkpoint/scene    attributes source, hash (FNV-1a 64 of the scene file's bytes), overrides
//                        (the --set list), threads
// The file is written beside its target and renamed over it, so a run killed while writing one
// still has the previous checkpoint.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "soil_dem/io/output_set.h"
#include "soil_dem/metrics/dig_metrics.h"
#include "soil_dem/sim/run_record.h"

namespace soil_dem {
class Simulation;
}

namespace soil_dem::io {

// What a resume checks against: the same scene file with the same overrides (a changed scene
// would continue a run that never was); the thread count, which bit-identity needs.
struct CheckpointOrigin {
  std::string scene_source;
  std::uint64_t scene_hash = 0;
  std::vector<std::string> overrides;
  int threads = 0;
};

struct Checkpoint {
  CheckpointOrigin origin;
  double dt = 0;  // s
  RunRecord run;
  OutputSet::ResumePoint outputs;
  std::vector<std::vector<std::pair<std::string, double>>> dig;  // per tool, DigMetrics::running_sums()
};

// Writes `sim`'s bed and run record with the outputs' and dig figures' state; throws
// soil_dem::Error naming the file on failure.
void write_checkpoint(const std::string& path, const Simulation& sim, const CheckpointOrigin& origin,
                      const OutputSet::ResumePoint& outputs, const std::vector<metrics::DigMetrics>& dig);

// Reads what write_checkpoint() added to the bed (the bed itself loads through the scene's
// bed_file); throws soil_dem::Error naming the file and what is missing.
Checkpoint read_checkpoint(const std::string& path);

// FNV-1a 64 of a file's bytes; throws soil_dem::Error when it cannot be read.
std::uint64_t file_hash(const std::string& path);

}  // namespace soil_dem::io
