// Walls: prescribed motion, the servo hook the lab tests will use, cylinders, and force records.
#include <gtest/gtest.h>

#include <cmath>

#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

using scene::SceneConfig;

RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  return o;
}

// A small bed of spheres on a lattice in a box with a lid plane above it.
SceneConfig bed_with_lid(scene::WallMotion lid_motion, double lid_z) {
  SceneConfig s;
  s.source = "wall_test";
  s.materials.push_back({"sand", 2600.0, 5e6, 0.3});
  scene::InteractionConfig ic;
  ic.material_a = ic.material_b = "sand";
  ic.normal = scene::NormalLaw::hertz;
  ic.restitution = 0.3;
  ic.friction = 0.3;
  s.interactions.push_back(ic);
  scene::LatticeParticles lat;
  lat.material = "sand";
  lat.radius = 0.005;
  lat.spacing = 0.0105;
  lat.jitter = 0.0002;
  lat.counts = std::array<int, 3>{6, 6, 6};
  lat.region.min = {0, 0, 0};
  lat.region.max = {0.063, 0.063, 0.063};
  s.particles.push_back(lat);
  scene::WallConfig box;
  box.name = "box";
  box.material = "sand";
  box.geometry = scene::BoxWall{{0, 0, 0}, {0.063, 0.063, 0.2}, {scene::BoxFace::xmin, scene::BoxFace::xmax,
                                                                 scene::BoxFace::ymin, scene::BoxFace::ymax,
                                                                 scene::BoxFace::zmin}};
  s.walls.push_back(box);
  scene::WallConfig lid;
  lid.name = "lid";
  lid.material = "sand";
  lid.geometry = scene::PlaneWall{{0, 0, lid_z}, {0, 0, -1}};
  lid.motion = lid_motion;
  s.walls.push_back(lid);
  s.domain.min = {-0.01, -0.01, -0.01};
  s.domain.max = {0.08, 0.08, 0.25};
  s.simulation.gravity = {0, 0, -9.81};
  s.simulation.time_step.fraction_of_critical = 0.2;
  s.simulation.global_damping = 0.2;
  s.simulation.duration = 1;
  return s;
}

TEST(Walls, BoxExpandsIntoNamedFacesAndCarriesTheWeight) {
  Simulation sim(bed_with_lid(scene::FixedMotion{}, 0.2), one_thread());
  ASSERT_EQ(sim.walls().size(), 6u);
  EXPECT_EQ(sim.walls()[4].name, "box.zmin");
  EXPECT_EQ(sim.walls()[5].name, "lid");
  sim.run_until(0.5);
  double weight = 0;
  for (double m : sim.particles().mass) weight += m * 9.81;
  // At rest the floor carries the weight less what friction hangs on the side walls.
  double sides = 0;
  for (int w = 0; w < 4; ++w) sides += sim.walls()[w].force.z();
  EXPECT_NEAR(-(sim.walls()[4].force.z() + sides), weight, 0.01 * weight);
  EXPECT_EQ(sim.walls()[5].force.norm(), 0.0);
}

TEST(Walls, PrescribedVelocityMovesTheWall) {
  scene::VelocityMotion v;
  v.velocity = {0, 0, -0.05};
  Simulation sim(bed_with_lid(v, 0.075), one_thread());
  const double z0 = sim.walls()[5].point.z();
  sim.run_until(0.4);
  EXPECT_NEAR(sim.walls()[5].point.z(), z0 - 0.05 * sim.time(), 1e-12);
  EXPECT_GT(sim.walls()[5].force.z(), 0.0) << "the lid should be pressing on the bed by now";
}

TEST(Walls, ServoHoldsTheTargetLoad) {
  const double target = 5.0;  // N, about five times the bed's weight
  scene::ServoMotion servo;
  servo.target_force = target;
  servo.gain = 1e-2;
  servo.max_speed = 0.02;
  Simulation sim(bed_with_lid(servo, 0.066), one_thread());
  sim.run_until(0.8);
  double mean = 0;
  int n = 0;
  while (sim.time() < 1.0) {
    sim.step();
    mean += sim.walls()[5].normal_load();
    ++n;
  }
  mean /= n;
  EXPECT_NEAR(mean, target, 0.03 * target);
  EXPECT_LT(std::abs(sim.walls()[5].velocity.z()), 0.01);
}

TEST(Walls, ControllerHookOverridesTheMotionLaw) {
  Simulation sim(bed_with_lid(scene::FixedMotion{}, 0.2), one_thread());
  int calls = 0;
  sim.set_wall_controller(5, [&calls](const Wall& w, double) {
    ++calls;
    return Vec3(0, 0, w.point.z() > 0.15 ? -0.1 : 0.0);
  });
  sim.run_until(0.6);
  EXPECT_EQ(calls, sim.step_count());
  EXPECT_NEAR(sim.walls()[5].point.z(), 0.15, 0.1 * sim.dt() + 1e-9);
}

TEST(Walls, CylinderContainsParticlesAndPushesRadially) {
  SceneConfig s = bed_with_lid(scene::FixedMotion{}, 0.2);
  s.walls.clear();
  scene::WallConfig cyl;
  cyl.name = "drum";
  cyl.material = "sand";
  cyl.geometry = scene::CylinderWall{{0.0315, 0.0315, 0}, {0, 0, 1}, 0.045};
  s.walls.push_back(cyl);
  scene::WallConfig floor;
  floor.name = "floor";
  floor.material = "sand";
  floor.geometry = scene::PlaneWall{{0, 0, 0}, {0, 0, 1}};
  s.walls.push_back(floor);
  s.domain.min = {-0.05, -0.05, -0.01};
  s.domain.max = {0.12, 0.12, 0.25};
  Simulation sim(s, one_thread());
  sim.run_until(0.6);
  EXPECT_EQ(sim.removed_particles(), 0);
  const Vec3 c(0.0315, 0.0315, 0);
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    const Vec3 rel = sim.particles().position[i] - c;
    EXPECT_LT(std::hypot(rel.x(), rel.y()) + sim.particles().radius[i], 0.045 + 0.001);
  }
  // The spread-out bed pushes the drum outward but, by symmetry of the pressure, nearly cancels.
  EXPECT_GT(sim.contact_stats().wall_contacts, 10);
  double weight = 0;
  for (double m : sim.particles().mass) weight += m * 9.81;
  EXPECT_LT(std::hypot(sim.walls()[0].force.x(), sim.walls()[0].force.y()), 0.2 * weight);
}

}  // namespace
}  // namespace soil_dem
