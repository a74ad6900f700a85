// Plane strain (2-D) mode: spheres on the y = 0 plane, moving in x-z and spinning about y.
// The out-of-plane components are kept zero by construction (the particle pass drops them before
// the kick), so the tests ask for exact zeros, not small numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/clump_template.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

// Disks of diameter 8-12 mm dropped into a 2-D box (walls normal to x and z only).
std::string disk_scene(double friction, double rolling, long count) {
  return "name: disks\n"
         "materials: [{name: grain, density: 2600, youngs_modulus: 5e7, poisson_ratio: 0.3},\n"
         "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
         "interactions:\n"
         "  - {materials: [grain, grain], normal: linear, normal_stiffness: 2e4, restitution: 0.3,"
         " friction: " + std::to_string(friction) + ", rolling_friction: " + std::to_string(rolling) + "}\n"
         "  - {materials: [grain, steel], normal: linear, normal_stiffness: 2e4, restitution: 0.3,"
         " friction: " + std::to_string(friction) + "}\n"
         "domain: {min: [-0.01, -0.05, -0.01], max: [0.31, 0.05, 1.0]}\n"
         "particles:\n"
         "  - random: {material: grain, region: {box: {min: [0, -0.01, 0], max: [0.3, 0.01, 0.9]}},\n"
         "             grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}, count: " +
         std::to_string(count) + "}\n"
         "walls:\n"
         "  - {name: left, material: steel, plane: {point: [0, 0, 0], normal: [1, 0, 0]}}\n"
         "  - {name: right, material: steel, plane: {point: [0.3, 0, 0], normal: [-1, 0, 0]}}\n"
         "  - {name: floor, material: steel, box: {min: [0, -1, 0], max: [0.3, 1, 2], faces: [zmin]}}\n"
         "simulation: {duration: 1, threads: 1, plane_strain: true, seed: 7}\n";
}

TEST(PlaneStrain, OutOfPlaneMotionAndRotationStayExactlyZero) {
  // Friction and rolling resistance make torques in every direction a 3-D contact could produce.
  const auto cfg = scene::parse_scene_text(disk_scene(0.5, 0.1, 300), "disks.yaml");
  Simulation sim(cfg);
  sim.run_until(0.4);
  const ParticleState& p = sim.particles();
  double max_vx = 0, max_wy = 0;
  long moved = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.position[i].y(), 0.0) << "particle " << i;
    ASSERT_EQ(p.velocity[i].y(), 0.0) << "particle " << i;
    ASSERT_EQ(p.angular_velocity[i].x(), 0.0) << "particle " << i;
    ASSERT_EQ(p.angular_velocity[i].z(), 0.0) << "particle " << i;
    max_vx = std::max(max_vx, std::abs(p.velocity[i].x()));
    max_wy = std::max(max_wy, std::abs(p.angular_velocity[i].y()));
    moved += p.active(i) ? 1 : 0;
  }
  EXPECT_EQ(moved, 300);  // nobody escaped through the walls
  // The check above means something only if the disks collided: in-plane motion and spin.
  EXPECT_GT(max_vx, 1e-3);
  EXPECT_GT(max_wy, 1e-1);
  EXPECT_GT(sim.contact_stats().contacts, 200);
}

// Area porosity of the disks in a window: the disk area pi r^2 that falls inside the window
// (sampled on a fine grid) over the window area.
double area_porosity(const ParticleState& p, double x0, double x1, double z0, double z1) {
  const int n = 600;
  long solid = 0;
  for (int a = 0; a < n; ++a) {
    const double x = x0 + (a + 0.5) * (x1 - x0) / n;
    for (int b = 0; b < n; ++b) {
      const double z = z0 + (b + 0.5) * (z1 - z0) / n;
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double dx = p.position[i].x() - x, dz = p.position[i].z() - z;
        if (dx * dx + dz * dz < p.radius[i] * p.radius[i]) {
          ++solid;
          break;
        }
      }
    }
  }
  return 1.0 - static_cast<double>(solid) / (static_cast<double>(n) * n);
}

TEST(PlaneStrain, SettledPolydisperseDisksReachTheRandom2DPorosity) {
  // Random packings of disks: frictionless random close packing at packing fraction 0.84
  // (O'Hern et al., PRE 68, 011306, 2003), falling to about 0.77-0.80 for frictional disks
  // (Shundyak, van Hecke & van Saarloos, PRE 75, 010301, 2007). Area porosity 0.15-0.23.
  const auto cfg = scene::parse_scene_text(disk_scene(0.5, 0.0, 450), "disks.yaml");
  Simulation sim(cfg);
  scene::DepositionConfig dep;
  dep.kinetic_energy_per_particle = 1e-8;
  dep.max_time = 3.0;
  dep.check_interval = 0.05;
  sim.deposit(dep);
  const ParticleState& p = sim.particles();
  double top = 0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.position[i].z());
  const double d = 0.012;
  // Three diameters away from the side walls and the floor, four below the highest centre.
  const double n = area_porosity(p, 3 * d, 0.3 - 3 * d, 3 * d, top - 4 * d);
  RecordProperty("area_porosity", std::to_string(n));
  EXPECT_GT(top, 0.12);  // a bed deeper than the measurement margins
  EXPECT_GT(n, 0.15);
  EXPECT_LT(n, 0.23);
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p.position[i].y(), 0.0);
}

}  // namespace
}  // namespace soil_dem

namespace soil_dem {
namespace {

// Planar clumps in plane strain: the built-in 'flat' grain (its plane turned onto x-z) dropped
// into the 2-D box with mixed disks. The bodies translate in x-z and turn about y only, and the
// members stay exactly on y = 0 with exactly in-plane velocities.
TEST(PlaneStrain, PlanarClumpsStayExactlyInThePlane) {
  std::string text = disk_scene(0.5, 0.1, 60);
  text.replace(text.find("simulation:"), 0,
               "  - clumps: {material: grain, template: flat, scale: 0.03, region: {min: [0, -0.01, 0.2],"
               " max: [0.3, 0.01, 0.9]}, count: 30}\n");
  // The clumps go after the disks in the list: move the walls block below them.
  const auto walls_at = text.find("walls:"), clumps_at = text.find("  - clumps:");
  const std::string walls = text.substr(walls_at, clumps_at - walls_at);
  text.erase(walls_at, walls.size());
  text.insert(text.find("simulation:"), walls);
  Simulation sim(scene::parse_scene_text(text, "clumps2d.yaml"));
  ASSERT_EQ(sim.clumps().size(), 30u);
  const double b0 = sim.energies().balance();
  sim.run_until(0.5);
  const ParticleState& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.position[i].y(), 0.0) << "particle " << i;
    ASSERT_EQ(p.velocity[i].y(), 0.0) << "particle " << i;
    ASSERT_EQ(p.angular_velocity[i].x(), 0.0) << "particle " << i;
    ASSERT_EQ(p.angular_velocity[i].z(), 0.0) << "particle " << i;
  }
  const ClumpState& c = sim.clumps();
  double max_turn = 0;
  for (std::size_t b = 0; b < c.size(); ++b) {
    ASSERT_EQ(c.orientation[b].x(), 0.0) << "clump " << b;
    ASSERT_EQ(c.orientation[b].z(), 0.0) << "clump " << b;
    ASSERT_EQ(c.angular_momentum[b].x(), 0.0) << "clump " << b;
    ASSERT_EQ(c.angular_momentum[b].z(), 0.0) << "clump " << b;
    max_turn = std::max(max_turn, std::abs(c.angular_velocity(b).y()));
  }
  EXPECT_GT(max_turn, 0.1) << "the bodies collided and turned";
  // Every member is where its body puts it: rigid, in plane.
  for (std::size_t b = 0; b < c.size(); ++b)
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k)
      ASSERT_LT((p.position[c.member[k]] - (c.position[b] + c.orientation[b] * c.member_offset[k])).norm(), 1e-12);
  const EnergyReport e = sim.energies();
  // The friction is booked per contact since 2026-12-17 (it was the balance's residual), so the
  // balance sees the dashpots' first-order booking (docs/contact-models.md): measured 3.8e-2.
  EXPECT_NEAR(e.balance(), b0, 0.11 * (e.damping_dissipation + e.friction_dissipation));
}

// A planar clump spinning freely in plane strain turns at the constant rate L_y / I_y, with the
// moment of inertia of its union about the plane's normal.
TEST(PlaneStrain, FreePlanarClumpTurnsAtItsMomentOfInertia) {
  const std::string text =
      "materials: [{name: grain, density: 2600, youngs_modulus: 5e7, poisson_ratio: 0.3}]\n"
      "interactions: [{materials: [grain, grain], normal: linear, normal_stiffness: 2e4, restitution: 0.3}]\n"
      "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
      "particles: [{clumps: {material: grain, template: {spheres: [{centre: [0, 0, 0], radius: 0.01},"
      " {centre: [0.012, 0, 0], radius: 0.01}]}, region: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.1]}, count: 1}}]\n"
      "simulation: {duration: 1, threads: 1, plane_strain: true, gravity: [0, 0, 0], time_step: {dt: 1e-4}}\n";
  Simulation sim(scene::parse_scene_text(text, "spin2d.yaml"));
  ClumpState& c = sim.mutable_clumps();
  const double w = 7.0;  // rad/s
  c.angular_momentum[0] = Vec3(0, c.inertia[0].y() * w, 0);
  sim.particles_edited();
  const Vec3 arm0 = sim.particles().position[1] - sim.particles().position[0];
  sim.run_until(1.0);
  const Vec3 arm = sim.particles().position[1] - sim.particles().position[0];
  // Turned by w t about y (the sign: a positive turn about y takes x towards -z).
  const double turned = std::atan2(-(arm0.x() * arm.z() - arm0.z() * arm.x()), arm0.dot(arm));
  EXPECT_NEAR(turned, std::remainder(w * sim.time(), 2 * M_PI), 1e-9);
  EXPECT_EQ(arm.y(), 0.0);
  // The moment is the union's about y through its centroid (union_mass_properties, checked
  // against the lens closed form in clump_test.cpp), the perpendicular principal moment here.
  const UnionMassProperties mp = union_mass_properties({{Vec3(0, 0, 0), 0.01}, {Vec3(0.012, 0, 0), 0.01}});
  EXPECT_NEAR(c.inertia[0].y(), 2600 * mp.inertia(1, 1), 1e-12 * c.inertia[0].y());
  EXPECT_NEAR(c.inertia[0].y(), 2600 * mp.principal[2], 1e-9 * c.inertia[0].y());
}

}  // namespace
}  // namespace soil_dem
