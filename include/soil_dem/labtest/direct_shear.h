// The direct shear test (docs/lab-tests.md, seed 004): the sample in a split box (two mesh tools,
// shear_box.h) under a top cap (a plane wall). The cap first closes in and consolidates the
// sample under the normal stress (servo), then holds that normal load while the lower half moves
// along +x at a constant speed; the upper half stays put. The seed's box (10 x 10 x 3.71 cm,
// constant vertical force, lower half at 3 mm/min) is the model.
#pragma once

#include <functional>
#include <vector>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest {

// A box narrower than this many mean diameters along x or y is refused: the strength of a
// thinner sample is that of a few grain columns (ASTM D3080 asks for at least 10 maximum sizes
// across the box; with the graded samples of DEM the mean is the practical measure).
constexpr double kMinGrainsAcross = 10;
// The halves' sphero-radius over the mean diameter: thin enough to be a sharp rim at the shear
// plane, thick enough that no grain passes through a face at the overlaps of the test.
constexpr double kBoxSpheroFraction = 0.1;

// One row: means over the steps since the previous row (row 0: the consolidated state).
// Stresses on the corrected area A = width (length - u), the part of the shear plane the halves
// still share: the cap holds the normal force sigma_target length width (a constant load, as in
// the laboratory), so normal_stress rises with u by length / (length - u).
struct DirectShearRow {
  double displacement = 0;   // m, u: the lower half's travel along +x
  double shear_force = 0;    // N, T: the grains' resistance to the lower half, along -x
  double restraint_force = 0;  // N, the load holding the upper half and the cap along +x (the
                               // check: equal to T in equilibrium)
  double normal_force = 0;   // N, N: the cap's load
  double area = 0;           // m^2, corrected area width (length - u)
  double shear_stress = 0;   // Pa, tau = T / A
  double normal_stress = 0;  // Pa, sigma_n = N / A
  double stress_ratio = 0;   // -, tau / sigma_n = T / N
  double dilation = 0;       // m, the cap's rise since the consolidated state (dilation > 0)
  double porosity = 0;       // -, over length x width x the cap's height above the floor
  double inertial_number = 0;  // -, (v / (n d)) d sqrt(rho / sigma_n), n = shear_band_thickness
  double time = 0;           // s since the shearing began
};

struct DirectShearRun {
  double normal_stress = 0;  // Pa, the target
  GrainStats grains;
  ConsolidationReport consolidation;  // stress: (0, 0, the cap's); contact_stress: Love-Weber
  double h0 = 0;        // m, consolidated sample height (cap above the floor)
  double area0 = 0;     // m^2, length x width
  double shear_speed = 0;  // m/s
  long steps = 0;          // of the shearing
  double max_normal_error = 0;  // -, largest |N / (length width) - target| / target over the shearing rows
  std::vector<DirectShearRow> rows;
};

// The inertial number of the test at its lowest normal stress (the largest it starts at), for
// the shear rate shear_speed / (shear_band_thickness d_mean).
double direct_shear_inertial_number(const Simulation& sim, const LabtestConfig& cfg);

// Adds the halves to `sim` (a fresh simulation: no step yet; construct it with
// RunOptions::tool_speed_bound >= shear_speed, so that the time step knows the moving half),
// consolidates the sample under `normal_stress` and shears it to max_displacement. `on_row` sees
// each row as it is made. Throws Error naming the key concerned: labtest.box.length/width (fewer
// than kMinGrainsAcross grains across), labtest.box (grains outside the box), labtest.gap (grains
// could pass it), labtest.consolidation.max_time (no consolidation in time), labtest.top (the
// sample does not reach above the shear plane), labtest.box.upper_height (the cap nears the
// upper rim), labtest.box (grains left the domain while shearing).
DirectShearRun run_direct_shear(Simulation& sim, const LabtestConfig& cfg, double normal_stress,
                                const std::function<void(const DirectShearRow&)>& on_row = {});

}  // namespace soil_dem::labtest
