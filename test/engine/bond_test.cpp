// Parallel bonds (Potyondy & Cundall 2004) against closed forms: a cantilever of bonded spheres
// under a tip load deflects as an Euler-Bernoulli beam of bending stiffness EI = k_n I s; a bond
// breaks when its tensile or shear stress reaches the strength, releasing its elastic energy
// F^2 / (2 k A), and the energy balance (kinetic + stored + released) closes across the break.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "soil_dem/contact/bonds.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/timeseries_writer.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

constexpr double kR = 0.01;  // m, sphere radius

scene::BondConfig bond(double kn, double ks, double sigma_c, double tau_c, double gap) {
  scene::BondConfig b;
  b.gap = gap;
  b.normal_stiffness = kn;
  b.shear_stiffness = ks;
  b.radius_multiplier = 1.0;
  b.tensile_strength = sigma_c;
  b.shear_strength = tau_c;
  return b;
}

scene::InteractionConfig bonded_pair(const std::string& a, const std::string& b, const scene::BondConfig& bc) {
  scene::InteractionConfig ic = test_scenes::linear(a, b, 1e5, 1.0);
  ic.friction = 0;
  ic.bond = bc;
  return ic;
}

// Ten bonds along x, sphere 0 fixed (the clamp), gravity on a light chain with a heavy tip.
TEST(ParallelBond, CantileverDeflectsAsEulerBernoulli) {
  const int n = 11;
  const double spacing = 2.001 * kR;  // a hair apart: the contact law stays out of it
  const double kn = 1e10, ks = 1e10;   // Pa/m
  const double rho_light = 500, rho_tip = 2e4, g = 9.81;
  scene::SceneConfig c;
  c.source = "bond_test";
  c.materials.push_back(test_scenes::material("light", rho_light, 1e7, 0.3));
  c.materials.push_back(test_scenes::material("tip", rho_tip, 1e7, 0.3));
  const scene::BondConfig bc = bond(kn, ks, 1e15, 1e15, 0.002 * kR);
  c.interactions.push_back(bonded_pair("light", "light", bc));
  c.interactions.push_back(bonded_pair("light", "tip", bc));
  c.interactions.push_back(bonded_pair("tip", "tip", bc));
  c.domain.min = {-1, -1, -1};
  c.domain.max = {1, 1, 1};
  c.simulation.gravity = {0, 0, -g};
  c.simulation.global_damping = 0.5;
  c.simulation.time_step.fraction_of_critical = 0.3;
  scene::ExplicitParticles chain, tip;
  chain.material = "light";
  tip.material = "tip";
  for (int k = 0; k < n - 1; ++k) chain.spheres.push_back({{k * spacing, 0, 0}, kR, {}, {}, k == 0});
  tip.spheres.push_back({{(n - 1) * spacing, 0, 0}, kR, {}, {}, false});
  c.particles.push_back(chain);
  c.particles.push_back(tip);
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(c, opt);
  ASSERT_EQ(sim.bonds().bonds.size(), static_cast<std::size_t>(n - 1));
  EXPECT_EQ(sim.time_step().critical_source, "parallel bonds (10)");
  while (sim.time() < 1.5) sim.step();
  const ParticleState& s = sim.particles();
  ASSERT_LT(s.velocity[n - 1].norm(), 1e-5) << "not settled";

  // Euler-Bernoulli, clamped at the fixed sphere's centre, point loads P_k at x_k:
  // w(L) = sum_k P_k x_k^2 (3L - x_k) / (6 EI), EI = k_n I s (a bond is a beam segment of
  // length s whose section has I = pi R^4 / 4 and modulus E = k_n s).
  const double second_moment = 0.25 * M_PI * std::pow(kR, 4);
  const double ei = kn * second_moment * spacing;
  const double length = (n - 1) * spacing;
  double w_tip = 0;
  for (int k = 1; k < n; ++k) {
    const double x = k * spacing;
    const double p = s.mass[k] * g;
    w_tip += p * x * x * (3 * length - x) / (6 * ei);
  }
  const double measured = -s.position[n - 1].z();
  EXPECT_LT(w_tip, 0.01 * length) << "small deflection";
  std::printf("cantilever: tip deflection %.6g m, Euler-Bernoulli %.6g m, ratio %.4f\n", measured, w_tip,
              measured / w_tip);
  EXPECT_NEAR(measured / w_tip, 1.0, 0.05) << "measured " << measured << " m, beam theory " << w_tip << " m";
}

struct PullResult {
  double ke0 = 0, ke_end = 0, released = 0, last_stress = 0, max_balance_error = 0;
  long broken = 0;
  std::size_t bonds_left = 0;
  double rest_area = 0;
};

// Sphere 1 leaves fixed sphere 0 at speed v along `dir`; the bond holds it back until it breaks.
PullResult pull(const Vec3& dir, double sigma_c, double tau_c, bool shear_stress, double kn, double ks,
                double dt, const std::string& csv = "") {
  scene::SceneConfig c;
  c.source = "bond_test";
  c.materials.push_back(test_scenes::material("rock", 2000, 1e7, 0.3));
  c.interactions.push_back(bonded_pair("rock", "rock", bond(kn, ks, sigma_c, tau_c, 0.0)));
  c.domain.min = {-1, -1, -1};
  c.domain.max = {1, 1, 1};
  c.simulation.gravity = {0, 0, 0};
  c.simulation.time_step.dt = dt;
  scene::ExplicitParticles ex;
  ex.material = "rock";
  ex.spheres.push_back({{0, 0, 0}, kR, {}, {}, true});
  ex.spheres.push_back({{2 * kR, 0, 0}, kR, {dir.x(), dir.y(), dir.z()}, {}, false});
  c.particles.push_back(ex);
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(c, opt);
  PullResult r;
  EXPECT_EQ(sim.bonds().bonds.size(), 1u);
  r.ke0 = sim.energies().kinetic();
  while (sim.time() < 1e-3) {
    if (!sim.bonds().bonds.empty()) {
      const Bond& b = sim.bonds().bonds[0];
      r.last_stress = shear_stress ? b.shear_stress() : b.tensile_stress();
    }
    sim.step();
    const EnergyReport e = sim.energies();
    r.max_balance_error = std::max(r.max_balance_error, std::abs(e.balance() - r.ke0));
  }
  if (!csv.empty()) {
    scene::TimeSeriesOutput ts;
    ts.interval = 1;
    ts.quantities = {scene::SeriesQuantity::step, scene::SeriesQuantity::broken_bonds};
    io::TimeSeriesWriter w(ts, csv, sim);
    w.write(sim);
  }
  r.ke_end = sim.energies().kinetic();
  r.released = sim.energies().fracture_energy;
  r.broken = sim.bonds().broken;
  r.bonds_left = sim.bonds().bonds.size();
  return r;
}

TEST(ParallelBond, BreaksAtTensileStrengthAndReleasesItsEnergy) {
  const double kn = 1e9, sigma_c = 1e5, v = 1.0, dt = 1e-7;  // Pa/m, Pa, m/s, s
  const PullResult r = pull(Vec3(v, 0, 0), sigma_c, 1e15, false, kn, kn, dt);
  ASSERT_EQ(r.broken, 1);
  EXPECT_EQ(r.bonds_left, 0u);
  // Last stress seen intact is below the strength by at most one step's increment k_n v dt.
  EXPECT_LT(r.last_stress, sigma_c);
  EXPECT_GT(r.last_stress, sigma_c - 2 * kn * v * dt);
  // Released: the energy of a bar spring at the breaking force, (sigma_c A)^2 / (2 k_n A).
  const double area = M_PI * kR * kR;
  const double e_break = sigma_c * sigma_c * area / (2 * kn);
  EXPECT_GE(r.released, e_break * (1 - 1e-9));
  EXPECT_LE(r.released, e_break * (1 + 4 * kn * v * dt / sigma_c));
  EXPECT_NEAR(r.ke_end, r.ke0 - r.released, 1e-4 * r.ke0);
  EXPECT_LT(r.max_balance_error, 1e-4 * r.ke0);
}

TEST(ParallelBond, BrokenBondsAreInTheTimeSeries) {
  const std::string path = (std::filesystem::temp_directory_path() / "soil_dem_bond_test_series.csv").string();
  const PullResult r = pull(Vec3(1, 0, 0), 1e5, 1e15, false, 1e9, 1e9, 1e-7, path);
  ASSERT_EQ(r.broken, 1);
  std::ifstream in(path);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, "step,broken_bonds");
  EXPECT_EQ(row.substr(row.find(',')), ",1");
  std::filesystem::remove(path);
}

TEST(ParallelBond, BreaksAtShearStrengthAndReleasesItsEnergy) {
  const double ks = 1e9, tau_c = 1e5, v = 1.0, dt = 1e-7;
  const PullResult r = pull(Vec3(0, v, 0), 1e15, tau_c, true, ks, ks, dt);
  ASSERT_EQ(r.broken, 1);
  EXPECT_EQ(r.bonds_left, 0u);
  EXPECT_LT(r.last_stress, tau_c);
  EXPECT_GT(r.last_stress, tau_c - 2 * ks * v * dt);
  // The shear spring alone would hold (tau_c A)^2 / (2 k_s A); the bending the sphere's turn adds
  // makes the released energy larger, never smaller.
  const double area = M_PI * kR * kR;
  EXPECT_GE(r.released, tau_c * tau_c * area / (2 * ks) * (1 - 1e-9));
  EXPECT_NEAR(r.ke_end, r.ke0 - r.released, 1e-4 * r.ke0);
  EXPECT_LT(r.max_balance_error, 1e-4 * r.ke0);
}

TEST(ParallelBond, NoBondsNoPass) {
  scene::SceneConfig c;
  c.source = "bond_test";
  c.materials.push_back(test_scenes::material("rock", 2000, 1e7, 0.3));
  c.interactions.push_back(test_scenes::linear("rock", "rock", 1e5, 1.0));
  c.domain.min = {-1, -1, -1};
  c.domain.max = {1, 1, 1};
  scene::ExplicitParticles ex;
  ex.material = "rock";
  ex.spheres.push_back({{0, 0, 0}, kR, {}, {}, false});
  ex.spheres.push_back({{2 * kR, 0, 0}, kR, {}, {}, false});
  c.particles.push_back(ex);
  Simulation sim(c);
  EXPECT_TRUE(sim.bonds().empty());
  EXPECT_EQ(sim.bonds().created, 0);
}

}  // namespace
}  // namespace soil_dem
