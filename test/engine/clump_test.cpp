// Clumps: mass properties of overlapping spheres against closed forms, free rotation of an
// asymmetric clump (angular momentum and energy), and a clump that stays put on an incline where
// a sphere rolls.
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/clump_template.h"
#include "soil_dem/io/bed_file.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

// Integral of a polynomial of degree <= 5 over [a, b] by 3-point Gauss-Legendre (exact).
template <class F>
double gauss3(F f, double a, double b) {
  const double m = 0.5 * (a + b), h = 0.5 * (b - a), x = std::sqrt(0.6);
  return h * (5.0 / 9.0 * f(m - h * x) + 8.0 / 9.0 * f(m) + 5.0 / 9.0 * f(m + h * x));
}

TEST(ClumpMass, TwoOverlappingSpheresMatchTheLensClosedForm) {
  // Spheres of radius R at x = -d/2 and +d/2. The union is a solid of revolution about x; for
  // x >= 0 its radius is that of the right sphere, rho^2 = R^2 - u^2 with u = x - d/2.
  const double R = 0.01, d = 0.012;
  const auto rho2 = [&](double u) { return R * R - u * u; };
  const double a = -0.5 * d, b = R;
  const double volume = 2 * M_PI * gauss3(rho2, a, b);
  const double i_axis = 2 * gauss3([&](double u) { return 0.5 * M_PI * rho2(u) * rho2(u); }, a, b);
  const double i_cross = 2 * gauss3(
      [&](double u) { return M_PI * (0.25 * rho2(u) * rho2(u) + rho2(u) * (u + 0.5 * d) * (u + 0.5 * d)); }, a, b);
  // Cross-check against the textbook lens: V = 2 (4/3 pi R^3) - pi (4R + d)(2R - d)^2 / 12.
  const double lens = M_PI * (4 * R + d) * (2 * R - d) * (2 * R - d) / 12.0;
  ASSERT_NEAR(volume, 2 * 4.0 / 3.0 * M_PI * R * R * R - lens, 1e-15);

  // Tilted off the axes so that the octree is not aligned with the body.
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(0.003, -0.002, 0.001);
  const Vec3 axis = rot * Vec3::UnitX();
  const auto mp = union_mass_properties({{shift - 0.5 * d * axis, R}, {shift + 0.5 * d * axis, R}});
  EXPECT_NEAR(mp.volume, volume, 2e-4 * volume);
  EXPECT_NEAR((mp.centroid - shift).norm(), 0.0, 1e-4 * R);
  // Principal moments ascending: the axis of revolution has the smallest.
  EXPECT_NEAR(mp.principal[0], i_axis, 5e-4 * i_axis);
  EXPECT_NEAR(mp.principal[1], i_cross, 5e-4 * i_cross);
  EXPECT_NEAR(mp.principal[2], i_cross, 5e-4 * i_cross);
  EXPECT_NEAR(std::abs(mp.axes.col(0).dot(axis)), 1.0, 1e-6);
  EXPECT_NEAR(mp.axes.determinant(), 1.0, 1e-12);
  // The naive sum counts the lens twice: 1.7 % more volume here, far outside the tolerance.
  const double naive = 2 * 4.0 / 3.0 * M_PI * R * R * R;
  EXPECT_GT(naive - mp.volume, 0.9 * lens);
}

// The union of two disks of radius r at distance d: 2 pi r^2 minus the lens
// 2 r^2 acos(d / 2r) - (d / 2) sqrt(4 r^2 - d^2); apart: their sum.
TEST(ClumpMass, UnionAreaOfTwoDisksMatchesTheLensClosedForm) {
  const double r = 0.01, d = 0.012;
  const double lens = 2 * r * r * std::acos(d / (2 * r)) - 0.5 * d * std::sqrt(4 * r * r - d * d);
  const double area = union_area_xz({{Vec3(0, 0, 0), r}, {Vec3(d * 0.6, 0, d * 0.8), r}});
  EXPECT_NEAR(area, 2 * M_PI * r * r - lens, 2e-4 * area);
  EXPECT_NEAR(union_area_xz({{Vec3(0, 0, 0), r}, {Vec3(0.05, 0, 0), 0.5 * r}}), 1.25 * M_PI * r * r,
              2e-4 * M_PI * r * r);
}

TEST(ClumpMass, SeparateSpheresFollowTheParallelAxisTheorem) {
  const double r1 = 0.01, r2 = 0.006, gap = 0.03;
  const auto mp = union_mass_properties({{Vec3::Zero(), r1}, {Vec3(gap, 0, 0), r2}});
  const double v1 = 4.0 / 3.0 * M_PI * r1 * r1 * r1, v2 = 4.0 / 3.0 * M_PI * r2 * r2 * r2;
  const double xc = v2 * gap / (v1 + v2);
  const double i_cross = 0.4 * v1 * r1 * r1 + 0.4 * v2 * r2 * r2 + v1 * xc * xc + v2 * (gap - xc) * (gap - xc);
  EXPECT_NEAR(mp.volume, v1 + v2, 2e-4 * (v1 + v2));
  EXPECT_NEAR(mp.centroid.x(), xc, 1e-4 * r1);
  EXPECT_NEAR(mp.principal[2], i_cross, 5e-4 * i_cross);
}

TEST(ClumpMass, BuiltinGrainsAreEquantAndFlat) {
  for (const std::string name : {"equant", "flat"}) {
    const ClumpTemplate t = builtin_clump_template(name);
    ASSERT_FALSE(t.spheres.empty()) << name;
    const auto mp = union_mass_properties(t.spheres);
    double naive = 0;
    for (const auto& s : t.spheres) naive += 4.0 / 3.0 * M_PI * std::pow(s.radius, 3);
    EXPECT_LT(mp.volume, 0.97 * naive) << name << ": members overlap";
    // The inertia tensor is diagonal in the principal frame.
    const Eigen::Matrix3d d = mp.axes.transpose() * mp.inertia * mp.axes;
    EXPECT_NEAR(d(0, 1), 0.0, 1e-9 * d.trace());
    EXPECT_NEAR(d(1, 2), 0.0, 1e-9 * d.trace());
  }
  // Flat: its largest moment (about the normal of its plane) dominates more than for equant.
  const auto eq = union_mass_properties(builtin_clump_template("equant").spheres);
  const auto fl = union_mass_properties(builtin_clump_template("flat").spheres);
  EXPECT_GT(fl.principal[2] / fl.principal[0], 1.5);
  EXPECT_LT(eq.principal[2] / eq.principal[0], 1.5);
  EXPECT_TRUE(builtin_clump_template("cube").spheres.empty());
}

const std::string kHead =
    "materials: [{name: gravel, density: 2650, youngs_modulus: 1e8, poisson_ratio: 0.25},\n"
    "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
    "interactions:\n"
    "  - {materials: [gravel, gravel], normal: linear, normal_stiffness: 1e5, restitution: 0.5, friction: 0.5}\n"
    "  - {materials: [gravel, steel], normal: linear, normal_stiffness: 1e5, restitution: 0.5, friction: 0.5}\n";

// Angular momentum and kinetic energy of a clump recovered from its member spheres alone: the
// rotation from the members' positions (Kabsch), the angular velocity from their velocities, the
// inertia from the template's union.
struct Recovered {
  Vec3 l = Vec3::Zero();
  double energy = 0;
};
Recovered from_members(const Simulation& sim, const std::vector<ClumpSphere>& tmpl,
                       const UnionMassProperties& mp, double density) {
  const ParticleState& p = sim.particles();
  const Vec3 com = sim.clumps().position[0];
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < tmpl.size(); ++k) h += (tmpl[k].centre - mp.centroid) * (p.position[k] - com).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixV() * svd.matrixU().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d v = svd.matrixV();
    v.col(2) *= -1;
    r = v * svd.matrixU().transpose();
  }
  Eigen::MatrixXd a(3 * tmpl.size(), 3);
  Eigen::VectorXd b(3 * tmpl.size());
  for (std::size_t k = 0; k < tmpl.size(); ++k) {
    const Vec3 arm = p.position[k] - com;
    Eigen::Matrix3d cross;
    cross << 0, arm.z(), -arm.y(), -arm.z(), 0, arm.x(), arm.y(), -arm.x(), 0;  // w x arm = cross * w
    a.block<3, 3>(3 * k, 0) = cross;
    b.segment<3>(3 * k) = p.velocity[k] - sim.clumps().velocity[0];
  }
  const Vec3 w = a.colPivHouseholderQr().solve(b);
  const Eigen::Matrix3d inertia = density * r * mp.inertia * r.transpose();
  Recovered out;
  out.l = inertia * w;
  out.energy = 0.5 * w.dot(inertia * w);
  return out;
}

TEST(ClumpDynamics, FreeAsymmetricClumpConservesAngularMomentumAndEnergy) {
  const auto cfg = scene::parse_scene_text(
      kHead +
          "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
          "particles: [{clumps: {material: gravel, template: equant, scale: 0.02,"
          " region: {min: [-0.05, -0.05, -0.05], max: [0.05, 0.05, 0.05]}, count: 1}}]\n"
          "simulation: {duration: 1, threads: 1, gravity: [0, 0, 0], time_step: {dt: 1.6e-4}}\n",
      "spin.yaml");
  Simulation sim(cfg);
  ASSERT_EQ(sim.clumps().size(), 1u);
  std::vector<ClumpSphere> tmpl = builtin_clump_template("equant").spheres;
  for (auto& s : tmpl) {
    s.centre *= 0.02;
    s.radius *= 0.02;
  }
  const auto mp = union_mass_properties(tmpl);
  // Spin close to the intermediate axis: the unstable one, so the body tumbles (Dzhanibekov).
  ClumpState& c = sim.mutable_clumps();
  const Vec3 w_body(2.0, 60.0, 1.5);  // rad/s, principal frame
  c.angular_momentum[0] = c.orientation[0] * Vec3(c.inertia[0].cwiseProduct(w_body));
  sim.particles_edited();
  sim.step();
  const Recovered start = from_members(sim, tmpl, mp, 2650);
  const Vec3 l0 = c.angular_momentum[0];
  EXPECT_LT((start.l - l0).norm(), 1e-3 * l0.norm()) << "members move with their body";
  const Vec3 axis0 = c.orientation[0] * Vec3::UnitY();
  double worst_energy = 0, worst_l = 0, min_alignment = 1;
  // dt is below the critical step of a member contact (with the body's effective mass at the
  // member, docs/particle-models.md), though this clump never touches anything.
  for (int s = 0; s < 25000; ++s) {  // 4 s: about 40 turns, several flips of the spin axis
    sim.step();
    if (s % 50 != 0) continue;
    const Recovered now = from_members(sim, tmpl, mp, 2650);
    worst_energy = std::max(worst_energy, std::abs(now.energy / start.energy - 1));
    worst_l = std::max(worst_l, (now.l - start.l).norm() / start.l.norm());
    min_alignment = std::min(min_alignment, (c.orientation[0] * Vec3::UnitY()).dot(axis0));
  }
  RecordProperty("max_relative_energy_error", std::to_string(worst_energy));
  RecordProperty("max_relative_momentum_error", std::to_string(worst_l));
  EXPECT_LT(min_alignment, -0.5) << "the intermediate axis flipped: the rotation really is asymmetric";
  EXPECT_LT(worst_l, 1e-6);
  EXPECT_LT(worst_energy, 1e-3);
  // The body-level bookkeeping agrees: the world angular momentum is the conserved quantity.
  EXPECT_LT((c.angular_momentum[0] - l0).norm(), 1e-12 * l0.norm());
  EXPECT_NEAR(sim.energies().kinetic_rotational, start.energy, 1e-3 * start.energy);
}

}  // namespace
}  // namespace soil_dem

namespace soil_dem {
namespace {

// The plane z = 0 with gravity tilted by theta towards +x (as in incline_test.cpp).
std::string incline_scene(double theta, const std::string& particles) {
  char g[96];
  std::snprintf(g, sizeof g, "[%.17g, 0, %.17g]", 9.81 * std::sin(theta), -9.81 * std::cos(theta));
  return kHead + "domain: {min: [-0.2, -0.2, -0.1], max: [3, 0.2, 0.3]}\n" + particles +
         "walls: [{name: ground, material: steel, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}]\n"
         "simulation: {duration: 1, threads: 1, gravity: " + g + ", time_step: {dt: 2e-5}}\n";
}

TEST(ClumpDynamics, ClumpStaysOnAnInclineWhereASphereRolls) {
  const double theta = 20.0 * M_PI / 180.0;  // tan 0.36 < mu = 0.5: no sliding, only rolling
  const double r = 0.01;
  Simulation sphere(scene::parse_scene_text(
      incline_scene(theta, "particles: [{explicit: {material: gravel, spheres: [{position: [0, 0, 0.01],"
                           " radius: 0.01}]}}]\n"),
      "sphere.yaml"));
  // Two spheres of the sphere's radius, fused along the slope: rolling would lift the body.
  Simulation clump(scene::parse_scene_text(
      incline_scene(theta, "particles: [{clumps: {material: gravel, template: {spheres: [{centre: [-0.007, 0, 0],"
                           " radius: 0.01}, {centre: [0.007, 0, 0], radius: 0.01}]}, region: {min: [-0.05,"
                           " -0.05, 0], max: [0.05, 0.05, 0.1]}, count: 1}}]\n"),
      "clump.yaml"));
  ClumpState& c = clump.mutable_clumps();
  const Vec3 along = c.member_offset[1] - c.member_offset[0];
  c.orientation[0] = Eigen::Quaterniond::FromTwoVectors(along, Vec3::UnitX());
  c.position[0] = Vec3(0, 0, r);
  clump.particles_edited();
  ASSERT_NEAR(clump.particles().position[0].z(), r, 1e-6);  // the octree centroid: within 1e-4 R
  ASSERT_NEAR(clump.particles().position[1].z(), r, 1e-6);
  sphere.run_until(0.4);
  clump.run_until(0.4);
  const double rolled = sphere.particles().position[0].x();
  // Rolling without slip: x = 1/2 (5/7) g sin(theta) t^2 = 0.192 m.
  EXPECT_NEAR(rolled, 0.5 * 5.0 / 7.0 * 9.81 * std::sin(theta) * 0.16, 0.02);
  const Vec3 moved = c.position[0] - Vec3(0, 0, r);
  EXPECT_LT(std::abs(moved.x()), 1e-4) << "the clump neither slides nor rolls";
  EXPECT_LT(c.velocity[0].norm(), 1e-3);
  EXPECT_LT(clump.clumps().angular_velocity(0).norm(), 0.1);
  // And its weight rests on the plane through both members: normal load m g cos(theta).
  EXPECT_NEAR(clump.walls()[0].force.z(), -c.mass[0] * 9.81 * std::cos(theta), 0.02 * c.mass[0] * 9.81);
}

}  // namespace
}  // namespace soil_dem

namespace soil_dem {
namespace {

TEST(ClumpDynamics, ClumpBedReloadsAndContinuesIdentically) {
  const std::string walls =
      "walls: [{name: box, material: steel, box: {min: [0, 0, 0], max: [0.06, 0.06, 0.2],"
      " faces: [xmin, xmax, ymin, ymax, zmin]}}]\n"
      "simulation: {duration: 1, threads: 1, time_step: {fraction_of_critical: 0.2}}\n";
  const std::string head = kHead + "domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.2]}\n";
  Simulation original(scene::parse_scene_text(
      head + "particles: [{clumps: {material: gravel, template: flat, scale: 0.015, region: {min: [0, 0, 0],"
             " max: [0.06, 0.06, 0.1]}, count: 25}}]\n" + walls,
      "clumps.yaml"));
  original.run_until(0.22);  // landed and colliding
  ASSERT_GT(original.contact_stats().contacts + original.contact_stats().wall_contacts, 15);
  const std::string bed = "/tmp/soil_dem_clump_bed_" + std::to_string(::getpid()) + ".h5";
  original.save_bed(bed);
  Simulation reloaded(scene::parse_scene_text(head + "particles: {from_file: " + bed + "}\n" + walls, "r.yaml"));
  ASSERT_EQ(reloaded.clumps().size(), 25u);
  for (int s = 0; s < 1000; ++s) {
    original.step();
    reloaded.step();
  }
  const ClumpState& a = original.clumps();
  const ClumpState& b = reloaded.clumps();
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a.position[k], b.position[k]) << "clump " << k;
    ASSERT_EQ(a.angular_momentum[k], b.angular_momentum[k]) << "clump " << k;
    ASSERT_EQ(a.orientation[k].coeffs(), b.orientation[k].coeffs()) << "clump " << k;
  }
  EXPECT_EQ(original.particles().velocity, reloaded.particles().velocity);
  // Energies count every clump once, and agree between the two runs.
  EXPECT_EQ(original.energies().kinetic(), reloaded.energies().kinetic());
  std::remove(bed.c_str());
}

}  // namespace
}  // namespace soil_dem

namespace soil_dem {
namespace {

// Cundall damping acts on the body: a spinning clump in free fall with lambda = 0.3 falls with
// (1 - lambda) g exactly (the force component is reduced by lambda |F| against the velocity),
// keeps its spin (no torque, nothing to damp) and the dissipation closes the energy balance.
TEST(ClumpDynamics, GlobalDampingSlowsTheBodyAsItSlowsASphere) {
  const double lambda = 0.3, g = 9.81;
  Simulation sim(scene::parse_scene_text(
      kHead +
          "domain: {min: [-1, -1, -10], max: [1, 1, 1]}\n"
          "particles: [{clumps: {material: gravel, template: equant, scale: 0.02,"
          " region: {min: [-0.05, -0.05, -0.05], max: [0.05, 0.05, 0.05]}, count: 1}}]\n"
          "simulation: {duration: 1, threads: 1, global_damping: 0.3, time_step: {dt: 1e-4}}\n",
      "damped.yaml"));
  ClumpState& c = sim.mutable_clumps();
  const Vec3 spin_body(0.0, 0.0, 20.0);  // rad/s about a principal axis: steady
  c.angular_momentum[0] = c.orientation[0] * Vec3(c.inertia[0].cwiseProduct(spin_body));
  sim.particles_edited();
  const Vec3 l0 = c.angular_momentum[0];
  const double balance0 = sim.energies().balance();
  sim.run_until(0.5);
  EXPECT_NEAR(c.velocity[0].z(), -(1 - lambda) * g * sim.time(), 1e-9);
  EXPECT_EQ(c.velocity[0].x(), 0.0);
  EXPECT_LT((c.angular_momentum[0] - l0).norm(), 1e-12 * l0.norm());
  const EnergyReport e = sim.energies();
  // lambda of the potential energy released went into damping: lambda m g d.
  const double drop = -0.5 * (1 - lambda) * g * sim.time() * sim.time();
  EXPECT_NEAR(e.damping_dissipation, lambda * c.mass[0] * g * -drop, 1e-3 * c.mass[0] * g * -drop);
  // The dissipation is counted as F_d . v(n+1) dt, as for spheres: first order in dt, here
  // lambda (1 - lambda) m g^2 dt t / 2 = 2.7e-6 J, 6e-5 of the energy released.
  EXPECT_NEAR(e.balance(), balance0, 1e-4 * c.mass[0] * g * -drop);
  // The members move with the body, undamped on their own.
  EXPECT_NEAR(sim.particles().velocity[0].z(), c.velocity[0].z() + 0.0, 20.0 * 0.03);
}

// A colliding bed of clumps with global damping: the damping dissipates and the energy balance
// stays closed.
TEST(ClumpDynamics, GlobalDampingSettlesAClumpBedWithAClosedBalance) {
  const auto bed = [](double lambda) {
    return scene::parse_scene_text(
        kHead + "domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.2]}\n"
                "particles: [{clumps: {material: gravel, template: flat, scale: 0.015, region: {min: [0, 0, 0],"
                " max: [0.06, 0.06, 0.1]}, count: 25}}]\n"
                "walls: [{name: box, material: steel, box: {min: [0, 0, 0], max: [0.06, 0.06, 0.2],"
                " faces: [xmin, xmax, ymin, ymax, zmin]}}]\n"
                "simulation: {duration: 1, threads: 1, global_damping: " + std::to_string(lambda) +
                ", time_step: {fraction_of_critical: 0.2}}\n",
        "bed.yaml");
  };
  Simulation plain(bed(0.0)), damped(bed(0.4));
  const double b0 = damped.energies().balance();
  plain.run_until(0.3);
  damped.run_until(0.3);
  const EnergyReport e = damped.energies();
  // Global damping takes its share of what the dashpots took alone (and slows the fall, so with
  // restitution 0.5 the damped bed is not the quicker to come to rest).
  EXPECT_GT(e.damping_dissipation, 1.1 * plain.energies().damping_dissipation);
  const double scale = std::abs(e.gravitational - damped.energies().gravitational) + e.damping_dissipation;
  // The friction is booked per contact since 2026-12-17 (it was the balance's residual), so the
  // balance sees the dashpots' first-order booking (docs/contact-models.md): measured 2.5e-2.
  EXPECT_NEAR(e.balance(), b0, 0.075 * scale) << "dissipated " << e.damping_dissipation << " J";
}

}  // namespace
}  // namespace soil_dem
