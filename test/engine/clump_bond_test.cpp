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

#include "soil_dem/sim/simulation.h"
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

struct Impact {
  double m = 0, m_b = 0;     // kg, body mass and effective mass at the contact point
  double approach = 0;       // m/s, normal speed of the contact point before
  double rebound = 0;        // m/s, after
  double impulse = 0;        // N s, from the change of the body's momentum
  Vec3 d_cross_n = Vec3::Zero();
  Vec3 delta_l = Vec3::Zero();  // kg m^2/s, change of the body's angular momentum
};

// A 4-member rod falls at 0.5 m/s onto the frictionless plane z = 0, turned by `turn` from lying
// along x; measured over its first contact, with the lowest member as the contact.
Impact rod_impact(const Eigen::Quaterniond& turn) {
  const double e = 0.5, v0 = 0.5;
  Simulation sim(scene::parse_scene_text(
      head("restitution: 0.5, friction: 0", e) +
          "domain: {min: [-0.5, -0.5, -0.5], max: [0.5, 0.5, 0.5]}\n"
          "particles: [{clumps: {material: gravel, " + rod_template(4) +
          ", region: {min: [-0.1, -0.1, 0], max: [0.1, 0.1, 0.2]}, count: 1}}]\n"
          "walls: [{name: ground, material: steel, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}]\n"
          "simulation: {duration: 1, threads: 1, gravity: [0, 0, 0], time_step: {dt: 2e-6}}\n",
      "rod.yaml"));
  pose(sim, 0, turn, Vec3::Zero());
  sim.particles_edited();
  const ParticleState& s = sim.particles();
  ClumpState& c = sim.mutable_clumps();
  std::size_t low = c.member[0];
  for (ParticleIndex i : c.member)
    if (s.position[i].z() < s.position[low].z()) low = i;
  pose(sim, 0, turn, Vec3(0, 0, kR + 0.001 - s.position[low].z()));
  c.velocity[0] = Vec3(0, 0, -v0);
  sim.particles_edited();
  Impact r;
  r.m = c.mass[0];
  const Vec3 n = Vec3::UnitZ();
  const Vec3 v_before = c.velocity[0], l_before = c.angular_momentum[0];
  const Vec3 d = s.position[low] - c.position[0];
  const Eigen::Matrix3d rot = c.orientation[0].toRotationMatrix();
  const Eigen::Matrix3d inv_i = rot * c.inertia[0].cwiseInverse().asDiagonal() * rot.transpose();
  r.d_cross_n = d.cross(n);
  r.m_b = 1.0 / (1.0 / r.m + r.d_cross_n.dot(inv_i * r.d_cross_n));
  r.approach = v0;
  bool touched = false;
  while (sim.time() < 0.05) {
    sim.step();
    const long contacts = sim.contact_stats().wall_contacts;
    if (contacts > 1) ADD_FAILURE() << "a second member touched";
    if (contacts > 0) touched = true;
    if (touched && contacts == 0) break;
  }
  EXPECT_TRUE(touched);
  const Vec3 w = sim.clumps().angular_velocity(0);
  r.rebound = (c.velocity[0] + w.cross(s.position[low] - c.position[0])).dot(n);
  r.impulse = r.m * (c.velocity[0] - v_before).dot(n);
  r.delta_l = c.angular_momentum[0] - l_before;
  return r;
}

TEST(ClumpContactMass, RodEndOnReboundsWithTheInputRestitution) {
  // Axis along -z: the end member leads, d x n = 0, so m_b = M.
  const Impact r = rod_impact(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI, Vec3::UnitY())));
  std::printf("[clump impact] end-on: m_b/M %.4f, restitution %.4f (input 0.5)\n", r.m_b / r.m,
              r.rebound / r.approach);
  EXPECT_NEAR(r.m_b / r.m, 1.0, 1e-6);  // the octree centroid is within 1e-4 R of the axis
  EXPECT_NEAR(r.rebound / r.approach, 0.5, 0.01);
  EXPECT_NEAR(r.impulse, 1.5 * r.m * r.approach, 0.01 * r.m * r.approach);
}

TEST(ClumpContactMass, RodStruckSideOnAtOneEndFollowsRigidBodyImpulseTheory) {
  // Lying along x, tilted 10 degrees: one end member strikes, far off the centre of mass.
  const Impact r = rod_impact(Eigen::Quaterniond(Eigen::AngleAxisd(10.0 * M_PI / 180.0, Vec3::UnitY())));
  // Impulse theory with restitution e at the contact point: J = (1 + e) m_b v, dV = J/M n,
  // dL = (d x n) J.
  const double j = 1.5 * r.m_b * r.approach;
  std::printf("[clump impact] side-on at an end: m_b/M %.4f, contact-point restitution %.4f (input 0.5), "
              "impulse %.5g N s (theory %.5g), dL %.5g (theory %.5g) kg m^2/s\n",
              r.m_b / r.m, r.rebound / r.approach, r.impulse, j, r.delta_l.norm(), (r.d_cross_n * j).norm());
  EXPECT_LT(r.m_b / r.m, 0.5);
  EXPECT_NEAR(r.rebound / r.approach, 0.5, 0.02);
  EXPECT_NEAR(r.impulse / j, 1.0, 0.02);
  EXPECT_LT((r.delta_l - r.d_cross_n * j).norm(), 0.03 * (r.d_cross_n * j).norm());
}

}  // namespace
}  // namespace soil_dem
