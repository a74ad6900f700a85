// The oedometer's keys of the `labtest:` section (docs/lab-tests.md, "Confined compression"):
// which walls make the cell, how fast the top plate moves and to which force, and how the curve
// is fitted. The seating phase uses the section's `servo` and `consolidation` settings.
#pragma once

#include <string>
#include <vector>

namespace soil_dem::labtest {

struct OedometerConfig {
  std::string cylinder;  // a cylinder wall around the sample
  std::string bottom;    // a plane wall closing it below (fixed)
  std::string top;       // a plane wall closing it above: the loading plate
  double plate_speed = 0;   // m/s, (0, inf): the plate's speed while loading and unloading
  double target_force = 0;  // N, (0, inf): the plate force where loading turns to unloading
  double seating_force_fraction = 0.02;  // -, (0, 0.5]: seating load / target_force
  double unload_force_fraction = 0.01;   // -, (0, 0.5]: unloading ends below this share of target_force
  double record_strain_interval = 2e-4;  // -, (0, 0.01]: axial strain between rows
  std::vector<double> tangent_stress_fractions{0.25, 0.5, 0.75};  // -, each (0, 1), increasing
  double modulus_window = 0.1;       // -, (0, 0.5]: stress span of each tangent fit / peak stress
  double unload_window = 0.5;        // -, (0, 1]: top share of the peak stress of the unloading fit
  double k0_stress_fraction = 0.2;   // -, [0, 1): K0 fitted over loading rows above this / peak
};

}  // namespace soil_dem::labtest
