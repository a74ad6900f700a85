// soil_dem run: load a scene, optionally deposit it under gravity, step it to its duration while
// writing the requested outputs, and print a summary.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <cmath>

#include "commands.h"
#include "options.h"
#include "progress.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/bed_preparation.h"
#include "soil_dem/io/checkpoint.h"
#include "soil_dem/io/dig_summary.h"
#include "soil_dem/io/output_set.h"
#include "soil_dem/metrics/dig_metrics.h"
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

void print_summary(const Simulation& sim, double wall, long steps_run, const io::OutputSet* outputs,
                   const std::vector<metrics::DigFigures>& dig) {
  const EnergyReport e = sim.energies();
  const ContactStats cs = sim.contact_stats();
  const double pss = wall > 0 ? static_cast<double>(sim.particles().size()) * steps_run / wall : 0;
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
  if (const SleepState& sl = sim.state().sleep; sl.steps > 0) {
    const double n = static_cast<double>(sim.particles().size() - sim.removed_particles());
    std::printf("  sleeping grains  %.1f %% of the grains asleep on average over %ld steps (%ld now); %ld put to"
                " sleep, %ld woken; %.4g J taken out\n",
                n > 0 ? 100.0 * sl.asleep_steps / (n * static_cast<double>(sl.steps)) : 0.0, sl.steps, sl.asleep,
                sl.sleeps, sl.wakes, sim.state().ledger.sleep);
  }
  // The bond set's own totals: for a bed that brought its bonds they include the saved run's.
  if (sim.bonds().created > 0)
    std::printf("  bonds            %ld made, %ld broken (%.5g J released), %zu intact\n", sim.bonds().created,
                sim.bonds().broken, sim.bonds().released_energy, sim.bonds().bonds.size());
  for (const auto& w : sim.walls())
    std::printf("  wall %-12s force (%.5g, %.5g, %.5g) N\n", w.name.c_str(), w.force.x(), w.force.y(),
                w.force.z());
  for (std::size_t k = 0; k < sim.tools().size(); ++k) {
    const ToolBody& t = sim.tools()[k];
    const metrics::DigFigures& d = dig.at(k);
    std::printf("  tool %-12s force (%.5g, %.5g, %.5g) N, work %.5g J, fill %ld particles %.4g kg %.4g m3\n",
                t.name().c_str(), t.force_world.x(), t.force_world.y(), t.force_world.z(), t.work, d.fill_count,
                d.fill_mass_kg, d.fill_solid_volume_m3);
    std::printf("    draft force    (horizontal force of the soil on the tool) peak per step %.5g N at t = %.4g s;"
                " peak of %.3g s means %.5g N at t = %.4g s; mean in the soil %.5g N over %.4g s\n",
                d.draft_peak_step_N, d.draft_peak_step_time_s, d.draft_interval_s, d.draft_peak_interval_N,
                d.draft_peak_interval_time_s, d.draft_mean_in_soil_N, d.time_in_soil_s);
    std::printf("    vertical force peak per step %.5g N\n", d.vertical_peak_step_N);
    std::printf("    final fill     %ld particles, %.5g kg, solid volume %.5g m3; bulk volume %.5g m3"
                " (%.3g of struck, %.3g of heaped capacity)\n",
                d.fill_count, d.fill_mass_kg, d.fill_solid_volume_m3, d.fill_bulk_volume_m3, d.fill_ratio_struck,
                d.fill_ratio_heaped);
    if (std::isfinite(d.energy_per_solid_volume_J_m3))
      std::printf("    energy         work %.5g J, per excavated solid volume %.5g J/m3 (%.4g kJ/m3)\n", t.work,
                  d.energy_per_solid_volume_J_m3, d.energy_per_solid_volume_J_m3 * 1e-3);
    else
      std::printf("    energy         work %.5g J, per excavated solid volume: n/a (empty fill)\n", t.work);
  }
  if (outputs)
    for (const auto& f : outputs->files()) std::printf("  wrote            %s\n", f.c_str());
}

// The checkpoint `--resume` reads: the scene's outputs.checkpoint in the run's output folder,
// refused unless it was written by this scene file with these overrides.
io::Checkpoint open_checkpoint(scene::SceneConfig& cfg, const std::string& scene_path, const std::string& out_dir,
                               const std::vector<std::string>& overrides) {
  if (!cfg.outputs.checkpoint)
    throw Error(cfg.source + ": --resume needs outputs.checkpoint: this scene writes no checkpoint to resume from");
  const std::string path =
      (std::filesystem::path(out_dir) / cfg.outputs.checkpoint->file).lexically_normal().string();
  io::Checkpoint c = io::read_checkpoint(path);
  if (c.origin.scene_hash != io::file_hash(scene_path))
    throw Error(path + ": written by another version of the scene file (" + c.origin.scene_source + " then, " +
                scene_path + " now): a changed scene would continue a run that never was; resume with the "
                "scene that wrote it, or start afresh");
  if (c.origin.overrides != overrides) {
    std::string then;
    for (const auto& o : c.origin.overrides) then += " --set " + o;
    throw Error(path + ": written with other overrides (" + (then.empty() ? std::string(" none") : then) +
                "); resume with the same --set options");
  }
  // The bed part of the checkpoint brings the particles, their contact history, clumps and bonds.
  cfg.bed_file = path;
  return c;
}

}  // namespace

int run_command(const std::vector<std::string>& raw) {
  ParsedArgs args;
  try {
    args = parse_args(raw, {"out", "set", "threads", "save-bed"}, {"resume"});
    if (args.positional.size() != 1) throw std::invalid_argument("run needs exactly one SCENE.yaml");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "soil_dem run: %s\n", e.what());
    return kExitUsage;
  }
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<io::OutputSet> outputs;
  try {
    const std::string& scene_path = args.positional[0];
    const std::vector<std::string> overrides = args.has("set") ? args.options.at("set") : std::vector<std::string>{};
    scene::SceneConfig cfg = scene::load_scene_file(scene_path, overrides);
    const std::string out_dir = args.value("out", "out/" + (cfg.name.empty() ? "run" : cfg.name));
    const bool resume = args.has("resume");
    std::optional<io::Checkpoint> checkpoint;
    if (resume) checkpoint = open_checkpoint(cfg, scene_path, out_dir, overrides);
    RunOptions opt;
    opt.threads = static_cast<int>(args.integer("threads", 0, 0));
    opt.track_dissipation = needs_dissipation(cfg.outputs);
    opt.continue_bed_time_step = resume;
    // The preparation runs for minutes on large beds: show it (stderr, as the main progress bar).
    auto phases = std::make_shared<PhasePrinter>(stderr);
    opt.progress = [phases](const PhaseProgress& p) { return (*phases)(p); };
    sim = std::make_unique<Simulation>(cfg, opt);
    std::printf("scene %s: %zu particles, %zu walls, %zu tools, dt %.4g s (critical %.4g s: %s), %d threads\n",
                cfg.name.c_str(), sim->particles().size(), sim->walls().size(), sim->tools().size(), sim->dt(),
                sim->time_step().critical, sim->time_step().critical_source.c_str(), sim->threads());
    std::vector<metrics::DigMetrics> dig(sim->tools().size());
    if (resume) {
      if (sim->dt() != checkpoint->dt)
        throw Error(cfg.source + ": resume: the time step would be " + std::to_string(sim->dt()) +
                    " s, the checkpoint's run had " + std::to_string(checkpoint->dt) +
                    " s; set simulation.time_step.dt to it to resume");
      if (checkpoint->dig.size() != dig.size())
        throw Error(cfg.source + ": resume: the checkpoint has dig figures of " + std::to_string(checkpoint->dig.size()) +
                    " tools, the scene " + std::to_string(dig.size()));
      sim->resume(checkpoint->run);
      for (std::size_t k = 0; k < dig.size(); ++k) dig[k].restore(checkpoint->dig[k]);
      std::printf("resumed from %s at t = %.6g s (step %ld)\n", cfg.bed_file.c_str(), sim->time(), sim->step_count());
      if (checkpoint->origin.threads != sim->threads())
        std::fprintf(stderr,
                     "soil_dem run: warning: resumed at %d threads, the checkpoint's run had %d: it goes on "
                     "correctly but not bit for bit as that run would have\n",
                     sim->threads(), checkpoint->origin.threads);
      outputs = std::make_unique<io::OutputSet>(cfg.outputs, out_dir, *sim, checkpoint->outputs);
    } else {
      const BedPreparationResult prepared = prepare_bed(*sim, cfg);
      phases->done();
      std::fputs(prepared.summary.c_str(), stdout);
      outputs = std::make_unique<io::OutputSet>(cfg.outputs, out_dir, *sim);
      outputs->on_step(*sim);
    }
    const io::CheckpointOrigin origin{scene_path, io::file_hash(scene_path), overrides, sim->threads()};
    const long first_step = sim->step_count();
    Progress progress(cfg.simulation.duration, stderr);
    while (sim->time() < cfg.simulation.duration - 0.5 * sim->dt()) {
      sim->step();
      for (std::size_t k = 0; k < sim->tools().size(); ++k)
        dig[k].sample(sim->time(), sim->dt(), sim->tools()[k].force_world, !sim->tools()[k].contacts.empty());
      outputs->on_step(*sim);
      if (outputs->checkpoint_due(*sim)) {
        outputs->checkpoint_written(*sim);
        io::write_checkpoint(outputs->checkpoint_path(), *sim, origin, outputs->resume_point(), dig);
      }
      progress.update(sim->time(), sim->step_count());
    }
    outputs->finish(*sim);
    progress.done(sim->time(), sim->step_count());
    std::vector<metrics::DigFigures> figures;
    std::vector<std::string> tool_names;
    for (std::size_t k = 0; k < sim->tools().size(); ++k) {
      figures.push_back(dig[k].figures(sim->tools()[k].work, sim->tool_fill(k)));
      tool_names.push_back(sim->tools()[k].name());
    }
    print_summary(*sim, progress.wall_seconds(), sim->step_count() - first_step, outputs.get(), figures);
    if (!figures.empty()) {
      const std::string path = out_dir + "/dig_summary.yaml";
      io::write_dig_summary(path, tool_names, figures);
      std::printf("  wrote            %s\n", path.c_str());
    }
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
