// What a run reports and how it is asked to run: the time step report, the energy books, contact
// statistics, and the run options. Plain data, shared by the model, the step and the facade.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "soil_dem/core/progress.h"
#include "soil_dem/core/types.h"

namespace soil_dem {

// A run stopped by a guard (NaN, energy blow-up, runaway overlap). The message names the step,
// the particle and the contact; the state is left as it was when the guard fired.
class SimulationError : public Error {
 public:
  using Error::Error;
};

struct TimeStepReport {
  double rayleigh = std::numeric_limits<double>::infinity();   // s, pi R sqrt(rho/G)/(0.1631 nu + 0.8766)
  std::string rayleigh_source;                                  // "material 'x', radius r"
  double stability = std::numeric_limits<double>::infinity();  // s, 2/omega_max of the stiffest contact
  std::string stability_source;
  double contact_time = std::numeric_limits<double>::infinity();  // s, shortest contact duration
  double velocity_scale = 0;  // m/s, used for the Hertz estimates
  double critical = 0;        // s, min(rayleigh, stability)
  std::string critical_source;
  double dt = 0;              // s, chosen
  bool unstable = false;      // dt > critical (only with allow_unstable)
};

struct EnergyReport {
  double kinetic_translational = 0;  // J
  double kinetic_rotational = 0;     // J
  double gravitational = 0;          // J, above the domain's lowest corner along gravity
  double elastic = 0;                // J stored in contact springs
  // Dissipation terms are counted only with RunOptions::track_dissipation (else 0).
  double damping_dissipation = 0;    // J, cumulative (dashpots and global damping)
  double friction_dissipation = 0;   // J, cumulative (Coulomb and rolling slip; see energies())
  double wall_work = 0;              // J, cumulative work of moving walls (and of moving fixed
                                     // spheres) on the particles
  double fracture_energy = 0;        // J, cumulative: elastic energy held by bonds when they broke
  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double total() const { return kinetic() + gravitational + elastic; }
  // Constant in time when the bookkeeping closes.
  double balance() const {
    return total() + damping_dissipation + friction_dissipation + fracture_energy - wall_work;
  }
};

struct ContactStats {
  long contacts = 0;        // particle-particle pairs in contact
  long wall_contacts = 0;
  double coordination = 0;  // 2 contacts / moving particles
  double max_overlap_ratio = 0;  // max delta / R*
};

struct ContactRecord {
  std::int64_t id_i = 0;
  std::int64_t id_j = 0;   // particle id, or -1 - wall index for a wall contact
  Vec3 point = Vec3::Zero();  // m
  Vec3 force_i = Vec3::Zero();  // N on i
  double overlap = 0;      // m
};

struct RunOptions {
  bool track_dissipation = true;  // per-contact energy terms each step (small cost)
  int threads = 0;                // 0 = scene value, then OpenMP default
  // Scale of the work per thread below which a loop runs on fewer threads than `threads`
  // (core/parallel.h, team_for): 1 is the engine's choice; 0 puts every parallel loop on all
  // threads whatever its size (the tests of the parallel paths on small scenes).
  double parallel_grain = 1.0;
  // m/s, a bound on the speed of any point of the tools that add_tool() will add with live
  // drivers (the node's bucket follows commands not known at construction): it enters the
  // critical step as a moving wall's speed does. 0: none known.
  double tool_speed_bound = 0;
  // A checkpoint resume: the bed's time step is kept whatever the scene says (below its critical
  // step), so the run continues bit for bit. Otherwise a bed keeps its step only when the scene
  // chose none (TimeStepConfig::chosen).
  bool continue_bed_time_step = false;
  // Called at the checks of the long preparation phases (deposit(), generate/bed_preparation.h);
  // returning false cancels the phase (core/progress.h). Empty: no reports.
  ProgressHook progress;
};

}  // namespace soil_dem
