// The torsional shear test's keys of the `labtest:` section (docs/lab-tests.md, "Dynamic
// torsional shear"): the cell's walls, the vertical stress the top platen holds, and the
// harmonic rotation of the top platen (strain amplitudes, frequency, cycles, rows per cycle).
// Seating uses the section's `servo` and `consolidation` settings.
#pragma once

#include <string>
#include <vector>

namespace soil_dem::labtest {

struct TorsionalConfig {
  std::string cylinder;  // a cylinder wall around the sample (smooth: it must not resist the twist)
  std::string bottom;    // a plane closing it below: fixed, it holds the sample against the twist
  std::string top;       // a plane closing it above: servo on the vertical stress, turned harmonically
  double vertical_stress = 0;               // Pa, (0, inf)
  std::vector<double> shear_strain_amplitudes;  // -, each (0, 0.05], strictly increasing
  double frequency = 0;                     // Hz, (0, inf)
  int cycles = 3;                           // per amplitude, [2, 1000]
  int analysed_cycles = 1;                  // the last ones give G and D, [1, cycles - 1]
  int records_per_cycle = 64;               // rows per cycle, [16, 10000]
  double radius_fraction = 2.0 / 3.0;       // -, (0, 1]: R_eq / R of gamma = theta R_eq / H
  double frequency_ratio_limit = 0.1;       // -, (0, 1): f / f_1 above it is dynamic
  double min_particles_across = 8;          // -, [1, inf): cylinder diameter / mean grain diameter
};

}  // namespace soil_dem::labtest
