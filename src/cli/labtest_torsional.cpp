#include "labtest_torsional.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "progress.h"
#include "soil_dem/labtest/torsional_results.h"
#include "soil_dem/labtest/torsional_shear.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::cli {

int labtest_torsional(const scene::SceneConfig& cfg, const std::string& path, const std::string& out_dir,
                      const RunOptions& opt) {
  const labtest::LabtestConfig& lt = *cfg.labtest;
  const labtest::TorsionalConfig& t = lt.torsional;
  Simulation sim(cfg, opt);
  std::printf("scene %s: %zu particles, dt %.4g s (critical %.4g s: %s), %d threads\n", cfg.name.c_str(),
              sim.particles().size(), sim.dt(), sim.time_step().critical, sim.time_step().critical_source.c_str(),
              sim.threads());
  std::printf("torsional shear at %g kPa vertical, %g Hz, %d cycles per amplitude: seating ...\n",
              t.vertical_stress * 1e-3, t.frequency, t.cycles);
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<Progress> progress;
  long steps0 = 0;
  // The bar covers the cycling, in simulated time.
  const double cycling_time = static_cast<double>(t.shear_strain_amplitudes.size() * t.cycles) / t.frequency;
  labtest::TorsionalRun run = labtest::run_torsional_shear(sim, lt, [&](const labtest::TorsionalRow& r) {
    if (!progress) {
      progress = std::make_unique<Progress>(cycling_time, stderr);
      steps0 = sim.step_count();
    }
    progress->update(r.time, sim.step_count() - steps0);
  });
  if (progress) progress->done(run.rows.empty() ? 0.0 : run.rows.back().time, sim.step_count() - steps0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  seated in %.4g s (%ld steps); cycled in %ld steps; %.1f s of wall time\n", run.seating.time,
              run.seating.steps, run.steps, wall);
  std::printf("properties (torsional_shear; tau = 3 T / (2 pi R^3), gamma = theta R_eq / H):\n%s",
              labtest::format_torsional(run).c_str());
  const double ratio = labtest::max_frequency_ratio(run);
  if (ratio > t.frequency_ratio_limit) {
    char msg[512];
    std::snprintf(msg, sizeof msg,
                  "labtest.frequency: the test is not quasi-static: f / f_1 reached %.3g, above"
                  " labtest.frequency_ratio_limit %.3g (f_1 = V_s / (2 H) from the measured G); the loops include"
                  " the sample's inertia",
                  ratio, t.frequency_ratio_limit);
    if (lt.refuse_dynamic) throw Error(path + ": " + msg);
    std::fprintf(stderr, "soil_dem labtest: warning: %s\n", msg);
  }
  const double inertial = labtest::max_inertial_number(run);
  if (inertial > lt.inertial_number_limit)
    std::fprintf(stderr,
                 "soil_dem labtest: warning: the inertial number reached %.3g, above the limit %.3g: the"
                 " loops include inertial effects\n",
                 inertial, lt.inertial_number_limit);
  for (const std::string& f : labtest::write_torsional(out_dir, run)) std::printf("  wrote %s\n", f.c_str());
  return 0;
}

}  // namespace soil_dem::cli
