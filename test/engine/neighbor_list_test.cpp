// The Verlet half list against brute force on polydisperse packings (size ratio 1:20): between
// rebuilds no contact is missed, right after a rebuild the list is exactly the set of pairs
// within the skin, and the contact history survives a rebuild unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/scene/builtin_scenes.h"

namespace soil_dem {
namespace {

using scene::SceneConfig;
using Pair = std::pair<ParticleIndex, ParticleIndex>;

// Random polydisperse spheres in a closed cube, written as explicit spheres with random
// velocities (so the critical step sees the speeds). No gravity.
SceneConfig polydisperse_box(const scene::Grading& grading, long count, double side, double speed,
                             unsigned long seed, double skin = 0) {
  SceneConfig c;
  c.source = "neighbor_list_test";
  c.name = "poly";
  c.materials.push_back({"grain", 2600.0, 1e7, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "grain";
  ic.normal = scene::NormalLaw::hertz;
  ic.restitution = 0.5;
  ic.friction = 0.5;
  c.interactions.push_back(ic);
  scene::RandomParticles rp;
  rp.material = "grain";
  rp.region = scene::BoxRegion{{0, 0, 0}, {side, side, side}};
  rp.grading = grading;
  rp.count = count;
  rp.max_attempts_per_particle = 5000;
  c.particles.push_back(rp);
  c.simulation.seed = seed;
  ParticleState generated;
  generate_particles(c, generated);
  Rng rng(seed + 99);
  scene::ExplicitParticles ex;
  ex.material = "grain";
  for (std::size_t i = 0; i < generated.size(); ++i) {
    scene::ExplicitSphere s;
    const Vec3& x = generated.position[i];
    s.position = {x.x(), x.y(), x.z()};
    s.radius = generated.radius[i];
    s.velocity = {rng.uniform(-speed, speed), rng.uniform(-speed, speed), rng.uniform(-speed, speed)};
    ex.spheres.push_back(s);
  }
  c.particles = {ex};
  scene::WallConfig box;
  box.name = "box";
  box.material = "grain";
  box.geometry = scene::BoxWall{{0, 0, 0}, {side, side, side}, {}};
  c.walls.push_back(box);
  c.domain.min = {-0.01, -0.01, -0.01};
  c.domain.max = {side + 0.01, side + 0.01, side + 0.01};
  c.simulation.gravity = {0, 0, 0};
  c.simulation.time_step.fraction_of_critical = 0.2;
  c.simulation.duration = 1.0;
  c.simulation.skin = skin;
  return c;
}

std::vector<Pair> listed_pairs(const NeighborList& nl) {
  std::vector<Pair> out;
  for (std::size_t i = 0; i + 1 < nl.start.size(); ++i)
    for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k)
      out.emplace_back(static_cast<ParticleIndex>(i), nl.j[k]);
  std::sort(out.begin(), out.end());
  return out;
}

bool touching(const ParticleState& p, ParticleIndex i, ParticleIndex j) {
  const double rsum = p.radius[i] + p.radius[j];
  return (p.position[i] - p.position[j]).squaredNorm() < rsum * rsum;
}

struct Counts {
  long rebuilds = 0;
  long max_contacts = 0;
  long contact_steps = 0;
};

// Steps the scene, comparing the list with brute force at every step.
Counts check_against_brute_force(const SceneConfig& cfg, int steps) {
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(cfg, opt);
  const ParticleState& p = sim.particles();
  double r_min = 1e300, r_max = 0;
  for (double r : p.radius) {
    r_min = std::min(r_min, r);
    r_max = std::max(r_max, r);
  }
  EXPECT_GT(r_max / r_min, 12.0) << "the packing should span most of the 1:20 size range";
  Counts counts;
  long builds = sim.neighbors().builds;
  for (int s = 0; s <= steps; ++s) {
    if (s > 0) sim.step();
    const NeighborList& nl = sim.neighbors();
    const std::vector<Pair> listed = listed_pairs(nl);
    if (s == 0 || nl.builds != builds) {
      // Right after a build: exactly the pairs with gap < skin.
      if (s > 0) ++counts.rebuilds;
      builds = nl.builds;
      const auto reference = brute_force_pairs(p, nl.skin);
      EXPECT_EQ(listed, reference) << "step " << s << ": list differs from brute force after a rebuild";
    }
    // Every touching pair is listed.
    std::vector<Pair> touching_listed;
    for (const Pair& q : listed)
      if (touching(p, q.first, q.second)) touching_listed.push_back(q);
    const auto touching_brute = brute_force_pairs(p, 0.0);
    EXPECT_EQ(touching_listed, touching_brute) << "step " << s << ": a contact is missing from the list";
    if (touching_listed != touching_brute) break;
    // Every sphere touching a wall has that wall listed.
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p.moving(i)) continue;
      for (std::size_t w = 0; w < sim.walls().size(); ++w) {
        Vec3 n;
        if (sim.walls()[w].gap(p.position[i], p.radius[i], n) >= 0) continue;
        bool found = false;
        for (std::uint32_t e = nl.wall_start[i]; e < nl.wall_start[i + 1]; ++e) found |= nl.wall[e] == w;
        EXPECT_TRUE(found) << "step " << s << ": wall contact " << i << "-" << w << " missing";
      }
    }
    counts.max_contacts = std::max<long>(counts.max_contacts, static_cast<long>(touching_brute.size()));
    counts.contact_steps += touching_brute.empty() ? 0 : 1;
  }
  return counts;
}

TEST(NeighborList, UniformGrading1To20MatchesBruteForceEveryStep) {
  const auto cfg = polydisperse_box(scene::UniformGrading{0.001, 0.02}, 400, 0.12, 2.0, 21);
  const Counts c = check_against_brute_force(cfg, 300);
  std::printf("[neighbour uniform] rebuilds %ld, max contacts %ld, steps with contacts %ld\n",
              c.rebuilds, c.max_contacts, c.contact_steps);
  EXPECT_GE(c.rebuilds, 10);
  EXPECT_GT(c.max_contacts, 5);
}

TEST(NeighborList, SieveGrading1To20MatchesBruteForceEveryStep) {
  const scene::SieveGrading sieve{{{0.001, 0}, {0.002, 10}, {0.005, 40}, {0.01, 70}, {0.02, 100}}};
  const auto cfg = polydisperse_box(sieve, 2000, 0.06, 2.0, 22);
  const Counts c = check_against_brute_force(cfg, 200);
  std::printf("[neighbour sieve] rebuilds %ld, max contacts %ld, steps with contacts %ld\n",
              c.rebuilds, c.max_contacts, c.contact_steps);
  EXPECT_GE(c.rebuilds, 10);
  EXPECT_GT(c.max_contacts, 5);
}

TEST(NeighborList, LargeSkinMatchesBruteForceEveryStep) {
  // A skin of several small radii: rebuilds are rare, so most steps rely on the skin.
  const auto cfg = polydisperse_box(scene::UniformGrading{0.001, 0.02}, 400, 0.12, 2.0, 23, 0.002);
  const Counts c = check_against_brute_force(cfg, 300);
  std::printf("[neighbour skin] rebuilds %ld, max contacts %ld\n", c.rebuilds, c.max_contacts);
  EXPECT_GE(c.rebuilds, 1);
  EXPECT_GT(c.max_contacts, 5);
}

// A bed on a floor, dragged sideways so that its contacts (with the floor and between spheres)
// carry tangential springs, many of them sliding.
SceneConfig sliding_bed() {
  scene::SettleSpec spec;
  spec.particles = 500;
  SceneConfig c = scene::settle_scene(spec);
  return c;
}

void drag(Simulation& sim) {
  auto& p = sim.mutable_particles();
  for (std::size_t i = 0; i < p.size(); ++i) p.velocity[i].x() += 0.3;
}

bool same_contacts(const std::vector<ContactRecord>& a, const std::vector<ContactRecord>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].id_i != b[k].id_i || a[k].id_j != b[k].id_j || a[k].overlap != b[k].overlap ||
        a[k].point != b[k].point || a[k].force_i != b[k].force_i)
      return false;
  }
  return true;
}

TEST(NeighborList, HistorySurvivesForcedRebuildsBitForBit) {
  RunOptions opt;
  opt.threads = 1;
  Simulation a(sliding_bed(), opt), b(sliding_bed(), opt);
  for (int s = 0; s < 300; ++s) {
    a.step();
    b.step();
  }
  drag(a);
  drag(b);
  for (int s = 0; s < 20; ++s) {
    a.step();
    b.step();
  }
  // Many contacts with a stretched tangential spring, some at the Coulomb limit.
  long springs = 0, sliding = 0;
  const auto ca = a.contacts();
  const ParticleState& p = a.particles();
  std::vector<std::size_t> index_of_id(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) index_of_id[p.id[i]] = i;
  for (const auto& r : ca) {
    const Vec3 xi = p.position[index_of_id[r.id_i]];
    Vec3 n;
    if (r.id_j >= 0) {
      n = p.position[index_of_id[r.id_j]] - xi;
      n.normalize();
    } else {
      n = -a.walls()[-1 - r.id_j].normal;
    }
    const double fn = -r.force_i.dot(n);
    const double ft = (r.force_i + fn * n).norm();
    if (ft > 1e-3 * std::abs(fn)) ++springs;
    if (fn > 0 && ft > 0.49 * fn) ++sliding;
  }
  std::printf("[neighbour history] %zu contacts, %ld with tangential force, %ld at mu f_n\n",
              ca.size(), springs, sliding);
  ASSERT_GT(springs, 50);
  ASSERT_GT(sliding, 5);

  const long builds_a = a.neighbors().builds, builds_b = b.neighbors().builds;
  ASSERT_EQ(builds_a, builds_b);
  ASSERT_TRUE(same_contacts(a.contacts(), b.contacts()));
  for (int s = 0; s < 50; ++s) {
    b.invalidate_neighbors();
    a.step();
    b.step();
    ASSERT_TRUE(same_contacts(a.contacts(), b.contacts())) << "contact forces differ after forced rebuild " << s;
    ASSERT_EQ(a.particles().position, b.particles().position) << "step " << s;
    ASSERT_EQ(a.particles().angular_velocity, b.particles().angular_velocity) << "step " << s;
  }
  EXPECT_EQ(b.neighbors().builds - builds_b, 50);
  EXPECT_LT(a.neighbors().builds - builds_a, 25);
}

TEST(NeighborList, BuildCarriesHistoryOfPersistingPairs) {
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(sliding_bed(), opt);
  for (int s = 0; s < 300; ++s) sim.step();
  drag(sim);
  for (int s = 0; s < 20; ++s) sim.step();
  const NeighborList& before = sim.neighbors();
  NeighborList after = before;
  after.build(sim.particles(), sim.walls());
  EXPECT_EQ(after.builds, before.builds + 1);
  ASSERT_EQ(after.start, before.start);  // same positions, same skin: same pairs
  ASSERT_EQ(after.j, before.j);
  ASSERT_EQ(after.wall, before.wall);
  long nonzero = 0;
  for (double h : before.history) nonzero += h != 0.0 ? 1 : 0;
  for (double h : before.wall_history) nonzero += h != 0.0 ? 1 : 0;
  EXPECT_GT(nonzero, 100);
  EXPECT_EQ(after.history, before.history);
  EXPECT_EQ(after.wall_history, before.wall_history);
}

}  // namespace
}  // namespace soil_dem
