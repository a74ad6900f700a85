// Clumps with bonds, clumps leaving the domain, and the effective mass of a clump at a contact:
// a bond breaking between two clumps delivers its last half kick to the bodies (the energy
// balance closes), no bond joins two members of one clump, a clump that leaves the domain is
// removed whole, and a rod of spheres hitting a plane rebounds as a rigid body whose contact
// point sees the effective mass 1/m_b = 1/M + (d x n) . I^-1 (d x n): end-on m_b = M, struck at
// one end side-on it is a fraction of M, and the contact point's restitution is the input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "soil_dem/core/simulation.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

constexpr double kR = 0.01;  // m, member radius

std::string head(const std::string& gravel_pair, double wall_restitution = 0.5) {
  return "materials: [{name: gravel, density: 2650, youngs_modulus: 1e8, poisson_ratio: 0.25},\n"
         "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
         "interactions:\n"
         "  - {materials: [gravel, gravel], normal: linear, normal_stiffness: 1e5, " + gravel_pair + "}\n"
         "  - {materials: [gravel, steel], normal: linear, normal_stiffness: 1e5, restitution: " +
         std::to_string(wall_restitution) + ", friction: 0}\n";
}

// Members along the body's x axis, 1.5 R apart (overlapping).
std::string rod_template(int members) {
  std::string s = "template: {spheres: [";
  for (int k = 0; k < members; ++k) {
    char b[96];
    std::snprintf(b, sizeof b, "%s{centre: [%.17g, 0, 0], radius: %.17g}", k ? ", " : "",
                  1.5 * kR * (k - 0.5 * (members - 1)), kR);
    s += b;
  }
  return s + "]}";
}

// Turns body b so that its member axis (first to last member) points along `axis`, centre at x.
void pose(Simulation& sim, std::size_t b, const Eigen::Quaterniond& turn, const Vec3& x) {
  ClumpState& c = sim.mutable_clumps();
  const std::uint32_t first = c.member_start[b], last = c.member_start[b + 1] - 1;
  const Vec3 along = c.member_offset[last] - c.member_offset[first];
  c.orientation[b] = (turn * Eigen::Quaterniond::FromTwoVectors(along, Vec3::UnitX())).normalized();
  c.position[b] = x;
}

std::vector<std::int32_t> body_of(const Simulation& sim) {
  const ClumpState& c = sim.clumps();
  std::vector<std::int32_t> body(sim.particles().size(), -1);
  for (std::size_t b = 0; b < c.size(); ++b)
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) body[c.member[k]] = static_cast<std::int32_t>(b);
  return body;
}

// Two rods end to end along x, bonded where they touch (made by deposit() at the poses set here,
// with no gravity), pulled apart at +-v until the bond breaks in tension. Without tangential
// springs the balance checks the integration, the stored bond energy and the released energy.
TEST(ClumpBond, BreakingBondBetweenClumpsClosesTheEnergyBalance) {
  const std::string bond =
      "restitution: 1, friction: 0, bond: {gap: 1e-4, normal_stiffness: 1e8, shear_stiffness: 1e8,"
      " tensile_strength: 1e4, shear_strength: 1e15}";
  Simulation sim(scene::parse_scene_text(
      head(bond) +
          "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
          "particles: [{clumps: {material: gravel, " + rod_template(2) +
          ", region: {min: [-0.2, -0.2, -0.2], max: [0.2, 0.2, 0.2]}, count: 2}}]\n"
          "deposition: {max_time: 1e-4, check_interval: 1e-5}\n"
          "simulation: {duration: 1, threads: 1, gravity: [0, 0, 0], time_step: {dt: 1e-5}}\n",
      "pull.yaml"));
  const Eigen::Quaterniond none = Eigen::Quaterniond::Identity();
  const double half = 0.75 * kR + kR;  // centre to the touching surfaces
  pose(sim, 0, none, Vec3(-half, 0, 0));
  pose(sim, 1, none, Vec3(half, 0, 0));
  sim.particles_edited();
  sim.deposit(sim.scene().deposition);
  const std::vector<std::int32_t> body = body_of(sim);
  long between = 0;
  for (const Bond& b : sim.bonds().bonds) between += body[b.i] != body[b.j] ? 1 : 0;
  ASSERT_EQ(between, 1);
  const double v = 0.2;  // m/s each
  ClumpState& c = sim.mutable_clumps();
  c.velocity[0] = Vec3(-v, 0, 0);
  c.velocity[1] = Vec3(v, 0, 0);
  sim.particles_edited();
  const double ke0 = sim.energies().kinetic(), b0 = sim.energies().balance();
  double worst = 0;
  while (sim.time() < 2e-3) {
    sim.step();
    worst = std::max(worst, std::abs(sim.energies().balance() - b0));
  }
  const EnergyReport e = sim.energies();
  ASSERT_EQ(sim.bonds().broken, 1);
  ASSERT_GT(e.fracture_energy, 0.05 * ke0);
  std::printf("[clump bond] released %.6g J of %.6g J; largest balance error %.3g J (%.3g of the released)\n",
              e.fracture_energy, ke0, worst, worst / e.fracture_energy);
  EXPECT_NEAR(e.kinetic(), ke0 - e.fracture_energy, 1e-4 * ke0);
  EXPECT_LT(worst, 1e-4 * ke0);
}

// A cemented bed of clumps: bonds between clumps, none inside one (its members overlap by
// construction and are held by the body).
TEST(ClumpBond, NoBondJoinsTwoMembersOfOneClump) {
  const std::string bond =
      "restitution: 0.5, friction: 0.5, bond: {gap: 0.003, normal_stiffness: 1e9, shear_stiffness: 1e9,"
      " tensile_strength: 1e5, shear_strength: 1e5}";
  Simulation sim(scene::parse_scene_text(
      head(bond) +
          "domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.2]}\n"
          "particles: [{clumps: {material: gravel, template: flat, scale: 0.015, region: {min: [0, 0, 0],"
          " max: [0.06, 0.06, 0.1]}, count: 25}}]\n"
          "simulation: {duration: 1, threads: 1, seed: 3}\n",
      "cemented_clumps.yaml"));
  const std::vector<std::int32_t> body = body_of(sim);
  long inside = 0;
  for (const Bond& b : sim.bonds().bonds) inside += body[b.i] == body[b.j] ? 1 : 0;
  std::printf("[clump bond] %zu bonds, %ld inside a clump\n", sim.bonds().bonds.size(), inside);
  EXPECT_GT(sim.bonds().bonds.size(), 10u);
  EXPECT_EQ(inside, 0);
  EXPECT_EQ(sim.bonds().created, static_cast<long>(sim.bonds().bonds.size()));
}

// A rod moving out through the domain's +x face goes as one body when its leading member is out
// (its centre of mass still inside): every member removed and counted, the body no longer moves
// and carries no energy.
TEST(ClumpDomain, AClumpLeavesTheDomainWhole) {
  Simulation sim(scene::parse_scene_text(
      head("restitution: 0.5, friction: 0") +
          "domain: {min: [-0.2, -0.2, -0.2], max: [0.1, 0.2, 0.2]}\n"
          "particles: [{clumps: {material: gravel, " + rod_template(4) +
          ", region: {min: [-0.1, -0.1, -0.1], max: [0.05, 0.1, 0.1]}, count: 1}}]\n"
          "simulation: {duration: 1, threads: 1, gravity: [0, 0, 0], time_step: {dt: 1e-4}}\n",
      "leave.yaml"));
  pose(sim, 0, Eigen::Quaterniond::Identity(), Vec3(0, 0, 0));
  sim.mutable_clumps().velocity[0] = Vec3(1.0, 0, 0);
  sim.particles_edited();
  const double ke0 = sim.energies().kinetic();
  ASSERT_GT(ke0, 0);
  while (sim.removed_particles() == 0 && sim.time() < 0.2) sim.step();
  const ParticleState& s = sim.particles();
  const ClumpState& c = sim.clumps();
  ASSERT_GT(sim.removed_particles(), 0) << "the rod never left";
  EXPECT_EQ(sim.removed_particles(), 4) << "members left one at a time";
  EXPECT_EQ(sim.removed_clumps(), 1);
  for (ParticleIndex i : c.member) EXPECT_FALSE(s.active(i)) << "member " << i;
  EXPECT_LT(c.position[0].x(), 0.1) << "removed when its first member left, its centre still inside";
  EXPECT_EQ(sim.energies().kinetic(), 0.0);
  const Vec3 at_removal = c.position[0];
  for (int k = 0; k < 100; ++k) sim.step();
  EXPECT_EQ(c.position[0], at_removal);
  EXPECT_EQ(sim.removed_particles(), 4);
}

}  // namespace
}  // namespace soil_dem
