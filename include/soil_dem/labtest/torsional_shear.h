// Dynamic torsional shear (docs/lab-tests.md, seed 004): the sample in a cylinder closed by a
// fixed bottom plane and a top platen. The platen seats the sample at the vertical stress
// (servo), keeps holding it, and turns harmonically about the cylinder's axis,
// theta(t) = theta_a sin(2 pi f t), for a set number of cycles at each shear strain amplitude
// gamma_a = theta_a R_eq / H. The torque the particles put on the platen gives the shear stress
// tau = 3 T / (2 pi R^3) (the stress uniform over the section); each amplitude's last cycles give
// the secant shear modulus G = tau_a / gamma_a and the damping ratio D = W_D / (4 pi W_S).
//
// The platens transmit the torque by friction: the scene's interaction of the grain and platen
// materials (its `friction`). Grains glued to the platens would need bonds to walls, which the
// engine does not have; friction needs nothing new, and a sample whose platen contacts slip shows
// it as a loop that is flat at tau about mu_platen sigma_v (the docs say how to check).
#pragma once

#include <functional>
#include <vector>

#include "soil_dem/labtest/cell.h"
#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::labtest {

// One row: means over the steps since the previous row (records_per_cycle rows a cycle).
struct TorsionalRow {
  int amplitude = 0;           // index into shear_strain_amplitudes
  int cycle = 0;               // 0-based within the amplitude
  double time = 0;             // s since the cycling began
  double rotation = 0;         // rad, of the top platen relative to the bottom, about the axis
  double torque = 0;           // N m, the platen's torque on the sample about the axis
  double shear_strain = 0;     // -, rotation R_eq / H
  double shear_stress = 0;     // Pa, 3 T / (2 pi R^3)
  double vertical_stress = 0;  // Pa, the top platen's load / (pi R^2)
  double height = 0;           // m
};

// One amplitude's figures, from its last `analysed_cycles` cycles.
struct TorsionalAmplitude {
  double target_strain = 0;    // -, the configured gamma_a
  double strain_amplitude = 0; // -, half the peak-to-peak shear strain measured
  double stress_amplitude = 0; // Pa, half the peak-to-peak shear stress
  double shear_modulus = 0;    // Pa, secant G = tau_a / gamma_a
  double loop_area = 0;        // J/m^3, W_D: the loop integral of tau d gamma, per cycle
  double strain_energy = 0;    // J/m^3, W_S = tau_a gamma_a / 2
  double damping_ratio = 0;    // -, W_D / (4 pi W_S)
  double natural_frequency = 0;  // Hz, f_1 = V_s / (2 H), V_s = sqrt(G / rho_bulk)
  double frequency_ratio = 0;    // -, f / f_1
  double inertial_number = 0;    // -, 2 pi f gamma_a d sqrt(rho / p)
  double mean_vertical_stress = 0;  // Pa, over the analysed cycles
};

struct TorsionalRun {
  GrainStats grains;
  ConsolidationReport seating;  // stress: (lateral, lateral, vertical)
  double radius = 0;            // m, the cylinder's
  double equivalent_radius = 0; // m, R_eq
  double h0 = 0;                // m, seated height
  double frequency = 0;         // Hz
  double mean_stress = 0;       // Pa, (sigma_v + 2 sigma_lateral) / 3 after seating
  long steps = 0;               // of the cycling
  std::vector<TorsionalRow> rows;
  std::vector<TorsionalAmplitude> amplitudes;
};

// The highest first natural frequency the sample could have, Hz: the shear wave speed of the
// grains' own solid, sqrt(G_s / rho_bulk), over twice the cell height (the platens' distance now).
// An aggregate is far softer than its solid, so f above frequency_ratio_limit times it is dynamic
// whatever the sample; the loader's check and the CLI refuse it before running.
double torsional_frequency_bound(const Simulation& sim, const LabtestConfig& cfg);

// Seats the sample of `sim` and cycles it at every amplitude. `on_row` sees each row. Throws
// Error naming the key when the frequency is above the bound, there are too few grains across
// the cylinder, or the sample does not seat.
TorsionalRun run_torsional_shear(Simulation& sim, const LabtestConfig& cfg,
                                 const std::function<void(const TorsionalRow&)>& on_row = {});

// G and D of one amplitude from its rows (all cycles; the last `analysed` are used).
TorsionalAmplitude analyse_amplitude(const std::vector<TorsionalRow>& rows, int amplitude, int cycles, int analysed);

}  // namespace soil_dem::labtest
