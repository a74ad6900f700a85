// The state of a run: everything a step changes. Particles and clumps, the walls' and tools'
// runtime, the neighbour list with its contact history, the bonds, the clock, and one energy
// ledger. Copyable: a state can be saved, restored or branched on the same model.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "soil_dem/contact/bonds.h"
#include "soil_dem/geometry/wall.h"
#include "soil_dem/neighbor/neighbor_list.h"
#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"
#include "soil_dem/tool/fill.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem {

// The energy books since the counters were last reset (construction, the first tool, the end of
// a deposition), in J. The guards read them too.
struct EnergyLedger {
  double contact_damping = 0;     // contact dashpots
  double global_damping = 0;      // Cundall damping
  double friction = 0;            // booked by the contacts (ContactOutput::friction_work)
  double contact_work = 0;        // work of contact forces on the moving particles
  double wall_work = 0;           // walls, tools and moving fixed spheres on the particles
  double fracture_reference = 0;  // bonds' released_energy when counting began
  // Blow-up guard: the mechanical energy at the last check and the wall work then, the kinetic
  // energy after the last step, and what the listed capillary bridges can release.
  double guard_energy = 0;
  double guard_wall_work = 0;
  double last_kinetic = 0;
  double cohesion_budget = 0;
  // Slow-growth guard: the total energy and the wall work when counting began.
  double growth_energy = 0;
  double growth_work = 0;
  double sleep = 0;  // J: kinetic energy of the grains put to sleep (simulation.sleep), taken out
};

// Sleeping grains (scene SleepConfig): sized to the particles while sleeping is enabled, empty
// otherwise. A grain's state is its kAsleep flag; these are its timers and wake marks.
struct SleepState {
  std::vector<float> rest;          // s each grain has been at rest (awake grains)
  std::vector<std::uint8_t> wake;   // 1: a fast grain touched this sleeper in the last pair pass
  std::vector<std::uint8_t> wall_moving;  // scratch: [wall] moves, turns or breathes this step
  std::vector<Vec3> balance_ref;    // N, a sleeper's net force at its first balance check (NaN: none)
  long asleep = 0;                  // grains asleep now
  long sleeps = 0, wakes = 0;       // since the start
  double asleep_steps = 0;          // sum over steps of the grains asleep (mean fraction)
  long steps = 0;                   // steps with sleeping active
};

struct SimulationState {
  ParticleState particles;
  ClumpState clumps;
  std::vector<Wall> walls;
  std::vector<WallController> wall_controllers;  // empty function: the wall's own motion
  std::vector<RadiusController> radius_controllers;  // empty function: the radius stays
  std::vector<ToolBody> tools;
  std::vector<ToolDriver> tool_drivers;
  std::vector<std::optional<tool::CavityTest>> tool_cavities;
  NeighborList neighbors;
  BondSet bonds;
  EnergyLedger ledger;
  SleepState sleep;
  double time = 0;  // s
  long steps = 0;
  long removed = 0;         // particles that left the domain
  long removed_clumps = 0;  // clumps that left (whole)
  bool force_rebuild = true;  // the next step rebuilds the neighbour list
};

}  // namespace soil_dem
