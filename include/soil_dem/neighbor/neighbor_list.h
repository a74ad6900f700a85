// Verlet half list built from linked cells, with the contact history stored beside each entry.
// Pair (i, j) is kept once, by the lower index i, and each particle's entries are sorted by j, so
// carrying history across a rebuild is a merge of two sorted lists per particle: O(entries),
// deterministic, and independent of the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/geometry/wall.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem {

struct NeighborList {
  // Particle-particle entries (CSR over i).
  std::vector<std::uint32_t> start;  // size n + 1
  std::vector<ParticleIndex> j;
  std::vector<double> history;       // history_stride doubles per entry
  // Particle-wall entries (CSR over i).
  std::vector<std::uint32_t> wall_start;
  std::vector<std::uint16_t> wall;
  std::vector<double> wall_history;

  int history_stride = 0;
  int threads = 1;                   // OpenMP threads used to build
  double parallel_grain = 1.0;       // RunOptions::parallel_grain (core/parallel.h, team_for)
  double skin = 0;                   // m
  // m, how far apart two surfaces still interact (capillary rupture distance; 0 for contact-only
  // laws). Pairs are listed within r_i + r_j + range + skin, so the skin keeps its meaning: how
  // far particles may move before a pair could enter the interaction range unseen.
  double range = 0;
  std::vector<Vec3> position_at_build;
  long builds = 0;

  std::size_t entries() const { return j.size(); }

  // Rebuilds both lists from the current positions, keeping the history of pairs that persist.
  void build(const ParticleState& p, const std::vector<Wall>& walls);

  // True when some pair could have come into contact unseen since the last build.
  bool needs_rebuild(double max_particle_displacement, double max_wall_displacement) const {
    return 2.0 * max_particle_displacement >= skin ||
           max_particle_displacement + max_wall_displacement >= skin;
  }
};

// All pairs with gap < skin by brute force, sorted: the reference the neighbour tests compare to.
std::vector<std::pair<ParticleIndex, ParticleIndex>> brute_force_pairs(const ParticleState& p,
                                                                       double skin);

}  // namespace soil_dem
