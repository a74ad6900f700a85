// What a run holds besides its bed (io/bed_file.h: particles, contact history, clumps, bonds) to
// go on bit for bit from a checkpoint (io/checkpoint.h): the clock, the energy ledger, the walls'
// and the tools' runtime with the tools' contacts and candidates.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/sim/simulation_state.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem {

struct WallRecord {
  std::string name;
  Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ();  // m, 1
  Vec3 velocity = Vec3::Zero();                       // m/s
  Vec3 force = Vec3::Zero();                          // N
  Vec3 displacement = Vec3::Zero();                   // m, since the last neighbour build
  double work = 0;                                    // J
  Vec3 angular_velocity = Vec3::Zero();               // rad/s
  double rotation = 0;                                // rad
  Vec3 torque = Vec3::Zero();                         // N m
  double radius = 0;                                  // m, cylinder only
  double radial_velocity = 0;                         // m/s
  double radial_displacement = 0;                     // m, since the last neighbour build
  double radial_load = 0;                             // N
};

struct ToolRecord {
  std::string name;
  ToolState state;
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();  // N, N m
  double work = 0;                                   // J
  std::vector<ToolContact> contacts;
  std::vector<double> contact_history;
  SurfaceLoad surface_load;
  double displacement_bound = 0;  // m
  std::vector<ParticleIndex> candidates;
  std::vector<std::uint32_t> candidate_triangle_start, candidate_triangles;
};

// Sleeping grains (simulation.sleep): a bed saves every grain awake, so the record keeps who
// sleeps and every grain's rest timer.
struct SleepRecord {
  std::vector<ParticleIndex> asleep;
  std::vector<float> rest;  // s, per particle; empty when sleeping never ran
  std::vector<Vec3> balance_ref;  // N, per particle (NaN where none)
  long sleeps = 0, wakes = 0, steps = 0;
  double asleep_steps = 0;
};

struct RunRecord {
  double time = 0;  // s
  long steps = 0;
  long removed = 0, removed_clumps = 0;
  long neighbor_builds = 0;
  bool force_rebuild = false;
  EnergyLedger ledger;
  std::vector<WallRecord> walls;
  std::vector<ToolRecord> tools;
  SleepRecord sleep;
};

}  // namespace soil_dem
