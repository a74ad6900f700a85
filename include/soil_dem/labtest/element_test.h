// The triaxial and biaxial element tests (docs/lab-tests.md): a sample in a six-faced cell (or,
// triaxial only, a cylinder whose radius is servo-controlled: labtest.cell.shape) is
// consolidated isotropically to a confining pressure by stress-controlled faces, then loaded
// along z at a constant axial strain rate while the lateral faces hold the confining stress.
// Triaxial: the four lateral faces are servo-held. Biaxial (plane strain, the seed 001
// calibration test): the y faces stop for the loading (a 3-D sample is consolidated
// isotropically first; plane-strain discs never touch them, so there they never move), x is
// servo-held.
#pragma once

#include <functional>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest {

struct ConsolidationReport {
  double time = 0;           // s of simulated time
  long steps = 0;
  double max_error = 0;      // -, largest |sigma - target| / target of the servo faces at the end
  double kinetic_ratio = 0;  // -, kinetic over elastic energy at the end
  Vec3 stress = Vec3::Zero();  // Pa, per axis at the end
  // Pa, per axis: the largest stress seen after any step (the servo approaches its target from
  // below; above it is overshoot).
  Vec3 peak_stress = Vec3::Zero();
  double porosity = 0;       // -, 1 - solid volume / cell volume
  Vec3 contact_stress = Vec3::Zero();  // Pa, diagonal of the Love-Weber stress (contact_stress.h)
};

// One row of a test: means over the steps since the previous row (row 0: the consolidated state).
struct TestRow {
  double axial_strain = 0;       // -, e1 = (H0 - H) / H0, compression positive
  double volumetric_strain = 0;  // -, ev = (V0 - V) / V0, compression positive
  double s1 = 0, s2 = 0, s3 = 0;  // Pa: axial (z), y, lateral (triaxial: mean of x and y; biaxial: x)
  double q = 0;                  // Pa, s1 - s3
  double p = 0;                  // Pa, (s1 + s2 + s3) / 3; plane-strain discs: (s1 + s3) / 2
  double inertial_number = 0;    // -, rate * d_mean * sqrt(rho / p)
  double porosity = 0;           // -
  double time = 0;               // s since the loading began
};

struct TestRun {
  LabtestKind kind = LabtestKind::triaxial;
  double confining = 0;  // Pa
  double axial_strain_rate = 0;  // 1/s
  GrainStats grains;
  ConsolidationReport consolidation;
  std::vector<TestRow> rows;
  long steps = 0;  // of the loading
  // At the last step, not averaged: the faces' stresses and the Love-Weber stress of the contacts
  // (the check: equal in equilibrium), Pa per axis.
  Vec3 final_face_stress = Vec3::Zero();
  Vec3 final_contact_stress = Vec3::Zero();
};

// I = rate * d * sqrt(rho / p) (GDR MiDi 2004): the ratio of the grains' rearrangement time to the
// loading time; quasi-static well below 1e-3.
double inertial_number(double strain_rate, double mean_diameter, double density, double pressure);

// The largest inertial number a test of `cfg` on this sample starts at: at the lowest confining
// pressure, which the mean stress only exceeds while loading.
double initial_inertial_number(const Simulation& sim, const LabtestConfig& cfg);

// Consolidates the sample of `sim` to `confining` (consolidation settings of `cfg`), then loads
// it to cfg.max_axial_strain. `on_row` sees each row as it is made. Throws Error naming
// labtest.consolidation.max_time when the sample does not consolidate in time.
TestRun run_element_test(Simulation& sim, const LabtestConfig& cfg, double confining,
                         const std::function<void(const TestRow&)>& on_row = {});

// Only the consolidation (used by run_element_test; tests call it alone).
ConsolidationReport consolidate(Simulation& sim, const LabtestConfig& cfg, double confining);

}  // namespace soil_dem::labtest
