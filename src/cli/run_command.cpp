// soil_dem run: load a scene, optionally deposit it under gravity, step it to its duration while
// writing the requested outputs, and print a summary.
#include <cstdio>
#include <memory>

#include <cmath>

#include "commands.h"
#include "dig_report.h"
#include "options.h"
#include "progress.h"
#include "soil_dem/core/simulation.h"
#include "soil_dem/generate/bed_preparation.h"
#include "soil_dem/io/output_set.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem::cli {

namespace {

bool needs_dissipation(const scene::OutputConfig& out) {
  if (!out.timeseries) return false;
  for (auto q : out.timeseries->quantities) {
    if (q == scene::SeriesQuantity::damping_dissipation ||
        q == scene::SeriesQuantity::friction_dissipation ||
        q == scene::SeriesQuantity::energy_balance)
      return true;
  }
  return false;
}

void print_summary(const Simulation& sim, double wall, const io::OutputSet* outputs, const DigReport& dig) {
  const EnergyReport e = sim.energies();
  const ContactStats cs = sim.contact_stats();
  const double pss = wall > 0 ? static_cast<double>(sim.particles().size()) * sim.step_count() / wall : 0;
  std::printf("summary:\n");
  std::printf("  particles        %zu (removed after leaving the domain: %ld)\n",
              sim.particles().size() - sim.removed_particles(), sim.removed_particles());
  std::printf("  simulated        %.6g s in %ld steps of %.4g s (%.3g of critical %.4g s)\n",
              sim.time(), sim.step_count(), sim.dt(), sim.dt() / sim.time_step().critical,
              sim.time_step().critical);
  std::printf("  wall time        %.2f s, %.3g particle-steps/s, %d threads\n", wall, pss, sim.threads());
  std::printf("  kinetic energy   %.6g J (rotational %.3g J)\n", e.kinetic(), e.kinetic_rotational);
  std::printf("  contacts         %ld particle-particle, %ld wall; coordination %.3f; max overlap/R* %.3g\n",
              cs.contacts, cs.wall_contacts, cs.coordination, cs.max_overlap_ratio);
  // The bond set's own totals: for a bed that brought its bonds they include the saved run's.
  if (sim.bonds().created > 0)
    std::printf("  bonds            %ld made, %ld broken (%.5g J released), %zu intact\n", sim.bonds().created,
                sim.bonds().broken, sim.bonds().released_energy, sim.bonds().bonds.size());
  for (const auto& w : sim.walls())
    std::printf("  wall %-12s force (%.5g, %.5g, %.5g) N\n", w.name.c_str(), w.force.x(), w.force.y(),
                w.force.z());
  for (std::size_t k = 0; k < sim.tools().size(); ++k) {
    const ToolBody& t = sim.tools()[k];
    const tool::FillResult fill = sim.tool_fill(k);
    std::printf("  tool %-12s force (%.5g, %.5g, %.5g) N, work %.5g J, fill %ld particles %.4g kg %.4g m3\n",
                t.name().c_str(), t.force_world.x(), t.force_world.y(), t.force_world.z(), t.work, fill.count,
                fill.mass, fill.solid_volume);
    if (k < dig.tool_count()) {
      const DraftStats& d = dig.draft(k);
      std::printf("    draft force    peak %.5g N at t = %.4g s, mean %.5g N over %ld of %ld steps in contact"
                  " (horizontal force magnitude)\n",
                  d.peak_N, d.peak_time_s, d.mean_N(), d.contact_steps, d.steps);
    }
    std::printf("    final fill     %ld particles, %.5g kg, solid volume %.5g m3; bulk volume %.5g m3"
                " (%.3g of struck, %.3g of heaped capacity)\n",
                fill.count, fill.mass, fill.solid_volume, fill.bulk_volume, fill.ratio_struck, fill.ratio_heaped);
    const double epv = energy_per_volume(t.work, fill.solid_volume);
    if (std::isfinite(epv))
      std::printf("    energy         work %.5g J, per excavated solid volume %.5g J/m3 (%.4g kJ/m3)\n", t.work,
                  epv, epv * 1e-3);
    else
      std::printf("    energy         work %.5g J, per excavated solid volume: n/a (empty fill)\n", t.work);
  }
  if (outputs)
    for (const auto& f : outputs->files()) std::printf("  wrote            %s\n", f.c_str());
}

}  // namespace

int run_command(const std::vector<std::string>& raw) {
  ParsedArgs args;
  try {
    args = parse_args(raw, {"out", "set", "threads", "save-bed"});
    if (args.positional.size() != 1) throw std::invalid_argument("run needs exactly one SCENE.yaml");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "soil_dem run: %s\n", e.what());
    return kExitUsage;
  }
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<io::OutputSet> outputs;
  try {
    const scene::SceneConfig cfg = scene::load_scene_file(
        args.positional[0], args.has("set") ? args.options.at("set") : std::vector<std::string>{});
    RunOptions opt;
    opt.threads = static_cast<int>(args.integer("threads", 0, 0));
    opt.track_dissipation = needs_dissipation(cfg.outputs);
    sim = std::make_unique<Simulation>(cfg, opt);
    std::printf("scene %s: %zu particles, %zu walls, %zu tools, dt %.4g s (critical %.4g s: %s), %d threads\n",
                cfg.name.c_str(), sim->particles().size(), sim->walls().size(), sim->tools().size(), sim->dt(),
                sim->time_step().critical, sim->time_step().critical_source.c_str(), sim->threads());
    std::fputs(prepare_bed(*sim, cfg).summary.c_str(), stdout);
    const std::string out_dir = args.value("out", "out/" + (cfg.name.empty() ? "run" : cfg.name));
    outputs = std::make_unique<io::OutputSet>(cfg.outputs, out_dir, *sim);
    outputs->on_step(*sim);
    Progress progress(cfg.simulation.duration, stderr);
    DigReport dig(sim->tools().size());
    while (sim->time() < cfg.simulation.duration - 0.5 * sim->dt()) {
      sim->step();
      for (std::size_t k = 0; k < sim->tools().size(); ++k)
        dig.sample(k, sim->tools()[k].force_world, sim->tools()[k].contacts.size(), sim->time());
      outputs->on_step(*sim);
      progress.update(sim->time(), sim->step_count());
    }
    outputs->finish(*sim);
    progress.done(sim->time(), sim->step_count());
    print_summary(*sim, progress.wall_seconds(), outputs.get(), dig);
    if (args.has("save-bed")) {
      // The end state with its contact history: `particles: {from_file: ...}` continues from it.
      const std::string bed = args.value("save-bed", "");
      sim->save_bed(bed);
      std::printf("  saved bed        %s (%zu particles)\n", bed.c_str(), sim->particles().size());
    }
    return 0;
  } catch (const SimulationError& e) {
    // The outputs keep what was written before the guard fired; the bad state is not written.
    outputs.reset();
    std::fprintf(stderr, "\nsoil_dem run: stopped: %s\n", e.what());
    return kExitStopped;
  } catch (const Error& e) {
    outputs.reset();
    std::fprintf(stderr, "soil_dem run: error: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace soil_dem::cli
