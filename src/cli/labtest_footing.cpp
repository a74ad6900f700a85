#include "labtest_footing.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "progress.h"
#include "soil_dem/generate/bed_preparation.h"
#include "soil_dem/labtest/footing.h"
#include "soil_dem/labtest/footing_results.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::cli {

int labtest_footing(const scene::SceneConfig& cfg, const std::string& path, const std::string& out_dir,
                    RunOptions opt) {
  const labtest::LabtestConfig& lt = *cfg.labtest;
  const labtest::FootingConfig& f = lt.footing;
  // The footing is added after the preparation: its speed enters the time step as a bound.
  opt.tool_speed_bound = f.speed;
  Simulation sim(cfg, opt);
  std::printf("scene %s: %zu particles, dt %.4g s (critical %.4g s: %s), %d threads\n", cfg.name.c_str(),
              sim.particles().size(), sim.dt(), sim.time_step().critical, sim.time_step().critical_source.c_str(),
              sim.threads());
  const labtest::FootingRate rate = labtest::footing_rate(sim, lt);
  if (rate.inertial_number > lt.inertial_number_limit) {
    char msg[512];
    std::snprintf(msg, sizeof msg,
                  "labtest.speed: the loading is dynamic: inertial number %.3g (v/B d sqrt(rho/(gamma B)), loosest"
                  " bed; v/sqrt(gB) = %.3g) exceeds labtest.inertial_number_limit %.3g (quasi-static below a"
                  " speed of %.3g m/s)",
                  rate.inertial_number, rate.froude, lt.inertial_number_limit,
                  f.speed * lt.inertial_number_limit / rate.inertial_number);
    if (lt.refuse_dynamic) throw Error(path + ": " + msg);
    std::fprintf(stderr, "soil_dem labtest: warning: %s\n", msg);
  } else {
    std::printf("inertial number at most %.3g (limit %.3g), v/sqrt(gB) %.3g\n", rate.inertial_number,
                lt.inertial_number_limit, rate.froude);
  }
  const auto start = std::chrono::steady_clock::now();
  std::printf("preparing the bed ...\n");
  std::fflush(stdout);
  const BedPreparationResult prepared = prepare_bed(sim, cfg);
  std::fputs(prepared.summary.c_str(), stdout);
  std::printf("footing B = %g mm at %g mm/s to s/B = %g: loading ...\n", f.width * 1e3, f.speed * 1e3,
              f.max_settlement);
  std::fflush(stdout);
  std::unique_ptr<Progress> progress;
  long steps0 = 0;
  labtest::FootingRun run = labtest::run_footing(sim, lt, [&](const labtest::FootingRow& r) {
    if (!progress) {
      progress = std::make_unique<Progress>(f.max_settlement, stderr);
      steps0 = sim.step_count();
    }
    progress->update(r.relative_settlement, sim.step_count() - steps0);
  });
  if (progress) progress->done(f.max_settlement, sim.step_count() - steps0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const labtest::FootingResult result = labtest::analyse_footing(lt, std::move(run));
  std::printf("properties (footing):\n%s", labtest::format_footing(result).c_str());
  if (result.run.inertial_number > lt.inertial_number_limit)
    std::fprintf(stderr,
                 "soil_dem labtest: warning: the inertial number of the prepared bed is %.3g, above the limit %.3g:"
                 " the curve includes inertial effects\n",
                 result.run.inertial_number, lt.inertial_number_limit);
  for (const std::string& file : labtest::write_footing(out_dir, result)) std::printf("  wrote %s\n", file.c_str());
  std::printf("  wall time %.1f s (preparation and loading)\n", wall);
  return 0;
}

}  // namespace soil_dem::cli
