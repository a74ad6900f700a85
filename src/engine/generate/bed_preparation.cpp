#include "soil_dem/generate/bed_preparation.h"

#include <cstdarg>
#include <cstdio>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/sample_preparation.h"

namespace soil_dem {

namespace {

void append(std::string& out, const char* format, ...) {
  char buf[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  out += buf;
}

}  // namespace

BedPreparationResult prepare_bed(Simulation& sim, const scene::SceneConfig& cfg) {
  BedPreparationResult r;
  if (cfg.preparation.undercompaction) {
    const auto& uc = *cfg.preparation.undercompaction;
    const UndercompactionReport rep = prepare_undercompaction(sim, uc, cfg.deposition);
    r.method = "undercompaction";
    r.simulated_time = rep.preparation_time + rep.settle_time;
    append(r.summary,
           "preparation: undercompaction in %zu layers (%.4g s), settled in %.4g s: porosity %.4f"
           " (target %.4f) in [%.4g %.4g %.4g] - [%.4g %.4g %.4g] m, whole sample %.4f; layer spread %.4f\n",
           rep.layers.size(), rep.preparation_time, rep.settle_time, rep.final_porosity, uc.target_porosity,
           rep.region_min.x(), rep.region_min.y(), rep.region_min.z(), rep.region_max.x(), rep.region_max.y(),
           rep.region_max.z(), rep.bulk_porosity, rep.layer_spread);
    for (std::size_t k = 0; k < rep.layers.size(); ++k) {
      const UndercompactionLayer& L = rep.layers[k];
      append(r.summary,
             "  layer %zu: %ld particles, loose top %.4g m -> %.4g m in %.4g s, held %.4g s, freed in %.4g s;"
             " porosity in z [%.4g, %.4g] m: %.4f placed, %.4f final\n",
             k + 1, L.particles, L.loose_top, L.target_top, L.compression_time, L.hold_time, L.decompression_time,
             L.band_min, L.band_max, L.placed_porosity, L.final_porosity);
    }
  } else if (cfg.preparation.enabled) {
    const PreparationReport rep = prepare_sample(sim, cfg.preparation.radius_expansion, cfg.deposition);
    r.method = "radius expansion";
    r.simulated_time = rep.expansion_time + rep.settle_time;
    append(r.summary,
           "preparation: radius expansion in %ld stages (radii x %.4g, %.4g s), porosity %.4f -> %.4f;"
           " settled in %.4g s: porosity %.4f (target %.4f) in [%.4g %.4g %.4g] - [%.4g %.4g %.4g] m\n",
           rep.stages, rep.radius_scale, rep.expansion_time, rep.initial_porosity, rep.expanded_porosity,
           rep.settle_time, rep.final_porosity, cfg.preparation.radius_expansion.target_porosity,
           rep.region_min.x(), rep.region_min.y(), rep.region_min.z(), rep.region_max.x(), rep.region_max.y(),
           rep.region_max.z());
  } else if (cfg.deposition.enabled) {
    r.method = "deposition";
    r.simulated_time = sim.deposit(cfg.deposition);
    append(r.summary, "deposition: settled in %.4g s (mean kinetic energy %.3g J per particle)\n", r.simulated_time,
           sim.energies().kinetic() / static_cast<double>(sim.particles().size()));
  }
  return r;
}

}  // namespace soil_dem
