#include "soil_dem/neighbor/neighbor_list.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "soil_dem/core/parallel.h"

namespace soil_dem {

namespace {

struct CellGrid {
  Vec3 origin = Vec3::Zero();
  double cell = 1;
  int nx = 1, ny = 1, nz = 1;
  std::vector<std::uint32_t> cell_start;  // size cells + 1
  std::vector<ParticleIndex> sorted;      // particle indices grouped by cell, ascending within
  std::vector<Vec3> sorted_position;      // copies in the same order, read contiguously
  std::vector<double> sorted_radius;

  int coord(double x, double o, int n) const {
    int c = static_cast<int>((x - o) / cell);
    return std::clamp(c, 0, n - 1);
  }
  std::size_t index(int cx, int cy, int cz) const {
    return (static_cast<std::size_t>(cz) * ny + cy) * nx + cx;
  }
};

// The grid's bounds, the binning and the cell-ordered copies run in parallel; only the
// counting sort's scatter is serial, and it keeps particles ascending within each cell.
CellGrid make_grid(const ParticleState& p, double skin, int threads, double grain) {
  CellGrid g;
  const long n = static_cast<long>(p.size());
  double lx = 1e300, ly = 1e300, lz = 1e300, hx = -1e300, hy = -1e300, hz = -1e300, r_max = 0;
  long active = 0;
  // min and max are exact in any order: the grid does not depend on the thread count.
#pragma omp parallel for schedule(static) num_threads(team_for(n, kTeamLightLoop * grain, threads)) \
    reduction(min : lx, ly, lz) reduction(max : hx, hy, hz, r_max) reduction(+ : active)
  for (long i = 0; i < n; ++i) {
    if (!p.active(static_cast<std::size_t>(i))) continue;
    const Vec3& x = p.position[i];
    lx = std::min(lx, x.x()), ly = std::min(ly, x.y()), lz = std::min(lz, x.z());
    hx = std::max(hx, x.x()), hy = std::max(hy, x.y()), hz = std::max(hz, x.z());
    r_max = std::max(r_max, p.radius[i]);
    ++active;
  }
  if (active == 0) {
    g.cell_start.assign(2, 0);
    return g;
  }
  const Vec3 lo(lx, ly, lz), hi(hx, hy, hz);
  // A cell must hold the largest cutoff, r_i + r_j + skin <= 2 r_max + skin.
  g.cell = std::max(2.0 * r_max + skin, 1e-12);
  g.origin = lo;
  const Vec3 ext = hi - lo;
  // Keep the cell count proportional to the particle count for sparse or huge scenes.
  const double max_cells = std::max<double>(64.0, 4.0 * static_cast<double>(active));
  for (;;) {
    g.nx = std::max(1, static_cast<int>(std::floor(ext.x() / g.cell)) + 1);
    g.ny = std::max(1, static_cast<int>(std::floor(ext.y() / g.cell)) + 1);
    g.nz = std::max(1, static_cast<int>(std::floor(ext.z() / g.cell)) + 1);
    if (static_cast<double>(g.nx) * g.ny * g.nz <= max_cells) break;
    g.cell *= 1.26;
  }
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny * g.nz;
  constexpr std::uint32_t kNoCell = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> cell_of(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static) num_threads(team_for(n, kTeamLightLoop * grain, threads))
  for (long i = 0; i < n; ++i) {
    if (!p.active(static_cast<std::size_t>(i))) {
      cell_of[i] = kNoCell;
      continue;
    }
    const Vec3& x = p.position[i];
    cell_of[i] = static_cast<std::uint32_t>(g.index(g.coord(x.x(), lo.x(), g.nx), g.coord(x.y(), lo.y(), g.ny),
                                                    g.coord(x.z(), lo.z(), g.nz)));
  }
  g.cell_start.assign(cells + 1, 0);
  for (long i = 0; i < n; ++i)
    if (cell_of[i] != kNoCell) ++g.cell_start[cell_of[i] + 1];
  for (std::size_t c = 0; c < cells; ++c) g.cell_start[c + 1] += g.cell_start[c];
  g.sorted.resize(static_cast<std::size_t>(active));
  {
    std::vector<std::uint32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
    for (long i = 0; i < n; ++i)
      if (cell_of[i] != kNoCell) g.sorted[fill[cell_of[i]]++] = static_cast<ParticleIndex>(i);
  }
  g.sorted_position.resize(static_cast<std::size_t>(active));
  g.sorted_radius.resize(static_cast<std::size_t>(active));
#pragma omp parallel for schedule(static) num_threads(team_for(active, kTeamLightLoop * grain, threads))
  for (long s = 0; s < active; ++s) {
    g.sorted_position[s] = p.position[g.sorted[s]];
    g.sorted_radius[s] = p.radius[g.sorted[s]];
  }
  return g;
}

// Joins per-thread CSR pieces: thread t listed the entries of the contiguous particle range that
// starts at first[t] and wrote each particle's count into start[i + 1]. After the prefix sum each
// piece is copied to its place in parallel (with one thread the piece is the list).
template <class Entry>
void join_pieces(int threads, std::vector<std::uint32_t>& start, std::vector<std::vector<Entry>>& piece,
                 const std::vector<long>& first, std::vector<Entry>& out) {
  for (std::size_t i = 0; i + 1 < start.size(); ++i) start[i + 1] += start[i];
  if (piece.size() == 1) {
    out.swap(piece[0]);
    return;
  }
  out.resize(start.back());
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int t = 0; t < static_cast<int>(piece.size()); ++t) {
    if (!piece[t].empty()) std::copy(piece[t].begin(), piece[t].end(), out.begin() + start[first[t]]);
    std::vector<Entry>().swap(piece[t]);
  }
}

// Copies history of entries present in both old and new lists (both sorted by key).
template <class Key>
void carry_history(int threads, double grain, const std::vector<std::uint32_t>& old_start, const std::vector<Key>& old_key,
                   const std::vector<double>& old_hist, const std::vector<std::uint32_t>& new_start,
                   const std::vector<Key>& new_key, std::vector<double>& new_hist, int stride) {
  new_hist.assign(new_key.size() * stride, 0.0);
  if (stride == 0 || old_key.empty() || old_start.size() != new_start.size()) return;
  const long n = static_cast<long>(new_start.size()) - 1;
#pragma omp parallel for schedule(static) num_threads(team_for(n, kTeamParticleLoop * grain, threads))
  for (long i = 0; i < n; ++i) {
    std::uint32_t a = old_start[i], ae = old_start[i + 1];
    for (std::uint32_t b = new_start[i]; b < new_start[i + 1]; ++b) {
      while (a < ae && old_key[a] < new_key[b]) ++a;
      if (a < ae && old_key[a] == new_key[b])
        std::copy_n(&old_hist[std::size_t(a) * stride], stride, &new_hist[std::size_t(b) * stride]);
    }
  }
}

}  // namespace

void NeighborList::build(const ParticleState& p, const std::vector<Wall>& walls) {
  const std::size_t n = p.size();
  const int threads = std::max(1, this->threads);
  const double grain = parallel_grain;
  const double reach = skin + range;

  // Each thread lists a contiguous range of i (static schedule) and writes the counts of its own
  // particles, so joining the pieces in thread order gives entries sorted by i whatever the
  // thread count. The grid and the pieces are freed before the history is carried: the old and
  // the new list are then the only large arrays alive, which sets the rebuild's peak memory.
  std::vector<std::uint32_t> new_start(n + 1, 0);
  std::vector<ParticleIndex> new_j;
  {
    const CellGrid g = make_grid(p, reach, threads, parallel_grain);
    const int team = team_for(static_cast<long>(n), kTeamCellSearch * grain, threads);
    std::vector<std::vector<ParticleIndex>> piece(team);
    std::vector<long> first(team, static_cast<long>(n));
    // The list changes little between builds: room for the last one's share and a margin keeps
    // the pieces from growing by doubling (which would leave up to 2x the entries' memory).
    const std::size_t expected = j.size() + j.size() / 16 + 64;
#pragma omp parallel num_threads(team)
    {
      const int t = omp_get_thread_num();
      auto& out = piece[t];
      out.reserve(expected / team);
      std::vector<ParticleIndex> local;
      bool seen = false;
#pragma omp for schedule(static)
      for (long il = 0; il < static_cast<long>(n); ++il) {
        if (!seen) first[t] = il, seen = true;
        const std::size_t i = static_cast<std::size_t>(il);
        if (!p.active(i)) continue;
        const Vec3& xi = p.position[i];
        const double ri = p.radius[i];
        const int cx = g.coord(xi.x(), g.origin.x(), g.nx);
        const int cy = g.coord(xi.y(), g.origin.y(), g.ny);
        const int cz = g.coord(xi.z(), g.origin.z(), g.nz);
        // Cells x-1..x+1 of one (y, z) row are consecutive, so their particles form one
        // contiguous run of the cell-sorted copies: nine runs instead of 27 cell visits.
        // Every candidate is written and kept by advancing the count: half the candidates have
        // j < i and a few in ten of the rest are in reach, which no branch predictor guesses,
        // and a missed branch costs more than the distance of a candidate that is not kept.
        const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, g.nx - 1);
        std::size_t count = 0;
        for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, g.nz - 1); ++z)
          for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, g.ny - 1); ++y) {
            const std::uint32_t sb = g.cell_start[g.index(x0, y, z)];
            const std::uint32_t se = g.cell_start[g.index(x1, y, z) + 1];
            if (local.size() < count + (se - sb)) local.resize(2 * (count + (se - sb)));
            ParticleIndex* __restrict kept = local.data();
            for (std::uint32_t s = sb; s < se; ++s) {
              const ParticleIndex jj = g.sorted[s];
              const double cut = ri + g.sorted_radius[s] + reach;
              const bool near = (g.sorted_position[s] - xi).squaredNorm() < cut * cut;
              kept[count] = jj;
              count += static_cast<std::size_t>((jj > i) & near);
            }
          }
        if (p.flags[i] & kFixed) {  // two fixed spheres never interact
          std::size_t moving = 0;
          for (std::size_t k = 0; k < count; ++k)
            if (!(p.flags[local[k]] & kFixed)) local[moving++] = local[k];
          count = moving;
        }
        std::sort(local.begin(), local.begin() + static_cast<std::ptrdiff_t>(count));
        new_start[i + 1] = static_cast<std::uint32_t>(count);
        out.insert(out.end(), local.begin(), local.begin() + static_cast<std::ptrdiff_t>(count));
      }
    }
    join_pieces(team, new_start, piece, first, new_j);
  }

  // Wall entries: walls within the skin of the sphere surface.
  std::vector<std::uint32_t> new_wall_start(n + 1, 0);
  std::vector<std::uint16_t> new_wall;
  if (walls.empty()) {
    // Nothing to list; the CSR offsets stay zero.
  } else {
    const int team = team_for(static_cast<long>(n * walls.size()), kTeamParticleLoop * grain, threads);
    std::vector<std::vector<std::uint16_t>> piece(team);
    std::vector<long> first(team, static_cast<long>(n));
#pragma omp parallel num_threads(team)
    {
      const int t = omp_get_thread_num();
      auto& out = piece[t];
      bool seen = false;
#pragma omp for schedule(static)
      for (long kl = 0; kl < static_cast<long>(n); ++kl) {
        if (!seen) first[t] = kl, seen = true;
        const std::size_t k = static_cast<std::size_t>(kl);
        if (!p.moving(k)) continue;
        const std::size_t before = out.size();
        for (std::size_t w = 0; w < walls.size(); ++w) {
          Vec3 nrm;
          if (walls[w].gap(p.position[k], p.radius[k], nrm) < skin) out.push_back(static_cast<std::uint16_t>(w));
        }
        new_wall_start[k + 1] = static_cast<std::uint32_t>(out.size() - before);
      }
    }
    join_pieces(team, new_wall_start, piece, first, new_wall);
  }

  std::vector<double> new_hist, new_wall_hist;
  carry_history(threads, parallel_grain, start, j, history, new_start, new_j, new_hist, history_stride);
  carry_history(threads, parallel_grain, wall_start, wall, wall_history, new_wall_start, new_wall, new_wall_hist,
                history_stride);
  start.swap(new_start);
  j.swap(new_j);
  history.swap(new_hist);
  wall_start.swap(new_wall_start);
  wall.swap(new_wall);
  wall_history.swap(new_wall_hist);
  position_at_build.resize(n);
#pragma omp parallel for schedule(static) num_threads(team_for(static_cast<long>(n), kTeamLightLoop * grain, threads))
  for (long i = 0; i < static_cast<long>(n); ++i) position_at_build[i] = p.position[i];
  ++builds;
}

std::vector<std::pair<ParticleIndex, ParticleIndex>> brute_force_pairs(const ParticleState& p,
                                                                       double skin) {
  std::vector<std::pair<ParticleIndex, ParticleIndex>> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.active(i)) continue;
    for (std::size_t k = i + 1; k < p.size(); ++k) {
      if (!p.active(k)) continue;
      if ((p.flags[i] & kFixed) && (p.flags[k] & kFixed)) continue;
      const double cut = p.radius[i] + p.radius[k] + skin;
      if ((p.position[i] - p.position[k]).squaredNorm() < cut * cut)
        out.emplace_back(static_cast<ParticleIndex>(i), static_cast<ParticleIndex>(k));
    }
  }
  return out;
}

}  // namespace soil_dem
