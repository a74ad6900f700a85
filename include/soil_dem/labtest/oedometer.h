// Confined (oedometric) compression (docs/lab-tests.md, seed 003): the sample in a cylinder
// closed by a fixed bottom plane and a top plate. The plate first seats the sample at a small
// stress (servo), then moves down at a constant speed until it carries the target force, and
// back up at the same speed until the force has fallen to a set share of it. The lateral strain
// is zero by construction; the cylinder's wall measures the lateral stress.
#pragma once

#include <functional>
#include <vector>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest {

enum class OedometerPhase { seated = 0, loading = 1, unloading = 2 };

// One row: means over the steps since the previous row (row 0: the seated state). Compression
// positive; strain and displacement from the seated state.
struct OedometerRow {
  OedometerPhase phase = OedometerPhase::seated;
  double displacement = 0;    // m, of the plate into the sample
  double axial_strain = 0;    // -, displacement / H0
  double top_force = 0;       // N, the plate's compressive load
  double bottom_force = 0;    // N, the bottom plane's (differs by the cylinder's wall friction)
  double axial_stress = 0;    // Pa, top_force / (pi R^2)
  double lateral_stress = 0;  // Pa, radial load on the cylinder / (2 pi R H)
  double inertial_number = 0; // -, (v / H) d sqrt(rho / p), p = (s_a + 2 s_l) / 3
  double porosity = 0;        // -
  double time = 0;            // s since the loading began
};

struct OedometerRun {
  GrainStats grains;
  ConsolidationReport seating;  // stress, contact_stress: (lateral, lateral, axial) world axes
  double radius = 0;            // m, the cylinder's
  double area = 0;              // m^2, pi R^2
  double h0 = 0;                // m, seated height (plate to bottom)
  double plate_speed = 0;       // m/s
  double target_force = 0;      // N
  double peak_force = 0;        // N, the plate's load at the step loading stopped (>= target)
  double peak_strain = 0;       // -, its axial strain
  std::size_t peak_row = 0;     // last row of the loading
  long loading_steps = 0, unloading_steps = 0;
  std::vector<OedometerRow> rows;
};

// The figure the CLI checks before a run: I at a mean stress of kInertialStressFraction of the
// target axial stress, for the plate speed over the smaller of the initial height and the
// height of the grains at random close packing (0.64; the seated height is not known yet). Below that stress
// the sample is barely loaded and the inertial number of any finite speed is large; the moduli
// are fitted above it.
constexpr double kInertialStressFraction = 0.1;
double oedometer_inertial_number(const Simulation& sim, const LabtestConfig& cfg);

// Seats, loads and unloads the sample of `sim`. `on_row` sees each row as it is made. Throws
// Error naming the key concerned when the sample does not seat in consolidation.max_time, the
// plate reaches half the sample's height before target_force, or unloading does not end.
OedometerRun run_oedometer(Simulation& sim, const LabtestConfig& cfg,
                           const std::function<void(const OedometerRow&)>& on_row = {});

// The radial load of the particles on a cylinder wall (N, >= 0 when pushed outward) from the
// contact records: the wall's force record is the vector sum, which cancels around the axis.
double cylinder_radial_load(const Simulation& sim, std::size_t wall);

}  // namespace soil_dem::labtest
