// Progress of the long preparation phases (deposition, radius expansion, undercompaction and
// their settles) for a front end to show, and their cancellation (Ctrl-C while a bed is
// prepared): the engine calls a hook and knows nothing of terminals or ROS.
#pragma once

#include <functional>
#include <limits>
#include <string>

#include "soil_dem/core/types.h"

namespace soil_dem {

struct PhaseProgress {
  std::string phase;      // "deposition", "radius expansion", "undercompaction layer 2/5", "settle"
  double simulated = 0;   // s of simulated time in this phase so far
  double max_time = 0;    // s, the phase's limit on simulated time (0: none)
  // J: the mean kinetic energy per moving particle and the threshold below which the phase ends;
  // NaN for a phase (or a stage of it) that does not end on it.
  double kinetic_energy = std::numeric_limits<double>::quiet_NaN();
  double kinetic_threshold = std::numeric_limits<double>::quiet_NaN();
  long stage = 0;         // radius expansion: stages done; 0 otherwise
};

// Called at every check of a long phase (each deposition check_interval of simulated time, each
// radius expansion stage, ...). Returns false to cancel: the phase then throws Cancelled and the
// simulation is left mid-phase (only good for being destroyed).
using ProgressHook = std::function<bool(const PhaseProgress&)>;

// One line for a person: "deposition: t = 0.85/1.5 s (max_time), KE 0.0032 J/particle (ends below
// 0.0001), wall 12.3 s, ETA <= 9 s", with `phase_wall_seconds` the wall time the phase has taken;
// the ETA is a bound from max_time (the energy may end the phase earlier).
std::string format_progress(const PhaseProgress& p, double phase_wall_seconds);

class Cancelled : public Error {
 public:
  using Error::Error;
};

}  // namespace soil_dem
