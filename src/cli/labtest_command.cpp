// soil_dem labtest KIND SCENE.yaml: the scene's sample through an element test (triaxial or
// biaxial) at each confining pressure of its `labtest:` section, or the confined compression
// (oedometer, labtest_oedometer.cpp); prints the fitted properties and writes the curves
// (docs/lab-tests.md).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "labtest_footing.h"
#include "labtest_direct_shear.h"
#include "labtest_oedometer.h"
#include "labtest_repose.h"
#include "labtest_torsional.h"
#include "options.h"
#include "progress.h"
#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/labtest/results.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::cli {

int labtest_command(const std::vector<std::string>& raw) {
  ParsedArgs args;
  try {
    args = parse_args(raw, {"out", "set", "threads"});
    if (args.positional.size() != 2)
      throw std::invalid_argument(
          "labtest needs KIND (triaxial, biaxial, oedometer, footing, direct_shear, torsional_shear or repose) and SCENE.yaml");
    if (args.positional[0] != "triaxial" && args.positional[0] != "biaxial" && args.positional[0] != "oedometer" &&
        args.positional[0] != "footing" && args.positional[0] != "direct_shear" &&
        args.positional[0] != "torsional_shear" && args.positional[0] != "repose")
      throw std::invalid_argument("unknown lab test '" + args.positional[0] +
                                  "' (allowed: triaxial, biaxial, oedometer, footing, direct_shear, torsional_shear, repose)");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "soil_dem labtest: %s\n", e.what());
    return kExitUsage;
  }
  const std::string kind = args.positional[0];
  const std::string path = args.positional[1];
  try {
    const scene::SceneConfig cfg =
        scene::load_scene_file(path, args.has("set") ? args.options.at("set") : std::vector<std::string>{});
    if (!cfg.labtest) throw Error(path + ": labtest: the scene has no labtest section (docs/lab-tests.md)");
    const labtest::LabtestConfig& lt = *cfg.labtest;
    if (kind != labtest::kind_name(lt.kind))
      throw Error(path + ": labtest.kind: the scene describes " +
                  (lt.kind == labtest::LabtestKind::oedometer ? "an " : "a ") + labtest::kind_name(lt.kind) +
                  " test, not " + kind);
    RunOptions opt;
    opt.threads = static_cast<int>(args.integer("threads", 0, 0));
    opt.track_dissipation = false;
    const std::string out_dir = args.value("out", "out/" + (cfg.name.empty() ? "labtest" : cfg.name));
    if (lt.kind == labtest::LabtestKind::oedometer) return labtest_oedometer(cfg, path, out_dir, opt);
    if (lt.kind == labtest::LabtestKind::footing) return labtest_footing(cfg, path, out_dir, opt);
    if (lt.kind == labtest::LabtestKind::direct_shear) return labtest_direct_shear(cfg, path, out_dir, opt);
    if (lt.kind == labtest::LabtestKind::torsional_shear) return labtest_torsional(cfg, path, out_dir, opt);
    if (lt.kind == labtest::LabtestKind::repose) return labtest_repose(cfg, path, out_dir, opt);
    std::vector<labtest::TestRun> runs;
    double wall_total = 0;
    for (std::size_t k = 0; k < lt.confining_pressures.size(); ++k) {
      const double sigma3 = lt.confining_pressures[k];
      // Every pressure gets a fresh sample of the same scene and seed: the tests are independent.
      Simulation sim(cfg, opt);
      if (k == 0) {
        std::printf("scene %s: %zu particles, dt %.4g s (critical %.4g s: %s), %d threads\n", cfg.name.c_str(),
                    sim.particles().size(), sim.dt(), sim.time_step().critical,
                    sim.time_step().critical_source.c_str(), sim.threads());
        const double i0 = labtest::initial_inertial_number(sim, lt);
        const double rate_limit = lt.axial_strain_rate * lt.inertial_number_limit / i0;
        if (i0 > lt.inertial_number_limit) {
          char msg[512];
          std::snprintf(msg, sizeof msg,
                        "labtest.axial_strain_rate: the loading is dynamic: inertial number %.3g at %g kPa"
                        " exceeds labtest.inertial_number_limit %.3g (quasi-static below an axial strain"
                        " rate of %.3g 1/s)",
                        i0, lt.confining_pressures.front() * 1e-3, lt.inertial_number_limit, rate_limit);
          if (lt.refuse_dynamic) throw Error(path + ": " + msg);
          std::fprintf(stderr, "soil_dem labtest: warning: %s\n", msg);
        } else {
          std::printf("inertial number %.3g at %g kPa (limit %.3g)\n", i0, lt.confining_pressures.front() * 1e-3,
                      lt.inertial_number_limit);
        }
      }
      std::printf("%s at sigma3 = %g kPa: consolidating ...\n", kind.c_str(), sigma3 * 1e-3);
      std::fflush(stdout);
      // The bar covers the loading; it starts with row 0, the consolidated state.
      const auto start = std::chrono::steady_clock::now();
      std::unique_ptr<Progress> progress;
      long steps0 = 0;
      labtest::TestRun run = labtest::run_element_test(sim, lt, sigma3, [&](const labtest::TestRow& r) {
        if (!progress) {
          progress = std::make_unique<Progress>(lt.max_axial_strain / lt.axial_strain_rate, stderr);
          steps0 = sim.step_count();
        }
        progress->update(r.time, sim.step_count() - steps0);
      });
      progress->done(run.rows.back().time, sim.step_count() - steps0);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      wall_total += wall;
      std::printf("  consolidated in %.4g s (%ld steps), porosity %.4f, face stresses (%.4g, %.4g, %.4g) kPa"
                  " (peak %.4g, %.4g, %.4g); loaded to e1 = %.3g in %ld steps; %.1f s of wall time for both\n",
                  run.consolidation.time, run.consolidation.steps, run.consolidation.porosity,
                  run.consolidation.stress.x() * 1e-3, run.consolidation.stress.y() * 1e-3,
                  run.consolidation.stress.z() * 1e-3, run.consolidation.peak_stress.x() * 1e-3,
                  run.consolidation.peak_stress.y() * 1e-3, run.consolidation.peak_stress.z() * 1e-3,
                  lt.max_axial_strain, run.steps, wall);
      std::printf("  contact (Love-Weber) stress check: consolidated (%.4g, %.4g, %.4g) kPa; at the end faces"
                  " (%.4g, %.4g, %.4g), contacts (%.4g, %.4g, %.4g) kPa\n",
                  run.consolidation.contact_stress.x() * 1e-3, run.consolidation.contact_stress.y() * 1e-3,
                  run.consolidation.contact_stress.z() * 1e-3, run.final_face_stress.x() * 1e-3,
                  run.final_face_stress.y() * 1e-3, run.final_face_stress.z() * 1e-3,
                  run.final_contact_stress.x() * 1e-3, run.final_contact_stress.y() * 1e-3,
                  run.final_contact_stress.z() * 1e-3);
      runs.push_back(std::move(run));
    }
    const labtest::LabtestResult result = labtest::analyse(lt, std::move(runs));
    std::printf("properties (%s):\n%s", kind.c_str(), labtest::format_properties(result).c_str());
    if (result.max_inertial_number > lt.inertial_number_limit)
      std::fprintf(stderr,
                   "soil_dem labtest: warning: the inertial number reached %.3g, above the limit %.3g: the"
                   " curves include inertial effects\n",
                   result.max_inertial_number, lt.inertial_number_limit);
    for (const std::string& f : labtest::write_results(out_dir, result)) std::printf("  wrote %s\n", f.c_str());
    std::printf("  wall time %.1f s (consolidation and loading of every pressure)\n", wall_total);
    return 0;
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "\nsoil_dem labtest: stopped: %s\n", e.what());
    return kExitStopped;
  } catch (const Error& e) {
    std::fprintf(stderr, "soil_dem labtest: error: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace soil_dem::cli
