// The angle of repose by a lifted tube (docs/lab-tests.md, "Angle of repose"): a vertical tube, a
// tessellated mesh tool standing on a rough floor, is filled with the scene's grains by its
// deposition, then lifted at a constant speed until its rim clears the fill; the grains flow out
// into a heap, which settles (kinetic energy criterion); the angle is fitted to the heap's free
// surface (labtest/repose_profile.h) in each azimuthal sector.
#pragma once

#include <functional>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/labtest/repose_profile.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest {

struct ReposeRun {
  unsigned long seed = 0;
  GrainStats grains;            // after the fill
  double floor = 0;             // m, z of the floor plane
  double fill_height = 0;       // m, top of the highest grain above the floor after the fill
  double fill_porosity = 0;     // -, of the column of that height in the tube
  double fill_time = 0;         // s, the deposition's
  double lift_distance = 0;     // m, fill height plus the clearance
  double lift_time = 0;         // s
  double settle_time = 0;       // s, from the end of the lift to the settled heap
  double kinetic_ratio = 0;     // -, mean translational kinetic energy per moving grain / (m g d) when settled
  // v / sqrt(p / rho_s) with p = rho_s (1 - n) g H at the column's base: the inertial number of
  // the grain layer sheared at the tube wall at the rate v / d.
  double inertial_number = 0;
  double froude = 0;            // -, v / sqrt(g R): lifting against the column's collapse
  long steps = 0;
  long removed = 0;             // grains that left the domain (rolled off the floor's end)
  ProfileSettings settings;
  HeapProfile profile;
};

// Fills the tube, calls on_filled (which may throw to refuse a dynamic lift) with the fill's
// figures, lifts, settles and fits. Throws Error naming the key concerned: a tube narrower than
// min_particles_across mean diameters, grains generated outside it, a fill above its rim, a heap
// that does not settle within settle_max_time or one too small to fit in half the sectors.
ReposeRun run_repose(Simulation& sim, const LabtestConfig& cfg,
                     const std::function<void(const ReposeRun&)>& on_filled = {});

}  // namespace soil_dem::labtest
