// A footing run's analysis and report: the ultimate load, the measured N_gamma against the
// closed form at the friction angle given (or of a biaxial test), the friction angle the
// measured N_gamma stands for; printed and written with the curve and the failure mechanism as
// CSV and HDF5 (docs/lab-tests.md, "Shallow strip footing").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soil_dem/labtest/bearing_capacity.h"
#include "soil_dem/labtest/footing.h"

namespace soil_dem::labtest {

struct FootingResult {
  FootingRun run;
  NGammaFormula formula = NGammaFormula::meyerhof;
  UltimateLoad ultimate;
  double n_gamma = 0;              // -, measured: 2 q_u / (gamma B)
  double back_friction_angle = 0;  // rad, whose formula N_gamma is the measured one
  std::optional<double> friction_angle;  // rad, to compare with (given or from a biaxial test)
  std::string friction_angle_source;     // "labtest.friction_angle" or the biaxial results file
  double n_gamma_formula = 0;      // -, at friction_angle (0 without one)
  double q_u_formula = 0;          // Pa, 0.5 gamma B N_gamma at friction_angle (0 without one)
};

// The peak Mohr-Coulomb friction angle (rad) in the HDF5 file of `soil_dem labtest biaxial`
// (or triaxial): the envelope's with two pressures or more, else the one test's. Throws Error
// naming labtest.friction_angle_from when the file is not such a file.
double biaxial_friction_angle(const std::string& path);

FootingResult analyse_footing(const LabtestConfig& cfg, FootingRun run);

// The measured figures as text (kPa, degrees), one line each.
std::string format_footing(const FootingResult& r);

// Writes footing.csv, footing_properties.csv and footing.h5 (curve, figures, the displacement
// field from the start of the loading to q_u) into `dir` (created); returns the paths written.
std::vector<std::string> write_footing(const std::string& dir, const FootingResult& r);

}  // namespace soil_dem::labtest
