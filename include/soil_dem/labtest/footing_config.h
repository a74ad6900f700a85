// The shallow strip footing's keys of the `labtest:` section (docs/lab-tests.md, "Shallow strip
// footing", seed 001): the bin that holds the bed, the footing's width, speed and settlement,
// and what its ultimate load is compared with (Terzaghi's 0.5 gamma B N_gamma).
#pragma once

#include <optional>
#include <string>

namespace soil_dem::labtest {

// Closed forms of the bearing capacity factor N_gamma of a rough strip footing on the surface of
// a cohesionless soil, each built on N_q = e^(pi tan phi) tan^2(45 deg + phi / 2) (Prandtl-Reissner);
// bearing_capacity.h evaluates them.
enum class NGammaFormula { meyerhof, hansen, vesic };

inline const char* formula_name(NGammaFormula f) {
  switch (f) {
    case NGammaFormula::meyerhof: return "meyerhof";
    case NGammaFormula::hansen: return "hansen";
    case NGammaFormula::vesic: return "vesic";
  }
  return "?";
}

// Which peak of a load-settlement curve is the ultimate load (bearing_capacity.h).
enum class PeakRule { first, largest };

struct FootingConfig {
  std::string bin;        // a box wall holding the bed: faces xmin, xmax, zmin (3-D also ymin, ymax)
  std::string material;   // the footing's material (its interaction with the grains: base friction)
  double width = 0;       // B, m, (0, inf); the bin must leave at least B on each side
  double speed = 0;       // m/s, (0, inf): constant, downward
  double max_settlement = 0.2;       // -, s / B at which the test ends, (0, 1]
  double record_interval = 0.002;    // -, s / B between rows, (0, 0.05]; at most max_settlement / 10
  double ultimate_settlement = 0.1;  // -, s / B of q_u where the curve has no peak, (0, max_settlement]
  double peak_drop = 0.05;           // -, (0, 0.5): a q is a peak when q later falls this far below it
  PeakRule peak = PeakRule::largest;  // the largest such peak, or the first (docs/lab-tests.md)
  std::optional<double> friction_angle;  // rad (given in degrees, (0, 60)): compared with
  std::string friction_angle_from;       // or: the HDF5 results of `soil_dem labtest biaxial`
  NGammaFormula n_gamma = NGammaFormula::meyerhof;
  double grid_cell = 0;  // m, [0, inf): cell of the displacement field; 0: two mean diameters
  // Mean grain diameters, [0, 20]: before the footing comes, the bed is struck off flat this far
  // below its mean surface (the grains whose centres lie above are removed, the rest settle), as a
  // laboratory bed is scraped level. None: the deposited surface as it is.
  std::optional<double> strike_off;
};

}  // namespace soil_dem::labtest
