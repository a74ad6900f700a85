// The direct shear test's keys of the `labtest:` section (docs/lab-tests.md, "Direct shear"):
// the split box, the top cap holding each normal stress, the lower half's speed and travel. The
// consolidation under the normal stress uses the section's `servo` and `consolidation` settings.
#pragma once

#include <string>
#include <vector>

namespace soil_dem::labtest {

// The two open half-boxes, built by the test as mesh tools: centred on x = y = 0, the lower
// half's floor at z = 0, its walls up to lower_height; the upper half's walls from
// lower_height + gap up to lower_height + gap + upper_height. Shearing moves the lower half
// along +x.
struct ShearBoxConfig {
  double length = 0;        // m, (0, inf): along x, the shear direction
  double width = 0;         // m, (0, inf): along y
  double lower_height = 0;  // m, (0, inf)
  double upper_height = 0;  // m, (0, inf)
};

struct DirectShearConfig {
  // A plane wall facing down into the upper half: the loading cap. The halves are of its
  // material, so the scene's interactions already hold their pair with the grains.
  std::string top;
  ShearBoxConfig box;
  double gap = 0;                         // m, [0, inf): opening between the halves
  std::vector<double> normal_stresses;    // Pa, each (0, inf), strictly increasing
  double shear_speed = 0;                 // m/s, (0, inf): of the lower half
  double max_displacement = 0;            // m, (0, length / 2]; default 0.1 length
  double record_interval = 0;             // m, (0, max_displacement / 10]; default max_displacement / 100
  double shear_band_thickness = 10;       // mean diameters, [1, inf): for the inertial number
};

}  // namespace soil_dem::labtest
