// Deterministic parallel sums. OpenMP's reduction clause leaves the order in which thread
// partials are combined to the runtime, so floating-point sums can differ in the last bit from
// run to run. These helpers split the range into one contiguous block per thread and add the
// partials in thread order: the same thread count always gives the same bits.
#pragma once

#include <omp.h>

#include <array>
#include <vector>

namespace soil_dem {

// How many threads a loop of `items` is worth. Starting a parallel region wakes the team's
// sleeping threads (OpenMP's passive wait, the engine's default: core/openmp_policy.h), which
// costs about 60 us per region on this project's 2-core virtual machine (an empty region,
// measured 2026-12-25; 1.4 us with spinning threads), so a loop goes parallel only with at least
// `min_per_thread` items for each thread. The thresholds are counts, not timings, so the team,
// and with it every sum of the loop, depends only on the scene and the thread count.
// `min_per_thread` <= 0 gives every loop all threads (RunOptions::parallel_grain = 0).
inline int team_for(long items, double min_per_thread, int threads) {
  if (threads <= 1) return 1;
  if (min_per_thread <= 0) return threads;
  const double worth = static_cast<double>(items) / min_per_thread;
  return worth < 2 ? 1 : (worth < threads ? static_cast<int>(worth) : threads);
}

// Items per thread below which a loop runs on fewer threads (see team_for), by how much work an
// item is: a few ns (a drift, a copy), tens of ns (a particle's walls and kick, a history merge),
// ~40 ns (a listed pair), ~0.5 us (a tool candidate), ~0.3 us (a particle's cell search).
inline constexpr double kTeamLightLoop = 16384;
inline constexpr double kTeamParticleLoop = 4096;
inline constexpr double kTeamPairEntries = 4096;
inline constexpr double kTeamToolCandidates = 256;
inline constexpr double kTeamCellSearch = 512;

// fn(i, acc) adds particle i's contributions into acc[0..K-1].
template <int K, class Fn>
std::array<double, K> ordered_sum(long n, int threads, Fn&& fn) {
  std::vector<std::array<double, K>> part(static_cast<std::size_t>(threads > 0 ? threads : 1));
  for (auto& p : part) p.fill(0.0);
#pragma omp parallel num_threads(threads > 0 ? threads : 1)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const long begin = n * t / nt, end = n * (t + 1) / nt;
    auto& acc = part[static_cast<std::size_t>(t)];
    for (long i = begin; i < end; ++i) fn(i, acc);
  }
  std::array<double, K> total;
  total.fill(0.0);
  for (const auto& p : part)
    for (int k = 0; k < K; ++k) total[k] += p[k];
  return total;
}

}  // namespace soil_dem
