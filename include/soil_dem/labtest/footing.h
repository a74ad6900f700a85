// The shallow strip footing (docs/lab-tests.md, "Shallow strip footing"; seed 001): a rigid
// footing of width B, a box mesh tool across the bed, is set on the surface of a prepared bed in a
// bin and pushed down at a constant speed; its reaction gives the load-settlement curve
// q(s) and the grains' displacements the failure mechanism.
#pragma once

#include <functional>
#include <limits>
#include <vector>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest {

// One row: means over the steps since the previous row (row 0: the step before the footing's first
// contact with a grain, no load).
struct FootingRow {
  double settlement = 0;           // m, s: the base below its height at the first contact
  double relative_settlement = 0;  // -, s / B
  double force = 0;                // N, vertical load of the grains on the footing (up positive)
  double horizontal_force = 0;     // N, x component (zero for a symmetric mechanism)
  double pressure = 0;             // Pa, q = force / (B t)
  double normalised = 0;           // -, q / (gamma B)
  double time = 0;                 // s since the loading began
};

// Mean displacement of the grains since the loading began, binned on a regular x-z grid by each
// grain's position when the loading began (3-D: over the whole strip length).
struct DisplacementField {
  double x0 = 0, z0 = 0, cell = 0;  // m: the grid's lower corner and cell size
  int nx = 0, nz = 0;
  std::vector<double> ux, uz;       // m, nz x nx (z major); 0 where no grain started
  std::vector<int> count;           // grains per cell
};

// The prepared bed as the footing finds it.
struct FootingBed {
  GrainStats grains;
  double thickness = 0;     // m, t: plane strain the mean grain diameter, 3-D the bin box's y extent
  double unit_weight = 0;   // N/m^3, gamma = g M / (A t) of the grains in the measuring window
  double porosity = 0;      // -, in the window (plane strain: area porosity)
  double x_min = 0, x_max = 0, floor = 0;  // m, the bin's inner faces
  double y_mid = 0;         // m, middle of the bin's y extent (the strip's axis; plane strain 0)
  double surface = 0;       // m, mean height of the bed's top across the bin
  double contact_level = 0; // m, where the base or a corner touches the highest grain under it
  // labtest.strike_off: the level the bed was struck off at (m; NaN: not struck off), the grains
  // removed above it, and the settling after it.
  double strike_level = std::numeric_limits<double>::quiet_NaN();
  long struck_off = 0;
  double strike_settle_time = 0;  // s
};

struct FootingRun {
  FootingBed bed;
  double width = 0;            // m, B
  double speed = 0;            // m/s
  double centre = 0;           // m, x of the footing's axis
  double base_level = 0;       // m, z of the base at s = 0: the step before the first contact
  double approach = 0;         // m, travel from the highest grain's top to the first contact
  double inertial_number = 0;  // -, (v / B) d sqrt(rho_s / (gamma B)): gamma B the overburden at depth B
  double froude = 0;           // -, v / sqrt(g B)
  long steps = 0;
  std::vector<FootingRow> rows;
  std::vector<DisplacementField> fields;  // per row: from row 0 to it
};

// The check before a run, when the bed is not yet prepared: the inertial number above for the
// loosest random packing the bed can have (porosity 0.45; plane strain 0.25), which bounds the
// one of the prepared bed from above, and the Froude number.
struct FootingRate {
  double inertial_number = 0;
  double froude = 0;
};
FootingRate footing_rate(const Simulation& sim, const LabtestConfig& cfg);

// Loads the prepared bed of `sim` (generate/bed_preparation.h) to labtest.max_settlement. Throws
// Error naming the key concerned when the bin's faces are missing, the bed is shallower than B
// under the footing or holds no grain under it.
FootingRun run_footing(Simulation& sim, const LabtestConfig& cfg,
                       const std::function<void(const FootingRow&)>& on_row = {});

}  // namespace soil_dem::labtest
