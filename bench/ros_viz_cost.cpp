// Cost of soil_dem_node's rviz output at 50,000 particles: building and serialising the
// PointCloud2 (x, y, z, radius, speed) and the SPHERE_LIST marker. At ~viz_rate Hz of wall-clock
// time the node spends viz_rate x (this time) per second outside the physics, so the slowdown of
// the physics is that fraction (docs/ros-node.md quotes the measurement).
//
//   build/bin/soil_dem_bench_ros_viz_cost --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <ros/serialization.h>

#include <random>

#include "../src/ros/msg_conversions.h"

namespace {

soil_dem::ParticleState bed(std::size_t n) {
  soil_dem::ParticleState s;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i)
    s.add(soil_dem::Vec3(4 * u(rng), 2 * u(rng), 0.5 * u(rng)), 0.02 + 0.01 * u(rng), 2650, 0,
          static_cast<std::int64_t>(i), soil_dem::Vec3(u(rng), 0, 0));
  return s;
}

void BM_PointCloud2(benchmark::State& st) {
  const soil_dem::ParticleState s = bed(static_cast<std::size_t>(st.range(0)));
  sensor_msgs::PointCloud2 cloud;
  std::vector<std::uint8_t> wire;
  for (auto _ : st) {
    soil_dem::ros_node::fill_particle_cloud(s, cloud);
    // What publish() does for a remote subscriber: serialise once.
    const uint32_t len = ros::serialization::serializationLength(cloud);
    wire.resize(len);
    ros::serialization::OStream os(wire.data(), len);
    ros::serialization::serialize(os, cloud);
    benchmark::DoNotOptimize(wire.data());
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_PointCloud2)->Arg(50000)->Unit(benchmark::kMillisecond);

void BM_SphereListMarker(benchmark::State& st) {
  const soil_dem::ParticleState s = bed(static_cast<std::size_t>(st.range(0)));
  visualization_msgs::Marker m;
  std::vector<std::uint8_t> wire;
  for (auto _ : st) {
    soil_dem::ros_node::fill_particle_markers(s, 1.0, m);
    const uint32_t len = ros::serialization::serializationLength(m);
    wire.resize(len);
    ros::serialization::OStream os(wire.data(), len);
    ros::serialization::serialize(os, m);
    benchmark::DoNotOptimize(wire.data());
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_SphereListMarker)->Arg(50000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
