// Particle generation: lattice counts, spacing and jitter bounds; random insertion without
// overlap inside box and cylinder regions with the requested count or solid fraction; gradings
// (uniform and sieve curve, by mass); determinism by seed; and gravity deposition.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/particle_generation.h"

namespace soil_dem {
namespace {

using scene::SceneConfig;

SceneConfig one_material() {
  SceneConfig c;
  c.source = "generation_test";
  c.name = "gen";
  c.materials.push_back({"sand", 2650.0, 1e7, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "sand";
  c.interactions.push_back(ic);
  c.simulation.seed = 17;
  c.simulation.duration = 1;
  return c;
}

ParticleState generate(const SceneConfig& c) {
  ParticleState p;
  generate_particles(c, p);
  return p;
}

double sphere_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

TEST(Generation, LatticeCountsSpacingAndJitterBounds) {
  SceneConfig c = one_material();
  scene::LatticeParticles lat;
  lat.material = "sand";
  lat.radius = 0.005;
  lat.spacing = 0.012;
  lat.jitter = 0.0009;  // just below the limit (spacing - 2 r) / 2 = 0.001
  lat.region = {{0.01, 0.02, 0.03}, {0.2, 0.2, 0.2}};
  lat.counts = std::array<int, 3>{4, 5, 6};
  c.particles.push_back(lat);
  const ParticleState p = generate(c);
  ASSERT_EQ(p.size(), 120u);
  double max_dev = 0;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 4; ++i) {
        const std::size_t idx = static_cast<std::size_t>(i + 4 * (j + 5 * k));
        const Vec3 site = Vec3(0.01, 0.02, 0.03) + 0.012 * Vec3(i + 0.5, j + 0.5, k + 0.5);
        const Vec3 dev = p.position[idx] - site;
        EXPECT_LE(dev.cwiseAbs().maxCoeff(), 0.0009 * (1 + 1e-12)) << "sphere " << idx;
        max_dev = std::max(max_dev, dev.cwiseAbs().maxCoeff());
        EXPECT_EQ(p.radius[idx], 0.005);
        EXPECT_EQ(p.id[idx], static_cast<std::int64_t>(idx));
        EXPECT_NEAR(p.mass[idx], 2650.0 * sphere_volume(0.005), 1e-15);
      }
  EXPECT_GT(max_dev, 0.8 * 0.0009) << "the jitter is used";
  EXPECT_TRUE(brute_force_pairs(p, 0.0).empty()) << "jitter within bounds keeps spheres disjoint";

  // Without counts: as many sites as fit in the region, no jitter: exact sites.
  SceneConfig d = one_material();
  lat.counts.reset();
  lat.jitter = 0;
  lat.region = {{0, 0, 0}, {0.05, 0.037, 0.025}};  // 4 x 3 x 2 sites of 0.012
  d.particles.push_back(lat);
  const ParticleState q = generate(d);
  ASSERT_EQ(q.size(), 24u);
  for (std::size_t s = 0; s < q.size(); ++s) {
    const int i = s % 4, j = (s / 4) % 3, k = static_cast<int>(s / 12);
    EXPECT_EQ(q.position[s], Vec3(0.012 * (i + 0.5), 0.012 * (j + 0.5), 0.012 * (k + 0.5)));
  }
  // Nearest-neighbour distance is the spacing.
  EXPECT_NEAR((q.position[1] - q.position[0]).norm(), 0.012, 1e-15);
  EXPECT_NEAR((q.position[4] - q.position[0]).norm(), 0.012, 1e-15);
  EXPECT_NEAR((q.position[12] - q.position[0]).norm(), 0.012, 1e-15);
}

TEST(Generation, RandomInsertionInBoxHasNoOverlapStaysInsideAndHasTheCount) {
  SceneConfig c = one_material();
  scene::RandomParticles rp;
  rp.material = "sand";
  const Vec3 lo(0.01, -0.02, 0.0), hi(0.11, 0.08, 0.1);
  rp.region = scene::BoxRegion{{lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}};
  rp.grading = scene::UniformGrading{0.004, 0.008};
  rp.count = 3000;
  c.particles.push_back(rp);
  const ParticleState p = generate(c);
  ASSERT_EQ(p.size(), 3000u);
  EXPECT_TRUE(brute_force_pairs(p, 0.0).empty());
  double d_min = 1, d_max = 0, volume = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    d_min = std::min(d_min, 2 * r);
    d_max = std::max(d_max, 2 * r);
    volume += sphere_volume(r);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p.position[i][a] - r, lo[a]) << "sphere " << i << " axis " << a;
      EXPECT_LE(p.position[i][a] + r, hi[a]) << "sphere " << i << " axis " << a;
    }
  }
  EXPECT_GE(d_min, 0.004);
  EXPECT_LE(d_max, 0.008);
  EXPECT_LT(d_min, 0.0041);
  EXPECT_GT(d_max, 0.0079);
  std::printf("[generation box] 3000 spheres, solid fraction %.3f\n", volume / (0.1 * 0.1 * 0.1));
}

// Randomly inserted grains of a large source are stored in space order (neighbours near in
// memory), ids equal to indices, after the particles of earlier sources, which keep their places;
// a small source keeps its insertion order (largest first).
TEST(Generation, RandomInsertionIsStoredInSpaceOrderAfterEarlierSources) {
  SceneConfig c = one_material();
  scene::ExplicitParticles ex;
  ex.material = "sand";
  scene::ExplicitSphere a, b;
  a.position = {0.5, 0.5, 0.5};
  b.position = {-0.5, -0.5, -0.5};
  a.radius = b.radius = 0.004;
  ex.spheres = {a, b};
  c.particles.push_back(ex);
  scene::RandomParticles rp;
  rp.material = "sand";
  rp.grading = scene::UniformGrading{0.004, 0.008};
  rp.count = 10000;
  rp.region = scene::BoxRegion{{0, 0, 0}, {0.3, 0.3, 0.3}};
  c.particles.push_back(rp);
  const ParticleState p = generate(c);
  ASSERT_EQ(p.size(), 10002u);
  EXPECT_EQ(p.position[0], Vec3(0.5, 0.5, 0.5));
  EXPECT_EQ(p.position[1], Vec3(-0.5, -0.5, -0.5));
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p.id[i], static_cast<std::int64_t>(i));
  // Along the curve, consecutive grains are close: a random order would put them about half the
  // box apart on average (0.3 m x 0.66), the curve within a couple of cells of 8 mm.
  double gap = 0;
  for (std::size_t i = 3; i < p.size(); ++i) gap += (p.position[i] - p.position[i - 1]).norm();
  gap /= static_cast<double>(p.size() - 3);
  EXPECT_LT(gap, 0.04);
  std::vector<double> largest_first(p.radius.begin() + 2, p.radius.end());
  EXPECT_FALSE(std::is_sorted(largest_first.rbegin(), largest_first.rend()));  // no longer insertion order
  EXPECT_TRUE(brute_force_pairs(p, 0.0).empty());
  std::printf("[generation order] mean distance between consecutive grains %.4f m\n", gap);
  c.particles.back() = [&] {
    scene::RandomParticles small = rp;
    small.count = 3000;
    return small;
  }();
  const ParticleState q = generate(c);
  std::vector<double> radii(q.radius.begin() + 2, q.radius.end());
  EXPECT_TRUE(std::is_sorted(radii.rbegin(), radii.rend()));  // insertion order: largest first
}

TEST(Generation, RandomInsertionInCylinderReachesTheSolidFraction) {
  SceneConfig c = one_material();
  scene::RandomParticles rp;
  rp.material = "sand";
  scene::CylinderRegion cyl;
  cyl.base_center = {0.1, 0.2, 0.05};
  cyl.radius = 0.04;
  cyl.height = 0.1;
  rp.region = cyl;
  rp.grading = scene::UniformGrading{0.004, 0.006};
  rp.solid_fraction = 0.3;
  c.particles.push_back(rp);
  const ParticleState p = generate(c);
  ASSERT_GT(p.size(), 1000u);
  EXPECT_TRUE(brute_force_pairs(p, 0.0).empty());
  double volume = 0, v_max = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    volume += sphere_volume(r);
    v_max = std::max(v_max, sphere_volume(r));
    const Vec3 rel = p.position[i] - Vec3(0.1, 0.2, 0.05);
    EXPECT_LE(std::hypot(rel.x(), rel.y()) + r, 0.04 * (1 + 1e-12)) << "sphere " << i;
    EXPECT_GE(rel.z() - r, -1e-15) << "sphere " << i;
    EXPECT_LE(rel.z() + r, 0.1 + 1e-15) << "sphere " << i;
  }
  const double region = M_PI * 0.04 * 0.04 * 0.1;
  const double fraction = volume / region;
  std::printf("[generation cylinder] %zu spheres, solid fraction %.4f\n", p.size(), fraction);
  EXPECT_GE(fraction, 0.3);
  EXPECT_LT(volume - v_max, 0.3 * region) << "no more spheres than needed to reach the target";
}

double percent_passing_curve(const std::vector<scene::SievePoint>& pts, long samples,
                             unsigned long seed, double& worst, std::vector<double>* out = nullptr) {
  const scene::Grading grading = scene::SieveGrading{pts};
  Rng rng(seed);
  std::vector<double> d(samples);
  for (auto& x : d) x = sample_diameter(grading, rng);
  worst = 0;
  for (const auto& pt : pts) {
    const double got = percent_passing(d, pt.diameter);
    std::printf("  sieve %.4g m: target %5.1f %%, sampled %6.2f %%\n", pt.diameter, pt.percent_passing, got);
    worst = std::max(worst, std::abs(got - pt.percent_passing));
  }
  const auto [mn, mx] = std::minmax_element(d.begin(), d.end());
  if (out) *out = d;
  EXPECT_GE(*mn, pts.front().diameter);
  EXPECT_LE(*mx, pts.back().diameter);
  return worst;
}

TEST(Generation, SieveCurveIsReproducedByMass) {
  double worst = 0;
  // A medium sand-like curve, 20000 samples.
  percent_passing_curve({{0.002, 0}, {0.003, 15}, {0.004, 40}, {0.006, 75}, {0.008, 100}}, 20000, 5, worst);
  std::printf("[generation sieve] worst deviation %.2f points (20000 samples)\n", worst);
  EXPECT_LT(worst, 3.0);
  // A gap-free 1:20 curve with a fine tail: few large spheres carry most of the mass.
  percent_passing_curve({{0.001, 0}, {0.002, 10}, {0.005, 40}, {0.01, 70}, {0.02, 100}}, 400000, 6, worst);
  std::printf("[generation sieve 1:20] worst deviation %.2f points (400000 samples)\n", worst);
  EXPECT_LT(worst, 3.0);
  // percent_passing itself: mass weighted.
  EXPECT_DOUBLE_EQ(percent_passing({1.0, 2.0}, 1.5), 100.0 / 9.0);
  EXPECT_DOUBLE_EQ(percent_passing({1.0, 2.0}, 2.0), 100.0);
  EXPECT_DOUBLE_EQ(percent_passing({1.0, 2.0}, 0.5), 0.0);
}

TEST(Generation, UniformGradingSamplesTheInterval) {
  const scene::Grading g = scene::UniformGrading{0.002, 0.006};
  Rng rng(9);
  double sum = 0, mn = 1, mx = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double d = sample_diameter(g, rng);
    sum += d;
    mn = std::min(mn, d);
    mx = std::max(mx, d);
  }
  EXPECT_GE(mn, 0.002);
  EXPECT_LE(mx, 0.006);
  EXPECT_NEAR(sum / n, 0.004, 0.00005);  // sd of the mean ~ 8e-6
}

TEST(Generation, SameSeedSameParticlesDifferentSeedDifferent) {
  SceneConfig c = one_material();
  scene::RandomParticles rp;
  rp.material = "sand";
  rp.region = scene::BoxRegion{{0, 0, 0}, {0.08, 0.08, 0.08}};
  rp.grading = scene::SieveGrading{{{0.004, 0}, {0.005, 30}, {0.007, 100}}};
  rp.solid_fraction = 0.25;
  c.particles.push_back(rp);
  scene::LatticeParticles lat;
  lat.material = "sand";
  lat.radius = 0.004;
  lat.spacing = 0.01;
  lat.jitter = 0.0008;
  lat.region = {{0, 0, 0.1}, {0.08, 0.08, 0.14}};
  c.particles.push_back(lat);
  const ParticleState a = generate(c), b = generate(c);
  ASSERT_GT(a.size(), 500u);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.id, b.id);
  c.simulation.seed = 18;
  const ParticleState other = generate(c);
  bool differs = other.size() != a.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i)
    differs = other.position[i] != a.position[i] || other.radius[i] != a.radius[i];
  EXPECT_TRUE(differs);
  // The lattice part differs too (its jitter follows the seed).
  const std::size_t n_lat = 8 * 8 * 4;
  ASSERT_GE(a.size(), n_lat);
  ASSERT_GE(other.size(), n_lat);
  EXPECT_NE(a.position.back(), other.position.back());
}

TEST(Generation, DepositionUnderGravityEndsWithLowKineticEnergy) {
  SceneConfig c = one_material();
  c.interactions[0].restitution = 0.3;
  c.interactions[0].friction = 0.5;
  scene::RandomParticles rp;
  rp.material = "sand";
  rp.region = scene::BoxRegion{{0, 0, 0}, {0.05, 0.05, 0.15}};
  rp.grading = scene::UniformGrading{0.008, 0.01};
  rp.count = 200;
  c.particles.push_back(rp);
  scene::WallConfig box;
  box.name = "box";
  box.material = "sand";
  box.geometry = scene::BoxWall{{0, 0, 0}, {0.05, 0.05, 0.2},
                                {scene::BoxFace::xmin, scene::BoxFace::xmax, scene::BoxFace::ymin,
                                 scene::BoxFace::ymax, scene::BoxFace::zmin}};
  c.walls.push_back(box);
  c.domain.min = {-0.01, -0.01, -0.01};
  c.domain.max = {0.06, 0.06, 0.25};
  c.deposition.enabled = true;
  c.deposition.kinetic_energy_per_particle = 1e-8;
  c.deposition.max_time = 2.0;
  c.deposition.check_interval = 0.01;
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(c, opt);
  double z0 = 0;
  for (const auto& x : sim.particles().position) z0 += x.z();
  z0 /= 200;
  const double settled = sim.deposit(c.deposition);
  double z1 = 0, z_max = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    z1 += sim.particles().position[i].z();
    z_max = std::max(z_max, sim.particles().position[i].z());
  }
  z1 /= 200;
  const EnergyReport e = sim.energies();
  const ContactStats cs = sim.contact_stats();
  std::printf("[generation deposit] settled in %.3g s; mean KE %.3g J; mean z %.4f -> %.4f m; "
              "coordination %.2f\n",
              settled, e.kinetic() / 200, z0, z1, cs.coordination);
  EXPECT_LT(settled, 2.0);
  EXPECT_LT(e.kinetic() / 200, 1e-8);
  EXPECT_EQ(sim.removed_particles(), 0);
  EXPECT_LT(z1, 0.7 * z0);
  EXPECT_GT(cs.coordination, 3.0);
  // deposit() resets the clock and the dissipation counters for the main phase.
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_EQ(sim.step_count(), 0);
  EXPECT_EQ(e.damping_dissipation, 0.0);
  EXPECT_EQ(e.friction_dissipation, 0.0);
}

}  // namespace
}  // namespace soil_dem
