// soil_dem check: validate a scene and print the figures derived from it, without running it.
#include <cmath>
#include <cstdio>

#include "commands.h"
#include "options.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/scene/model_reduction.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem::cli {

int check_command(const std::vector<std::string>& raw) {
  ParsedArgs args;
  try {
    args = parse_args(raw, {"set"});
    if (args.positional.size() != 1) throw std::invalid_argument("check needs exactly one SCENE.yaml");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "soil_dem check: %s\n", e.what());
    return kExitUsage;
  }
  try {
    const scene::SceneConfig cfg = scene::load_scene_file(
        args.positional[0], args.has("set") ? args.options.at("set") : std::vector<std::string>{});
    RunOptions opt;
    opt.threads = 1;
    const Simulation sim(cfg, opt);
    const TimeStepReport& ts = sim.time_step();
    const double steps = std::ceil(cfg.simulation.duration / sim.dt() - 0.5);
    double r_min = 1e300, r_max = 0;
    for (double r : sim.particles().radius) {
      r_min = std::min(r_min, r);
      r_max = std::max(r_max, r);
    }
    std::printf("scene            %s (%s): valid\n", cfg.name.c_str(), cfg.source.c_str());
    std::printf("particles        %zu, radius %.4g - %.4g m (size ratio 1:%.3g)\n",
                sim.particles().size(), r_min, r_max, r_max / r_min);
    std::printf("walls            %zu\n", sim.walls().size());
    std::printf("%s", scene::describe_model_reduction(cfg).c_str());
    std::printf("rayleigh time    %.4g s (%s)\n", ts.rayleigh, ts.rayleigh_source.empty() ? "no E-based law" : ts.rayleigh_source.c_str());
    std::printf("stability limit  %.4g s (%s)\n", ts.stability, ts.stability_source.c_str());
    std::printf("contact time     %.4g s (shortest, at impact speed %.3g m/s)\n", ts.contact_time, ts.velocity_scale);
    std::printf("critical dt      %.4g s, set by the %s\n", ts.critical, ts.critical_source.c_str());
    std::printf("dt               %.4g s = %.3g of critical; %.1f steps per contact%s\n", sim.dt(),
                sim.dt() / ts.critical, ts.contact_time / sim.dt(), ts.unstable ? " (UNSTABLE, allowed)" : "");
    std::printf("steps            %.0f for %.6g s\n", steps, cfg.simulation.duration);
    std::printf("neighbour skin   %.4g m, %zu list entries\n", sim.neighbors().skin, sim.neighbors().entries());
    if (const scene::SleepConfig& sl = cfg.simulation.sleep; sl.enabled)
      std::printf("sleeping grains  in the dig: at rest below %.4g m/s for %.4g s, %.4g m beyond the tools' spheres;"
                  " woken by a touch faster than %.4g m/s%s (docs/speed-accuracy.md#sleeping-grains)\n",
                  sl.speed, sl.rest_time, sl.tool_clearance, sl.wake_speed,
                  sl.balance_interval > 0 ? ", or by a load change in the balance check" : "");
    std::printf("memory estimate  %.1f MB (%.0f B per particle)\n", sim.memory_bytes() / 1e6,
                static_cast<double>(sim.memory_bytes()) / std::max<std::size_t>(1, sim.particles().size()));
    std::printf("contact kernel   %s (%d history doubles per contact)\n", sim.contact_law_name().c_str(),
                sim.neighbors().history_stride);
    for (const auto& ic : cfg.interactions) {
      MaterialId a = 0, b = 0;
      for (std::size_t m = 0; m < cfg.materials.size(); ++m) {
        if (cfg.materials[m].name == ic.material_a) a = static_cast<MaterialId>(m);
        if (cfg.materials[m].name == ic.material_b) b = static_cast<MaterialId>(m);
      }
      std::printf("  %s-%s: %s\n", ic.material_a.c_str(), ic.material_b.c_str(),
                  describe_pair(sim.pairs()(a, b)).c_str());
    }
    if (sim.bonds().created > 0)
      std::printf("parallel bonds   %ld\n", sim.bonds().created);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "soil_dem check: error: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace soil_dem::cli
