// What one neighbour rebuild costs (the cell search, the joins and the history carry), on a
// jittered lattice of spheres with the dig's size ratio 1:2 and a dense bed's neighbours, so a
// change to NeighborList::build can be timed apart from the steps around it:
//
//   build/bin/soil_dem_bench_neighbor_build --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// BM_Build/N/T: N spheres, T threads; each iteration rebuilds from the previous list (every pair
// persists, so the history is carried for all of them, as between the steps of a dense bed).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "soil_dem/core/rng.h"
#include "soil_dem/neighbor/neighbor_list.h"
#include "soil_dem/state/particle_state.h"

namespace {

using soil_dem::Vec3;

soil_dem::ParticleState lattice(long n) {
  soil_dem::ParticleState p;
  const double spacing = 0.04, r_min = 0.015, r_max = 0.03;
  const long side = static_cast<long>(std::ceil(std::cbrt(static_cast<double>(n))));
  soil_dem::Rng rng(7);
  p.reserve(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    const long a = k % side, b = (k / side) % side, c = k / (side * side);
    const Vec3 jitter(rng.uniform(-0.004, 0.004), rng.uniform(-0.004, 0.004), rng.uniform(-0.004, 0.004));
    const double r = rng.uniform(r_min, r_max);
    p.add(Vec3(a * spacing, b * spacing, c * spacing) + jitter, r, 2650.0, 0, k);
  }
  return p;
}

void BM_Build(benchmark::State& st) {
  const soil_dem::ParticleState p = lattice(st.range(0));
  soil_dem::NeighborList nl;
  nl.threads = static_cast<int>(st.range(1));
  nl.skin = 0.2 * 0.015;
  nl.history_stride = 3;
  nl.build(p, {});
  for (double& h : nl.history) h = 1.0;  // every carried pair has a spring
  for (auto _ : st) {
    nl.build(p, {});
    benchmark::DoNotOptimize(nl.history.data());
  }
  st.counters["entries_per_particle"] = static_cast<double>(nl.entries()) / static_cast<double>(p.size());
  st.counters["ns_per_particle"] = benchmark::Counter(static_cast<double>(p.size()),
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}
BENCHMARK(BM_Build)->Args({3500, 1})->Args({10000, 1})->Args({100000, 1})->Args({10000, 2})->Args({100000, 2})
    ->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
