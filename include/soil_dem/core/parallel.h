// Deterministic parallel sums. OpenMP's reduction clause leaves the order in which thread
// partials are combined to the runtime, so floating-point sums can differ in the last bit from
// run to run. These helpers split the range into one contiguous block per thread and add the
// partials in thread order: the same thread count always gives the same bits.
#pragma once

#include <omp.h>

#include <array>
#include <vector>

namespace soil_dem {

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
