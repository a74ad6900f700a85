#include "labtest_oedometer.h"

#include <chrono>
#include <cstdio>
#include <memory>

#include "progress.h"
#include "soil_dem/labtest/oedometer.h"
#include "soil_dem/labtest/oedometer_results.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::cli {

int labtest_oedometer(const scene::SceneConfig& cfg, const std::string& path, const std::string& out_dir,
                      const RunOptions& opt) {
  const labtest::LabtestConfig& lt = *cfg.labtest;
  const labtest::OedometerConfig& o = lt.oedometer;
  Simulation sim(cfg, opt);
  std::printf("scene %s: %zu particles, dt %.4g s (critical %.4g s: %s), %d threads\n", cfg.name.c_str(),
              sim.particles().size(), sim.dt(), sim.time_step().critical, sim.time_step().critical_source.c_str(),
              sim.threads());
  const double i0 = labtest::oedometer_inertial_number(sim, lt);
  if (i0 > lt.inertial_number_limit) {
    char msg[512];
    std::snprintf(msg, sizeof msg,
                  "labtest.plate_speed: the loading is dynamic: inertial number %.3g at %g of the target stress"
                  " exceeds labtest.inertial_number_limit %.3g (quasi-static below a plate speed of %.3g m/s)",
                  i0, labtest::kInertialStressFraction, lt.inertial_number_limit,
                  o.plate_speed * lt.inertial_number_limit / i0);
    if (lt.refuse_dynamic) throw Error(path + ": " + msg);
    std::fprintf(stderr, "soil_dem labtest: warning: %s\n", msg);
  } else {
    std::printf("inertial number %.3g at %g of the target stress (limit %.3g)\n", i0,
                labtest::kInertialStressFraction, lt.inertial_number_limit);
  }
  std::printf("oedometer to %g kN at %g mm/s: seating ...\n", o.target_force * 1e-3, o.plate_speed * 1e3);
  std::fflush(stdout);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<Progress> progress;
  long steps0 = 0;
  labtest::OedometerRun run = labtest::run_oedometer(sim, lt, [&](const labtest::OedometerRow& r) {
    if (!progress) {
      // The bar's end is unknown until the force is reached: the force's share of the target.
      progress = std::make_unique<Progress>(2.0, stderr);
      steps0 = sim.step_count();
    }
    const double share = std::min(1.0, r.top_force / o.target_force);
    progress->update(r.phase == labtest::OedometerPhase::unloading ? 2.0 - share : share, sim.step_count() - steps0);
  });
  if (progress) progress->done(2.0, sim.step_count() - steps0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  seated in %.4g s (%ld steps); loaded in %ld steps, unloaded in %ld; %.1f s of wall time\n",
              run.seating.time, run.seating.steps, run.loading_steps, run.unloading_steps, wall);
  const labtest::OedometerResult result = labtest::analyse_oedometer(lt, std::move(run));
  std::printf("properties (oedometer):\n%s", labtest::format_oedometer(result).c_str());
  if (result.max_inertial_number > lt.inertial_number_limit)
    std::fprintf(stderr,
                 "soil_dem labtest: warning: the inertial number reached %.3g, above the limit %.3g: the"
                 " curve includes inertial effects\n",
                 result.max_inertial_number, lt.inertial_number_limit);
  for (const std::string& f : labtest::write_oedometer(out_dir, result)) std::printf("  wrote %s\n", f.c_str());
  return 0;
}

}  // namespace soil_dem::cli
