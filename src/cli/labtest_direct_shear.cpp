#include "labtest_direct_shear.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "progress.h"
#include "soil_dem/labtest/direct_shear.h"
#include "soil_dem/labtest/direct_shear_results.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::cli {

int labtest_direct_shear(const scene::SceneConfig& cfg, const std::string& path, const std::string& out_dir,
                         RunOptions opt) {
  const labtest::LabtestConfig& lt = *cfg.labtest;
  const labtest::DirectShearConfig& d = lt.direct_shear;
  // The time step must know the moving half (tools added after construction).
  opt.tool_speed_bound = std::max(opt.tool_speed_bound, d.shear_speed);
  std::vector<labtest::DirectShearRun> runs;
  double wall_total = 0;
  for (std::size_t k = 0; k < d.normal_stresses.size(); ++k) {
    const double sigma = d.normal_stresses[k];
    // Every normal stress gets a fresh sample of the same scene and seed: the tests are independent.
    Simulation sim(cfg, opt);
    if (k == 0) {
      std::printf("scene %s: %zu particles, dt %.4g s (critical %.4g s: %s), %d threads\n", cfg.name.c_str(),
                  sim.particles().size(), sim.dt(), sim.time_step().critical,
                  sim.time_step().critical_source.c_str(), sim.threads());
      const double i0 = labtest::direct_shear_inertial_number(sim, lt);
      if (i0 > lt.inertial_number_limit) {
        char msg[512];
        std::snprintf(msg, sizeof msg,
                      "labtest.shear_speed: the shearing is dynamic: inertial number %.3g at %g kPa (shear band"
                      " %g mean diameters) exceeds labtest.inertial_number_limit %.3g (quasi-static below a"
                      " shear speed of %.3g m/s)",
                      i0, sigma * 1e-3, d.shear_band_thickness, lt.inertial_number_limit,
                      d.shear_speed * lt.inertial_number_limit / i0);
        if (lt.refuse_dynamic) throw Error(path + ": " + msg);
        std::fprintf(stderr, "soil_dem labtest: warning: %s\n", msg);
      } else {
        std::printf("inertial number %.3g at %g kPa (limit %.3g)\n", i0, sigma * 1e-3, lt.inertial_number_limit);
      }
    }
    std::printf("direct_shear at sigma_n = %g kPa: consolidating ...\n", sigma * 1e-3);
    std::fflush(stdout);
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<Progress> progress;
    long steps0 = 0;
    labtest::DirectShearRun run = labtest::run_direct_shear(sim, lt, sigma, [&](const labtest::DirectShearRow& r) {
      if (!progress) {
        progress = std::make_unique<Progress>(d.max_displacement, stderr);
        steps0 = sim.step_count();
      }
      progress->update(r.displacement, sim.step_count() - steps0);
    });
    if (progress) progress->done(d.max_displacement, sim.step_count() - steps0);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    wall_total += wall;
    std::printf("  consolidated in %.4g s (%ld steps), porosity %.4f, height %.4g mm, cap %.4g kPa; sheared to"
                " u = %.4g mm in %ld steps (normal stress within %.2f %%); %.1f s of wall time for both\n",
                run.consolidation.time, run.consolidation.steps, run.consolidation.porosity, run.h0 * 1e3,
                run.consolidation.stress.z() * 1e-3, run.rows.back().displacement * 1e3, run.steps,
                100 * run.max_normal_error, wall);
    runs.push_back(std::move(run));
  }
  const labtest::DirectShearResult result = labtest::analyse_direct_shear(lt, std::move(runs));
  std::printf("properties (direct_shear, stresses on the corrected area):\n%s",
              labtest::format_direct_shear(result).c_str());
  if (result.max_inertial_number > lt.inertial_number_limit)
    std::fprintf(stderr,
                 "soil_dem labtest: warning: the inertial number reached %.3g, above the limit %.3g: the"
                 " curves include inertial effects\n",
                 result.max_inertial_number, lt.inertial_number_limit);
  for (const std::string& f : labtest::write_direct_shear(out_dir, result)) std::printf("  wrote %s\n", f.c_str());
  std::printf("  wall time %.1f s (consolidation and shearing of every normal stress)\n", wall_total);
  return 0;
}

}  // namespace soil_dem::cli
