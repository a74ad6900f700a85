// What a parallel region costs against the loop it parallelises: the basis of the team sizes in
// include/soil_dem/core/parallel.h (team_for). libgomp reads its wait policy when it loads, so
// run it once per policy:
//
//   OMP_WAIT_POLICY=passive build/bin/soil_dem_bench_region_cost   # the engine's default
//   OMP_WAIT_POLICY=active  build/bin/soil_dem_bench_region_cost
//   GOMP_SPINCOUNT=1000     build/bin/soil_dem_bench_region_cost
//
// BM_Region/N/2 against BM_Serial/N: a loop of N updates of the size of a drift is worth two
// threads when the first is the faster.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

namespace {

void BM_Serial(benchmark::State& st) {
  std::vector<double> a(static_cast<std::size_t>(st.range(0)), 1.0);
  const long n = static_cast<long>(a.size());
  for (auto _ : st) {
    for (long i = 0; i < n; ++i) a[i] = a[i] * 1.0000001 + 1e-9;
    benchmark::DoNotOptimize(a.data());
  }
}

void BM_Region(benchmark::State& st) {
  std::vector<double> a(static_cast<std::size_t>(st.range(0)), 1.0);
  const long n = static_cast<long>(a.size());
  const int threads = static_cast<int>(st.range(1));
  for (auto _ : st) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (long i = 0; i < n; ++i) a[i] = a[i] * 1.0000001 + 1e-9;
    benchmark::DoNotOptimize(a.data());
  }
}

}  // namespace

BENCHMARK(BM_Serial)->Arg(1)->Arg(5000)->Arg(50000);
BENCHMARK(BM_Region)->Args({1, 2})->Args({5000, 2})->Args({50000, 2});
BENCHMARK_MAIN();
