#include "labtest_repose.h"

#include <chrono>
#include <cstdio>

#include "soil_dem/labtest/repose.h"
#include "soil_dem/labtest/repose_results.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::cli {

int labtest_repose(const scene::SceneConfig& cfg, const std::string& path, const std::string& out_dir,
                   RunOptions opt) {
  const labtest::LabtestConfig& lt = *cfg.labtest;
  const labtest::ReposeConfig& r = lt.repose;
  // The tube is added after the construction: its speed enters the time step as a bound.
  opt.tool_speed_bound = r.lift_speed;
  const std::vector<unsigned long> seeds =
      r.seeds.empty() ? std::vector<unsigned long>{cfg.simulation.seed} : r.seeds;
  std::vector<labtest::ReposeRun> runs;
  const auto start = std::chrono::steady_clock::now();
  for (unsigned long seed : seeds) {
    // Every seed is a fresh scene: its own grains, its own heap.
    scene::SceneConfig seeded = cfg;
    seeded.simulation.seed = seed;
    Simulation sim(seeded, opt);
    if (runs.empty())
      std::printf("scene %s: %zu particles, dt %.4g s (critical %.4g s: %s), %d threads\n", cfg.name.c_str(),
                  sim.particles().size(), sim.dt(), sim.time_step().critical,
                  sim.time_step().critical_source.c_str(), sim.threads());
    std::printf("seed %lu: filling the tube (R = %g mm) ...\n", seed, r.radius * 1e3);
    std::fflush(stdout);
    labtest::ReposeRun run = labtest::run_repose(sim, lt, [&](const labtest::ReposeRun& filled) {
      if (filled.inertial_number > lt.inertial_number_limit) {
        char msg[512];
        std::snprintf(msg, sizeof msg,
                      "labtest.lift_speed: the lift is dynamic: inertial number %.3g (v / sqrt((1 - n) g H), fill"
                      " H = %.3g m; v/sqrt(gR) = %.3g) exceeds labtest.inertial_number_limit %.3g (quasi-static"
                      " below a lift speed of %.3g m/s)",
                      filled.inertial_number, filled.fill_height, filled.froude, lt.inertial_number_limit,
                      r.lift_speed * lt.inertial_number_limit / filled.inertial_number);
        if (lt.refuse_dynamic) throw Error(path + ": " + msg);
        std::fprintf(stderr, "soil_dem labtest: warning: %s\n", msg);
      } else {
        std::printf("  filled in %.3g s, %.2f mm high; lift inertial number %.3g (limit %.3g), v/sqrt(gR) %.3g;"
                    " lifting at %g mm/s ...\n",
                    filled.fill_time, filled.fill_height * 1e3, filled.inertial_number, lt.inertial_number_limit,
                    filled.froude, r.lift_speed * 1e3);
      }
      std::fflush(stdout);
    });
    runs.push_back(std::move(run));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const labtest::ReposeResult result = labtest::summarise_repose(std::move(runs));
  std::printf("properties (repose):\n%s", labtest::format_repose(result).c_str());
  for (const std::string& file : labtest::write_repose(out_dir, result)) std::printf("  wrote %s\n", file.c_str());
  std::printf("  wall time %.1f s (fill, lift and settling of every seed)\n", wall);
  return 0;
}

}  // namespace soil_dem::cli
