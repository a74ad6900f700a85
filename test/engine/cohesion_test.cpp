// Cohesive contact roles against their closed forms: Luding's hysteretic law (Luding 2008) along a
// prescribed load-unload-pull path and in a head-on impact (restitution sqrt(k1/k2)), and the
// linear capillary bridge of Obermayr & Dressler n.d. (force vs separation,
// rupture distance, energy; docs/references.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "soil_dem/contact/contact_law.h"
#include "soil_dem/contact/pair_params.h"
#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/neighbor/neighbor_list.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

using contact::CohesiveNormal;
using contact::ContactInput;
using contact::ContactLaw;
using contact::LinearCapillary;
using contact::NoRolling;
using contact::NoTangential;

constexpr double kK1 = 1e5, kK2 = 5e5, kKc = 2e5, kPhi = 0.05;  // N/m, N/m, N/m, -
constexpr double kRadius = 0.01;                                 // m

scene::SceneConfig luding_scene(double kc, double restitution = 1.0) {
  scene::SceneConfig c;
  c.source = "cohesion_test";
  c.materials.push_back(test_scenes::material("clay", 2000.0, 1e7, 0.3));
  scene::InteractionConfig ic = test_scenes::linear("clay", "clay", kK1, restitution);
  ic.friction = 0;
  ic.cohesion.model = scene::CohesionModel::luding;
  ic.cohesion.unloading_stiffness = kK2;
  ic.cohesion.cohesive_stiffness = kc;
  ic.cohesion.plastic_overlap_fraction = kPhi;
  c.interactions.push_back(ic);
  return c;
}

// Luding's branches written out independently of the role: the force for overlap d after the
// path has reached delta_max, and the delta_max the path leaves behind.
struct Reference {
  double k1, k2max, kc, dp;
  double k2(double dmax) const { return dmax >= dp ? k2max : k1 + (k2max - k1) * dmax / dp; }
  double dmax = 0;
  double step(double d) {
    if (d >= dmax) {
      dmax = d;
      return k1 * d;
    }
    const double k = k2(dmax);
    const double f = k * (d - (1 - k1 / k) * dmax);
    if (f > -kc * d) return f;
    // On -kc d: the un/reloading line through (d, -kc d) with slope k2(dmax) sets dmax. Solved
    // by bisection here (the role uses the closed form).
    double lo = d, hi = dmax;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double km = k2(mid);
      // A larger delta_max moves the line down: above -kc d means delta_max is still too small.
      (km * (d - (1 - k1 / km) * mid) + kc * d > 0 ? lo : hi) = mid;
    }
    dmax = 0.5 * (lo + hi);
    return -kc * d;
  }
};

TEST(LudingCohesion, LoadUnloadPullCycleFollowsTheBranches) {
  const PairTable table = build_pair_table(luding_scene(kKc));
  const PairParams& p = table(0, 0);
  using Law = ContactLaw<CohesiveNormal, NoTangential, NoRolling>;
  ContactInput c{};
  c.n = Vec3::UnitX();
  c.r_eff = 0.5 * kRadius;  // two equal spheres
  c.r_scale = kRadius;
  c.m_eff = 1.0;
  c.v_rel = Vec3::Zero();  // no dashpot: the elastic branches alone
  c.dt = 1e-6;
  const double dp = kK2 / (kK2 - kK1) * kPhi * 2.0 * c.r_eff;  // plastic limit overlap
  Reference ref{kK1, kK2, kKc, dp};

  // Path: load to 0.4 dp (k2 interpolated), unload through zero force into the pull until the
  // cohesive branch, follow it towards 0, reload past the old maximum to 1.5 dp (k2 = k2max),
  // unload and pull again to the separation.
  std::vector<double> path;
  auto ramp = [&](double a, double b, int n) {
    for (int i = 1; i <= n; ++i) path.push_back(a + (b - a) * i / n);
  };
  ramp(0, 0.4 * dp, 400);
  ramp(0.4 * dp, 0.02 * dp, 800);
  ramp(0.02 * dp, 1.5 * dp, 1000);
  ramp(1.5 * dp, 0.001 * dp, 1000);
  double h[1] = {0};
  double f_min = 0;
  bool saw_pull = false, saw_cohesive = false, saw_reload = false;
  double prev = 0;
  for (double d : path) {
    c.overlap = d;
    const double dmax_before = ref.dmax;
    const double expected = ref.step(d);
    const auto out = Law::evaluate<false>(p, c, h);
    ASSERT_NEAR(out.normal_force, expected, 1e-9 * kK2 * dp) << "overlap " << d;
    ASSERT_NEAR(h[0], ref.dmax, 1e-9 * dp) << "overlap " << d;
    f_min = std::min(f_min, out.normal_force);
    saw_pull |= out.normal_force < 0;
    saw_cohesive |= std::abs(out.normal_force + kKc * d) < 1e-12 * kK2 * dp && d < prev;
    saw_reload |= d > prev && d < dmax_before && out.normal_force > -kKc * d;
    prev = d;
  }
  EXPECT_TRUE(saw_pull && saw_cohesive && saw_reload);

  // Pull-off force of the last unloading, from k2max (d - delta0) = -kc d:
  // f_min = -kc k2 delta0 / (k2 + kc), delta0 = (1 - k1/k2) delta_max.
  const double delta0 = (1 - kK1 / kK2) * 1.5 * dp;
  const double pull_off = -kKc * kK2 * delta0 / (kK2 + kKc);
  // The path passes the corner within one increment (1.5 dp / 1000) and cannot pull harder.
  EXPECT_NEAR(f_min, pull_off, 2e-3 * std::abs(pull_off));
  EXPECT_GE(f_min, pull_off * (1 + 1e-12));
}

// Head-on impact without dashpot and without adhesion: loading on k1 and unloading on k2 give
// the restitution sqrt(k1/k2) (Luding 2008) once delta_max passes delta_p; the energy
// lost is booked as plastic work in friction_dissipation.
TEST(LudingCohesion, ImpactRestitutionIsSqrtK1OverK2) {
  scene::SceneConfig c = luding_scene(0.0);
  c.domain.min = {-1, -1, -1};
  c.domain.max = {1, 1, 1};
  c.simulation.gravity = {0, 0, 0};
  c.simulation.time_step.fraction_of_critical = 0.02;
  c.simulation.skin = 1e-3;
  const double v = 3.0;  // m/s each, toward each other
  scene::ExplicitParticles ex;
  ex.material = "clay";
  ex.spheres.push_back({{-kRadius - 1e-4, 0, 0}, kRadius, {v, 0, 0}, {}, false});
  ex.spheres.push_back({{kRadius + 1e-4, 0, 0}, kRadius, {-v, 0, 0}, {}, false});
  c.particles.push_back(ex);
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(c, opt);
  const double m = sim.particles().mass[0];
  const double dmax = 2 * v * std::sqrt(0.5 * m / kK1);
  const double dp = kK2 / (kK2 - kK1) * kPhi * kRadius;
  ASSERT_GT(dmax, dp) << "the test needs k2 = k2max";
  const double e0 = sim.energies().total();
  while (sim.time() < 0.05) sim.step();
  const double v_out = sim.particles().velocity[1].x() - sim.particles().velocity[0].x();
  const double e_expected = std::sqrt(kK1 / kK2);
  EXPECT_NEAR(v_out / (2 * v), e_expected, 5e-3 * e_expected);
  const EnergyReport e = sim.energies();
  // The plastic work is the residual of the contact work and the stored energy (0 after the
  // impact): the kinetic energy lost, e0 (1 - k1/k2).
  EXPECT_NEAR(e.friction_dissipation, e0 * (1 - kK1 / kK2), 1e-2 * e0);
  EXPECT_EQ(e.elastic, 0.0);
}

// --- Capillary -------------------------------------------------------------------------------

constexpr double kFc = 0.02, kRupture = 0.004;  // N, m

scene::SceneConfig capillary_scene(double gap) {
  scene::SceneConfig c;
  c.source = "capillary_test";
  c.materials.push_back(test_scenes::material("silt", 2000.0, 1e7, 0.3));
  scene::InteractionConfig ic = test_scenes::linear("silt", "silt", 1e3, 1.0);
  ic.friction = 0;
  ic.cohesion.model = scene::CohesionModel::capillary;
  ic.cohesion.max_force = kFc;
  ic.cohesion.rupture_distance = kRupture;
  c.interactions.push_back(ic);
  c.domain.min = {-1, -1, -1};
  c.domain.max = {1, 1, 1};
  c.simulation.gravity = {0, 0, 0};
  c.simulation.time_step.fraction_of_critical = 0.01;
  c.simulation.skin = 1e-4;  // far below the rupture distance: the range must widen the list
  scene::ExplicitParticles ex;
  ex.material = "silt";
  ex.spheres.push_back({{0, 0, 0}, kRadius, {}, {}, false});
  ex.spheres.push_back({{2 * kRadius + gap, 0, 0}, kRadius, {}, {}, false});
  c.particles.push_back(ex);
  return c;
}

double capillary_closed_form(double delta) {
  if (delta >= 0) return kFc;
  if (delta <= -kRupture) return 0;
  return kFc * (1 + delta / kRupture);
}

TEST(CapillaryCohesion, ForceVsSeparationMatchesClosedForm) {
  RunOptions opt;
  opt.threads = 1;
  // From overlap to beyond the rupture distance; the force is that of the initial evaluation.
  for (double gap : {-2e-4, -1e-5, 1e-6, 5e-4, 1e-3, 2e-3, 3e-3, 3.9e-3, 3.999e-3, 4.001e-3, 6e-3}) {
    Simulation sim(capillary_scene(gap), opt);
    const double fx = sim.particles().force[0].x();  // +x: toward the partner
    const double elastic = gap < 0 ? 1e3 * -gap : 0.0;
    EXPECT_NEAR(fx, capillary_closed_form(-gap) - elastic, 1e-12) << "gap " << gap;
    EXPECT_NEAR(sim.particles().force[1].x(), -fx, 1e-15) << "gap " << gap;
  }
}

// Released at rest inside the bridge's reach, the pair is pulled together, bounces elastically
// and is pulled back: no dashpot, so the potential -f_c (d_r + delta)^2 / (2 d_r) must balance the
// kinetic energy; the furthest separation returns to the start gap.
TEST(CapillaryCohesion, BridgeEnergyIsConserved) {
  const double gap0 = 0.5 * kRupture;
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(capillary_scene(gap0), opt);
  const double e_bridge = -kFc * (kRupture - gap0) * (kRupture - gap0) / (2 * kRupture);
  EXPECT_NEAR(sim.energies().elastic, e_bridge, 1e-15);
  const double e0 = sim.energies().total();
  double max_ke = 0, max_gap_late = 0;
  const double t_end = 0.6;
  while (sim.time() < t_end) {
    sim.step();
    const EnergyReport e = sim.energies();
    max_ke = std::max(max_ke, e.kinetic());
    ASSERT_NEAR(e.balance(), e0, 5e-3 * std::abs(e0)) << "t = " << sim.time();
    if (sim.time() > 0.3) {
      const double gap = sim.particles().position[1].x() - sim.particles().position[0].x() - 2 * kRadius;
      max_gap_late = std::max(max_gap_late, gap);
    }
  }
  // Kinetic energy at touching = the bridge energy released: f_c d_r / 2 - |e_bridge|.
  const double ke_touch = kFc * kRupture / 2 + e_bridge;
  EXPECT_GT(max_ke, ke_touch);
  EXPECT_NEAR(max_gap_late, gap0, 0.02 * gap0);
}

TEST(CapillaryCohesion, NoForceBeyondRupture) {
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(capillary_scene(1.01 * kRupture), opt);
  for (int s = 0; s < 100; ++s) sim.step();
  EXPECT_EQ(sim.particles().velocity[0].norm(), 0.0);
  EXPECT_EQ(sim.energies().elastic, 0.0);
}

// The list must hold every pair whose gap is inside the bridge's reach at every step, not only
// the touching ones: right after a build it is exactly the pairs with gap < d_r + skin.
TEST(CapillaryCohesion, NeighbourListKeepsEveryPairInReach) {
  scene::SceneConfig c = capillary_scene(0.0);
  c.particles.clear();
  scene::LatticeParticles lp;
  lp.material = "silt";
  lp.region = scene::BoxRegion{{0, 0, 0}, {0.06, 0.06, 0.06}};
  lp.radius = 0.004;
  lp.spacing = 0.01;  // gap 0.002 m, inside the 0.004 m reach
  lp.jitter = 0.0005;
  c.particles.push_back(lp);
  c.simulation.skin = 5e-4;
  c.simulation.time_step.fraction_of_critical = 0.2;
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(c, opt);
  Rng rng(5);
  for (auto& v : sim.mutable_particles().velocity) v = Vec3(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
  sim.invalidate_neighbors();
  const ParticleState& p = sim.particles();
  long builds = -1, checked_builds = 0;
  for (int step = 0; step < 300; ++step) {
    sim.step();
    const NeighborList& nl = sim.neighbors();
    std::vector<std::pair<ParticleIndex, ParticleIndex>> listed;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) listed.emplace_back(i, nl.j[k]);
    if (nl.builds != builds) {
      builds = nl.builds;
      ++checked_builds;
      ASSERT_EQ(listed, brute_force_pairs(p, nl.skin + kRupture)) << "step " << step;
    }
    for (const auto& q : brute_force_pairs(p, kRupture))
      ASSERT_TRUE(std::binary_search(listed.begin(), listed.end(), q)) << "step " << step << ": pair " << q.first
                                                                       << "-" << q.second << " missing";
  }
  EXPECT_GT(checked_builds, 5);
}

TEST(ContactLawNames, CompositionIsNamed) {
  using L1 = ContactLaw<contact::HertzNormal, contact::CoulombTangential, contact::SpringRolling>;
  EXPECT_EQ(L1::name(), "HertzNormal + CoulombTangential + SpringRolling");
  EXPECT_EQ(L1::kHistory, 6);
  using L2 = ContactLaw<CohesiveNormal, contact::CoulombTangential, NoRolling, LinearCapillary>;
  EXPECT_EQ(L2::kHistory, 4);
  EXPECT_EQ(L2::kTangentialOffset, 1);
  const PairTable t = build_pair_table(luding_scene(kKc));
  EXPECT_EQ(describe_pair(t(0, 0)),
            "LudingNormal(k1=1e+05 N/m, k2max=5e+05 N/m, kc=2e+05 N/m, phi_f=0.05)");
}

}  // namespace
}  // namespace soil_dem
