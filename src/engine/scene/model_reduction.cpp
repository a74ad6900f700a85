// Softening and coarse graining applied to a typed scene (scene/model_reduction.h).
#include "soil_dem/scene/model_reduction.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <variant>

#include "soil_dem/core/types.h"
#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/scene/scene_config.h"

namespace soil_dem::scene {
namespace {

// The measured column: docs/speed-accuracy.md, "Presets", gives the runs behind each figure.
const PresetKnobs kAccurate{0.25, 1, 1, 0, false, 0.2,
                            "the reference. Full-size reference dig (1 thread, 2026-12-22): about 6,500 s of CPU; its"
                            " noise floor (a 1e-7 change of the step) 0.1 % in draft RMS, 0.0 % in fill, 5 % in draft"
                            " peak. Small dig: a second seed differs by 8 % in draft RMS, 0.5 % in fill"};
const PresetKnobs kBalanced{0.35, 4, 1, 0, true, 0.5,
                            "reference dig (1 thread, 2026-12-22): 5.4x less CPU than accurate; draft RMS -7.5 %,"
                            " draft peak -8.8 %, fill -3.6 %, work -8.0 %"};
const PresetKnobs kInteractive{0.35, 4, 1, 3500, true, 0.5,
                               "reference dig (111,730 grains kept as 3,527, 1 thread, 2026-12-22): about 410x less CPU"
                               " than accurate; draft RMS +58 %, draft peak +72 %, fill +30 %, work +61 % (coarse graining's"
                               " cost); through the node at 2 threads a real-time factor of 1.27. Small dig through the node:"
                               " 3.5x faster, draft mean -16 %, fill +1 %"};
const PresetKnobs kNone{0.2, 1, 1, 0, false, 0.2, ""};

[[noreturn]] void refuse(const SceneConfig& scene, const std::string& key, const std::string& message) {
  throw Error(scene.source + ": " + key + ": " + message);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void coarse_grain_sources(SceneConfig& scene, double f) {
  // Counts keep the solid volume: a grain f times larger replaces f^3 grains (f^2 discs in plane
  // strain, where the bed is one grain thick).
  const double per_grain = std::pow(f, scene.simulation.plane_strain ? 2 : 3);
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    const std::string key = "particles." + std::to_string(k);
    std::visit(
        [&](auto& src) {
          using T = std::decay_t<decltype(src)>;
          if constexpr (std::is_same_v<T, RandomParticles>) {
            std::visit(
                [&](auto& g) {
                  using G = std::decay_t<decltype(g)>;
                  if constexpr (std::is_same_v<G, UniformGrading>) {
                    g.min_diameter *= f;
                    g.max_diameter *= f;
                  } else {
                    for (SievePoint& p : g.points) p.diameter *= f;
                  }
                },
                src.grading);
            if (src.count) *src.count = std::max(1L, std::lround(static_cast<double>(*src.count) / per_grain));
          } else if constexpr (std::is_same_v<T, ClumpParticles>) {
            src.scale *= f;
            src.count = std::max(1L, std::lround(static_cast<double>(src.count) / per_grain));
          } else if constexpr (std::is_same_v<T, LatticeParticles>) {
            if (src.counts)
              refuse(scene, key + ".lattice.counts",
                     "coarse graining (simulation.coarse_graining " + number(f) +
                         ") needs the lattice to fill its region; a fixed cell count would change the bed's size");
            src.radius *= f;
            src.spacing *= f;
            src.jitter *= f;
          } else {
            refuse(scene, key,
                   "coarse graining (simulation.coarse_graining " + number(f) +
                       ") applies to generated grains (random, lattice, clumps), not to spheres placed one by one");
          }
        },
        scene.particles[k]);
  }
}

}  // namespace

const PresetKnobs& preset_knobs(Preset preset) {
  switch (preset) {
    case Preset::accurate: return kAccurate;
    case Preset::balanced: return kBalanced;
    case Preset::interactive: return kInteractive;
    case Preset::none: break;
  }
  return kNone;
}

const char* preset_name(Preset preset) {
  switch (preset) {
    case Preset::accurate: return "accurate";
    case Preset::balanced: return "balanced";
    case Preset::interactive: return "interactive";
    case Preset::none: break;
  }
  return "none";
}

namespace {

// What keeps the scene from being coarse-grained ("" when nothing): the key and the reason.
std::string coarse_graining_obstacle(const SceneConfig& scene) {
  if (!scene.bed_file.empty()) return "particles.from_file: a saved bed cannot be resized";
  for (std::size_t k = 0; k < scene.interactions.size(); ++k) {
    const InteractionConfig& ic = scene.interactions[k];
    const std::string key = "interactions." + std::to_string(k);
    if (ic.bond) return key + ".bond: bonded grains have no scale law yet";
    if (ic.cohesion.model != CohesionModel::none) return key + ".cohesion: cohesion has no scale law yet";
  }
  for (std::size_t k = 0; k < scene.particles.size(); ++k) {
    const std::string key = "particles." + std::to_string(k);
    if (std::holds_alternative<ExplicitParticles>(scene.particles[k]))
      return key + ": spheres placed one by one are not generated";
    if (const auto* lat = std::get_if<LatticeParticles>(&scene.particles[k]); lat && lat->counts)
      return key + ".lattice.counts: a fixed cell count would change the bed's size";
  }
  return "";
}

void resolve_grain_budget(SceneConfig& scene) {
  SimulationConfig& sim = scene.simulation;
  if (sim.grain_budget <= 0) return;
  // A bed's count is in its file; a budget cannot resize it whatever the count.
  const double f = scene.bed_file.empty() ? coarse_graining_for_budget(scene, sim.grain_budget) : 0.0;
  if (f == 1) return;
  const std::string obstacle = coarse_graining_obstacle(scene);
  if (obstacle.empty()) {
    sim.coarse_graining = f;
    return;
  }
  const std::string what = "a grain budget of " + std::to_string(sim.grain_budget) + " grains" +
                           (f > 0 ? " (coarse graining " + number(f) + ")" : std::string());
  if (!sim.grain_budget_from_preset) refuse(scene, "simulation.grain_budget", what + " cannot apply: " + obstacle);
  sim.preset_note += std::string("preset ") + preset_name(sim.preset) + ": " + what + " not applied: " + obstacle + "\n";
}

}  // namespace

double coarse_graining_for_budget(const SceneConfig& scene, long budget) {
  const double n = expected_particle_count(scene);
  if (budget <= 0 || n <= static_cast<double>(budget)) return 1.0;
  const double f = std::pow(n / static_cast<double>(budget), scene.simulation.plane_strain ? 0.5 : 1.0 / 3.0);
  // Rounded up to three digits, so that the count stays within the budget and the printed
  // factor is the one used.
  return std::min(5.0, std::ceil(f * 1000.0) / 1000.0);
}

void apply_model_reduction(SceneConfig& scene) {
  resolve_grain_budget(scene);
  const double s = scene.simulation.softening, f = scene.simulation.coarse_graining;
  if (s == 1 && f == 1) return;
  for (std::size_t k = 0; k < scene.interactions.size(); ++k) {
    const InteractionConfig& ic = scene.interactions[k];
    const std::string key = "interactions." + std::to_string(k);
    // A bond's strength is a stress at a strain the bond's own stiffness sets: no factor on the
    // contacts alone keeps a cemented soil's strength, and its scale law with grain size is open.
    if (ic.bond)
      refuse(scene, key + ".bond",
             "simulation.softening and simulation.coarse_graining have no scale law for bonded grains yet;"
             " set them to 1 (or drop simulation.preset) for this scene");
    // Capillary and Luding pull-off forces scale with the grain, the stress they carry with its
    // square: coarse graining would weaken the soil by 1 / f.
    if (f != 1 && ic.cohesion.model != CohesionModel::none)
      refuse(scene, key + ".cohesion",
             "simulation.coarse_graining " + number(f) +
                 " has no scale law for cohesion yet (the cohesive stress would fall as 1 / f); set it to 1");
  }
  if (f != 1) {
    if (!scene.bed_file.empty())
      refuse(scene, "particles.from_file",
             "simulation.coarse_graining " + number(f) + " cannot resize a saved bed; set it to 1");
    coarse_grain_sources(scene, f);
    // The settling threshold is a kinetic energy per grain: a grain f times larger moving alike
    // holds f^3 times more.
    scene.deposition.kinetic_energy_per_particle *= f * f * f;
  }
  // A linear spring k ~ f keeps k / (p d); the E-based laws scale with the grain by themselves.
  const double linear = f / s;
  for (InteractionConfig& ic : scene.interactions) {
    if (ic.normal == NormalLaw::linear) {
      ic.normal_stiffness *= linear;
      ic.tangential_stiffness *= linear;
    }
    // Luding's law is linear in its three stiffnesses, so dividing all three by s only stretches
    // the overlaps: the same loads give the same forces, s times deeper.
    ic.cohesion.unloading_stiffness *= linear;
    ic.cohesion.cohesive_stiffness *= linear;
  }
  for (MaterialConfig& m : scene.materials) m.youngs_modulus /= s;
}

std::string describe_model_reduction(const SceneConfig& scene) {
  const SimulationConfig& sim = scene.simulation;
  std::string out;
  if (sim.preset != Preset::none) {
    const PresetKnobs& k = preset_knobs(sim.preset);
    out += std::string("preset           ") + preset_name(sim.preset) + ": time step " + number(k.fraction_of_critical) +
           " of critical, softening " + number(k.softening) +
           (k.grain_budget > 0 ? ", at most " + std::to_string(k.grain_budget) + " grains (coarse graining)"
                               : ", coarse graining " + number(k.coarse_graining)) +
           (k.sleep ? ", sleeping grains in digs" : "") + ", neighbour skin " + number(k.skin_fraction) +
           " of the smallest radius (explicit keys win); measured: " + k.measured + "\n";
  }
  if (!sim.preset_note.empty()) out += sim.preset_note;
  if (sim.grain_budget > 0 && scene.bed_file.empty() && sim.preset_note.find("grain budget") == std::string::npos)
    out += "grain budget     " + std::to_string(sim.grain_budget) + " grains: " +
           (sim.coarse_graining != 1 ? "coarse graining " + number(sim.coarse_graining) + " of about " +
                                           number(expected_particle_count(scene) *
                                                  std::pow(sim.coarse_graining, sim.plane_strain ? 2 : 3)) +
                                           " grains"
                                     : std::string("the scene fits, nothing changed")) +
           "\n";
  if (sim.softening != 1)
    out += "softening        contact stiffnesses divided by " + number(sim.softening) + "\n";
  if (sim.coarse_graining != 1)
    out += "coarse graining  grain diameters x " + number(sim.coarse_graining) + ", linear stiffness x " +
           number(sim.coarse_graining) + ", counts / " +
           number(std::pow(sim.coarse_graining, sim.plane_strain ? 2 : 3)) + "\n";
  return out;
}

}  // namespace soil_dem::scene
