// The `labtest:` section of a scene (docs/lab-tests.md): which lab test the scene's sample is
// put through, at which confining pressures and loading rate, and how the stress-controlled walls
// behave. Parsed and validated by the scene loader like every other section.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "soil_dem/labtest/footing_config.h"
#include "soil_dem/labtest/direct_shear_config.h"
#include "soil_dem/labtest/oedometer_config.h"
#include "soil_dem/labtest/repose_config.h"
#include "soil_dem/labtest/torsional_config.h"

namespace soil_dem::labtest {

enum class LabtestKind { triaxial, biaxial, oedometer, footing, direct_shear, torsional_shear, repose };

inline const char* kind_name(LabtestKind k) {
  switch (k) {
    case LabtestKind::triaxial: return "triaxial";
    case LabtestKind::biaxial: return "biaxial";
    case LabtestKind::oedometer: return "oedometer";
    case LabtestKind::footing: return "footing";
    case LabtestKind::direct_shear: return "direct_shear";
    case LabtestKind::torsional_shear: return "torsional_shear";
    case LabtestKind::repose: return "repose";
  }
  return "?";
}

// Stress-controlled (servo) walls: v = fraction * (sigma_target - sigma) A / (K dt), K the wall's
// contact stiffness, so one step removes at most `fraction` of the force error.
struct ServoConfig {
  double fraction = 0.05;            // -, (0, 0.5]
  std::optional<double> max_speed;   // m/s, (0, inf); default 1e-4 mean diameters per step
};

// Isotropic consolidation to each confining pressure before the axial loading.
struct ConsolidationConfig {
  double tolerance = 0.01;          // -, (0, 0.2]: |sigma - target| / target on every face
  double kinetic_ratio = 1e-4;      // -, (0, 1): kinetic / elastic energy for "quasi-static"
  double max_time = 2.0;            // s, (0, inf): simulated time allowed
  double check_interval = 1e-3;     // s, (0, inf)
  std::optional<double> friction;        // mu, [0, 10]: every pair's friction while consolidating
  std::optional<double> global_damping;  // -, [0, 1): Cundall damping while consolidating
};

// The element tests' cell: a six-faced box, or (triaxial only) a cylinder whose radius is
// servo-controlled between two plane platens normal to its axis, which must be z.
enum class CellShape { box, cylinder };

struct CylinderCellConfig {
  std::string cylinder, bottom, top;   // wall names
  // -, [1, inf): the cylinder's diameter over the largest grain's, generated and consolidated
  // (6: ASTM D4767's least specimen diameter).
  double min_particles_across = 6;
};

struct LabtestConfig {
  LabtestKind kind = LabtestKind::triaxial;
  CellShape cell_shape = CellShape::box;
  std::string cell;                         // box: name of a six-faced box wall around the sample
  CylinderCellConfig cylinder_cell;         // cylinder: its walls
  std::vector<double> confining_pressures;  // Pa, each (0, inf), strictly increasing
  double axial_strain_rate = 0;             // 1/s, (0, inf)
  double max_axial_strain = 0.15;           // -, (0, 0.5]
  double record_strain_interval = 1e-3;     // -, (0, 0.1]: axial strain between rows
  double residual_fraction = 0.2;           // -, (0, 0.5]: last part of the curve that is "residual"
  double dilatancy_window = 0.01;           // -, (0, 0.2]: axial strain span of the e_v slope fit
  double inertial_number_limit = 1e-3;      // -, (0, 1): above it the test is dynamic
  bool refuse_dynamic = false;              // refuse instead of warning above the limit
  ServoConfig servo;
  ConsolidationConfig consolidation;  // oedometer: the seating phase
  // kind oedometer only: its own keys; cell, confining_pressures and the axial strain keys are
  // the element tests' and unused by it.
  OedometerConfig oedometer;
  // kind footing only: its own keys, with inertial_number_limit and refuse_dynamic.
  FootingConfig footing;
  // kind direct_shear only: its own keys (residual_fraction and the common keys are shared).
  DirectShearConfig direct_shear;
  // kind torsional_shear only: its own keys, like the oedometer's.
  TorsionalConfig torsional;
  // kind repose only: its own keys, with inertial_number_limit and refuse_dynamic.
  ReposeConfig repose;
};

}  // namespace soil_dem::labtest
