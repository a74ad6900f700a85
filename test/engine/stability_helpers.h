// Checks shared by the stability suite (issue 15 section 4; docs/stability.md): a case either
// stays physical (finite state, total energy bounded by what was in it at the start plus the work
// of walls and tools, overlaps below a stated fraction of the radius, no contact missed by the
// neighbour list), or is refused before it starts with an error naming the limit, or stops with
// the engine's SimulationError. Inline: included by several test files of one executable.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/neighbor/neighbor_list.h"
#include "test_scenes.h"

namespace soil_dem::stability {

inline RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  o.track_dissipation = true;
  return o;
}

inline bool all_finite(const ParticleState& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) continue;
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite() ||
        !p.angular_velocity[i].allFinite() || !p.force[i].allFinite() || !p.torque[i].allFinite())
      return false;
  }
  return true;
}

// Deepest overlap of any sphere, over its own radius (for a pair: over the smaller radius), with
// the pairs found by brute force, not through the neighbour list under test.
inline double max_overlap_over_radius(const Simulation& sim) {
  const ParticleState& p = sim.particles();
  double worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) continue;
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (!p.active(j)) continue;
      const double d = p.radius[i] + p.radius[j] - (p.position[j] - p.position[i]).norm();
      if (d > 0) worst = std::max(worst, d / std::min(p.radius[i], p.radius[j]));
    }
    for (const Wall& w : sim.walls()) {
      Vec3 n;
      const double g = w.gap(p.position[i], p.radius[i], n);
      if (g < 0) worst = std::max(worst, -g / p.radius[i]);
    }
  }
  for (const ToolBody& t : sim.tools())
    for (const ToolContact& c : t.contacts) worst = std::max(worst, c.overlap / p.radius[c.particle]);
  return worst;
}

// Touching pairs (brute force) that the neighbour list does not hold: a contact the force pass
// would miss. Empty when the list is complete.
inline std::vector<std::pair<std::size_t, std::size_t>> missed_contacts(const Simulation& sim) {
  const ParticleState& p = sim.particles();
  const NeighborList& nl = sim.neighbors();
  std::vector<std::pair<std::size_t, std::size_t>> missed;
  for (const auto& [i, j] : brute_force_pairs(p, 0.0)) {
    if (!p.moving(i) && !p.moving(j)) continue;
    const auto b = nl.j.begin() + nl.start[i], e = nl.j.begin() + nl.start[i + 1];
    if (!std::binary_search(b, e, j)) missed.emplace_back(i, j);
  }
  return missed;
}

// What a run did, sampled after every step.
struct CheckedRun {
  long steps = 0;
  bool finite = true;
  double max_overlap = 0;        // max over steps of max_overlap_over_radius
  double max_energy_excess = 0;  // max over steps of (total - total0 - wall work) / scale
  double final_energy_excess = 0;  // the same after the last step
  long missed = 0;               // touching pairs absent from the neighbour list, summed over steps
  double total0 = 0;             // J, at the start
  std::string error;             // the SimulationError that stopped the run, if one did
};

// Steps `steps` times (or until `stop` returns true after a step, or a SimulationError stops it). The energy excess is measured
// against `scale` (J): by default the larger of the initial total energy and the wall work.
// `check_list`: also compare the neighbour list with the brute-force pairs each step (O(n^2)).
inline CheckedRun run_checked(Simulation& sim, long steps, bool check_list = true,
                             const std::function<bool(const Simulation&)>& stop = {}) {
  CheckedRun r;
  const EnergyReport e0 = sim.energies();
  r.total0 = e0.total();
  const double work0 = e0.wall_work;
  for (long s = 0; s < steps; ++s) {
    try {
      sim.step();
    } catch (const SimulationError& ex) {
      r.error = ex.what();
      break;
    }
    ++r.steps;
    if (!all_finite(sim.particles())) {
      r.finite = false;
      break;
    }
    r.max_overlap = std::max(r.max_overlap, max_overlap_over_radius(sim));
    const EnergyReport e = sim.energies();
    const double input = e.wall_work - work0;
    const double scale = std::max({std::abs(r.total0), std::abs(input), 1e-300});
    r.final_energy_excess = (e.total() - r.total0 - input) / scale;
    r.max_energy_excess = std::max(r.max_energy_excess, r.final_energy_excess);
    if (check_list) r.missed += static_cast<long>(missed_contacts(sim).size());
    if (stop && stop(sim)) break;
  }
  return r;
}

// One binary collision measured as in impact_test.cpp: the overlap is signed (> 0 in contact);
// approach is the relative normal approach speed; the restitution is the rebound over approach
// speed once the bodies separate.
struct Impact {
  double approach_speed = 0, rebound_speed = 0, restitution = 0;
  double peak_overlap = 0;  // m
  long contact_steps = 0;
  bool separated = false;
  CheckedRun record;
};

struct ImpactProbe {
  std::function<double(const Simulation&)> overlap;
  std::function<double(const Simulation&)> approach;
};

inline ImpactProbe pair_probe(std::size_t a = 0, std::size_t b = 1) {
  return {[a, b](const Simulation& s) {
            const auto& p = s.particles();
            return p.radius[a] + p.radius[b] - (p.position[b] - p.position[a]).norm();
          },
          [a, b](const Simulation& s) {
            const auto& p = s.particles();
            const Vec3 n = (p.position[b] - p.position[a]).normalized();
            return (p.velocity[a] - p.velocity[b]).dot(n);
          }};
}

inline ImpactProbe floor_probe() {  // a sphere above the plane z = 0
  return {[](const Simulation& s) { return s.particles().radius[0] - s.particles().position[0].z(); },
          [](const Simulation& s) { return -s.particles().velocity[0].z(); }};
}

inline Impact measure(Simulation& sim, const ImpactProbe& probe, long max_steps, bool check_list = true) {
  Impact m;
  m.approach_speed = probe.approach(sim);
  double prev = probe.overlap(sim);
  m.record = run_checked(sim, max_steps, check_list, [&](const Simulation& s) {
    const double d = probe.overlap(s);
    if (d > 0) {
      ++m.contact_steps;
      m.peak_overlap = std::max(m.peak_overlap, d);
    }
    const bool out = prev > 0 && d <= 0;
    prev = d;
    if (out) {
      m.rebound_speed = -probe.approach(s);
      m.restitution = m.rebound_speed / m.approach_speed;
      m.separated = true;
    }
    return out;
  });
  return m;
}

// Peak overlap of an elastic Hertz impact (Johnson 1985): delta = (15 m* v^2 / (16 E* sqrt(R*)))^0.4.
inline double hertz_peak_overlap(double m_eff, double v_rel, double e_star, double r_eff) {
  return std::pow(15.0 * m_eff * v_rel * v_rel / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
}

}  // namespace soil_dem::stability
