// soil_dem bench settle: the standard throughput benchmark shared with the peer engines (outside
// this repository; bench/compare_peers.sh runs both): settle from a loose lattice, then time a
// window on the dense bed. Prints one key=value line.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <random>
#include <variant>

#include "commands.h"
#include "options.h"
#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/scene/builtin_scenes.h"

namespace soil_dem::cli {
namespace {

// --shuffle SEED: the same lattice stored in random order (explicit spheres keep the order given),
// to measure what memory order costs the pair pass (README, "Particle order").
void shuffle_lattice(scene::SceneConfig& cfg, unsigned long seed) {
  ParticleState lattice;
  generate_particles(cfg, lattice);
  std::vector<std::size_t> order(lattice.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  scene::ExplicitParticles shuffled;
  shuffled.material = std::get<scene::LatticeParticles>(cfg.particles.front()).material;
  for (std::size_t k : order) {
    scene::ExplicitSphere s;
    const Vec3& x = lattice.position[k];
    s.position = {x.x(), x.y(), x.z()};
    s.radius = lattice.radius[k];
    shuffled.spheres.push_back(s);
  }
  cfg.particles = {shuffled};
}

}  // namespace

int bench_command(const std::vector<std::string>& raw) {
  ParsedArgs args;
  long n = 0, steps = 0, window = 0, threads = 0;
  try {
    args = parse_args(raw, {"particles", "steps", "window", "threads", "skin", "shuffle"});
    if (args.positional.size() != 1 || args.positional[0] != "settle")
      throw std::invalid_argument("the benchmark is named: soil_dem bench settle [...]");
    n = args.integer("particles", 10000, 1);
    steps = args.integer("steps", 4000, 0);
    window = args.integer("window", 1000, 1);
    threads = args.integer("threads", 1, 1);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "soil_dem bench: %s\n", e.what());
    return kExitUsage;
  }
  try {
    scene::SettleSpec spec;
    spec.particles = n;
    scene::SceneConfig cfg = scene::settle_scene(spec);
    if (args.has("skin")) cfg.simulation.skin = std::stod(args.value("skin", "0"));
    if (args.has("shuffle")) shuffle_lattice(cfg, static_cast<unsigned long>(args.integer("shuffle", 1, 0)));
    RunOptions opt;
    opt.threads = static_cast<int>(threads);
    opt.track_dissipation = false;
    using clock = std::chrono::steady_clock;
    const auto t0 = clock::now();
    Simulation sim(cfg, opt);
    const auto t1 = clock::now();
    for (long s = 0; s < steps; ++s) sim.step();
    const auto t2 = clock::now();
    const long builds_before = sim.neighbors().builds;
    for (long s = 0; s < window; ++s) sim.step();
    const auto t3 = clock::now();
    const double setup = std::chrono::duration<double>(t1 - t0).count();
    const double settle = std::chrono::duration<double>(t2 - t1).count();
    const double win = std::chrono::duration<double>(t3 - t2).count();
    const double np = static_cast<double>(sim.particles().size());
    const ContactStats cs = sim.contact_stats();
    double z_sum = 0;
    for (const auto& x : sim.particles().position) z_sum += x.z();
    std::printf("bench=settle N=%zu threads=%d steps=%ld window=%ld setup_s=%.3f settle_s=%.3f "
                "pss_settle=%.4g win_s=%.3f pss_win=%.4g Z=%.3f h_bed_m=%.4f rebuilds_win=%ld "
                "ke_J=%.3g mem_B_per_particle=%.0f\n",
                sim.particles().size(), sim.threads(), steps, window, setup, settle,
                settle > 0 ? np * steps / settle : 0.0, win, np * window / win, cs.coordination,
                2.0 * z_sum / np, sim.neighbors().builds - builds_before, sim.energies().kinetic() / np,
                static_cast<double>(sim.memory_bytes()) / np);
    return 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "soil_dem bench: error: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace soil_dem::cli
