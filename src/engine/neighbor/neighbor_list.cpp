#include "soil_dem/neighbor/neighbor_list.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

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

CellGrid make_grid(const ParticleState& p, double skin) {
  CellGrid g;
  const std::size_t n = p.size();
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double r_max = 0;
  std::size_t active = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!p.active(i)) continue;
    lo = lo.cwiseMin(p.position[i]);
    hi = hi.cwiseMax(p.position[i]);
    r_max = std::max(r_max, p.radius[i]);
    ++active;
  }
  if (active == 0) {
    g.cell_start.assign(2, 0);
    return g;
  }
  // A cell must hold the largest cutoff, r_i + r_j + skin <= 2 r_max + skin.
  g.cell = std::max(2.0 * r_max + skin, 1e-12);
  g.origin = lo;
  const Vec3 ext = hi - lo;
  // Keep the cell count proportional to the particle count for sparse or huge scenes.
  const double max_cells = std::max<double>(64.0, 4.0 * active);
  for (;;) {
    g.nx = std::max(1, static_cast<int>(std::floor(ext.x() / g.cell)) + 1);
    g.ny = std::max(1, static_cast<int>(std::floor(ext.y() / g.cell)) + 1);
    g.nz = std::max(1, static_cast<int>(std::floor(ext.z() / g.cell)) + 1);
    if (static_cast<double>(g.nx) * g.ny * g.nz <= max_cells) break;
    g.cell *= 1.26;
  }
  const std::size_t cells = static_cast<std::size_t>(g.nx) * g.ny * g.nz;
  std::vector<std::uint32_t> cell_of(n);
  g.cell_start.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!p.active(i)) continue;
    const Vec3& x = p.position[i];
    const std::size_t c = g.index(g.coord(x.x(), lo.x(), g.nx), g.coord(x.y(), lo.y(), g.ny),
                                  g.coord(x.z(), lo.z(), g.nz));
    cell_of[i] = static_cast<std::uint32_t>(c);
    ++g.cell_start[c + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) g.cell_start[c + 1] += g.cell_start[c];
  g.sorted.resize(active);
  std::vector<std::uint32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!p.active(i)) continue;
    g.sorted[fill[cell_of[i]]++] = static_cast<ParticleIndex>(i);
  }
  g.sorted_position.resize(active);
  g.sorted_radius.resize(active);
  for (std::size_t s = 0; s < active; ++s) {
    g.sorted_position[s] = p.position[g.sorted[s]];
    g.sorted_radius[s] = p.radius[g.sorted[s]];
  }
  return g;
}

// Copies history of entries present in both old and new lists (both sorted by key).
template <class Key>
void carry_history(int threads, const std::vector<std::uint32_t>& old_start, const std::vector<Key>& old_key,
                   const std::vector<double>& old_hist, const std::vector<std::uint32_t>& new_start,
                   const std::vector<Key>& new_key, std::vector<double>& new_hist, int stride) {
  new_hist.assign(new_key.size() * stride, 0.0);
  if (stride == 0 || old_key.empty() || old_start.size() != new_start.size()) return;
  const long n = static_cast<long>(new_start.size()) - 1;
#pragma omp parallel for schedule(static) num_threads(threads)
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
  const CellGrid g = make_grid(p, skin + range);

  std::vector<std::uint32_t> new_start(n + 1, 0);
  std::vector<ParticleIndex> new_j;
  const int threads = std::max(1, this->threads);
  const double reach = skin + range;
  std::vector<std::vector<ParticleIndex>> chunk(threads);
  std::vector<std::vector<std::uint32_t>> chunk_counts(threads);

  // Static schedule gives each thread a contiguous range of i, so concatenating the per-thread
  // results in thread order yields entries sorted by i whatever the thread count.
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    auto& out = chunk[t];
    std::vector<ParticleIndex> local;
#pragma omp for schedule(static)
    for (long il = 0; il < static_cast<long>(n); ++il) {
      const std::size_t i = static_cast<std::size_t>(il);
      local.clear();
      if (p.active(i)) {
        const Vec3& xi = p.position[i];
        const double ri = p.radius[i];
        const bool fixed_i = (p.flags[i] & kFixed) != 0;
        const int cx = g.coord(xi.x(), g.origin.x(), g.nx);
        const int cy = g.coord(xi.y(), g.origin.y(), g.ny);
        const int cz = g.coord(xi.z(), g.origin.z(), g.nz);
        // Cells x-1..x+1 of one (y, z) row are consecutive, so their particles form one
        // contiguous run of the cell-sorted copies: nine runs instead of 27 cell visits.
        const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, g.nx - 1);
        for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, g.nz - 1); ++z)
          for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, g.ny - 1); ++y) {
            const std::uint32_t sb = g.cell_start[g.index(x0, y, z)];
            const std::uint32_t se = g.cell_start[g.index(x1, y, z) + 1];
            for (std::uint32_t s = sb; s < se; ++s) {
              const ParticleIndex jj = g.sorted[s];
              if (jj <= i) continue;
              const double cut = ri + g.sorted_radius[s] + reach;
              if ((g.sorted_position[s] - xi).squaredNorm() < cut * cut) {
                if (fixed_i && (p.flags[jj] & kFixed)) continue;
                local.push_back(jj);
              }
            }
          }
        std::sort(local.begin(), local.end());
      }
      chunk_counts[t].push_back(static_cast<std::uint32_t>(local.size()));
      out.insert(out.end(), local.begin(), local.end());
    }
  }
  std::size_t total = 0;
  for (auto& c : chunk) total += c.size();
  new_j.reserve(total);
  std::size_t i = 0;
  for (int t = 0; t < threads; ++t) {
    new_j.insert(new_j.end(), chunk[t].begin(), chunk[t].end());
    for (auto c : chunk_counts[t]) {
      new_start[i + 1] = new_start[i] + c;
      ++i;
    }
  }

  // Wall entries: walls within the skin of the sphere surface.
  std::vector<std::uint32_t> new_wall_start(n + 1, 0);
  std::vector<std::uint16_t> new_wall;
  for (std::size_t k = 0; k < n; ++k) {
    if (p.moving(k)) {
      for (std::size_t w = 0; w < walls.size(); ++w) {
        Vec3 nrm;
        if (walls[w].gap(p.position[k], p.radius[k], nrm) < skin)
          new_wall.push_back(static_cast<std::uint16_t>(w));
      }
    }
    new_wall_start[k + 1] = static_cast<std::uint32_t>(new_wall.size());
  }

  std::vector<double> new_hist, new_wall_hist;
  carry_history(threads, start, j, history, new_start, new_j, new_hist, history_stride);
  carry_history(threads, wall_start, wall, wall_history, new_wall_start, new_wall, new_wall_hist,
                history_stride);
  start.swap(new_start);
  j.swap(new_j);
  history.swap(new_hist);
  wall_start.swap(new_wall_start);
  wall.swap(new_wall);
  wall_history.swap(new_wall_hist);
  position_at_build = p.position;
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
