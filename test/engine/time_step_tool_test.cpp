// The critical time step sees a moving tool as it sees a moving wall: a Hertz contact's stiffness
// at the impact speed, which a fast tool raises as a wall of the same speed does.
#include <gtest/gtest.h>

#include <string>

#include "soil_dem/sim/simulation.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;

// A few Hertz grains at rest, a plane wall and a mesh tool (the plain bucket) of one steel
// material, far from each other; the wall and the tool move at the given velocities.
scene::SceneConfig scene_with(const Vec3& wall_velocity, const Vec3& tool_velocity, const Vec3& tool_spin = Vec3::Zero()) {
  scene::SceneConfig sc = ts::base_scene("tool_dt", Vec3(-5, -5, -5), Vec3(5, 5, 5));
  sc.materials = {ts::material("grain", 2600, 5e7, 0.25), ts::material("steel", 7800, 2e11, 0.3)};
  sc.interactions = {ts::hertz("grain", "grain", 0.5, 0.5), ts::hertz("grain", "steel", 0.5, 0.5)};
  scene::ExplicitParticles ex;
  ex.material = "grain";
  ex.spheres = {ts::sphere(Vec3(0, 0, 0), 0.01), ts::sphere(Vec3(0.1, 0, 0), 0.012)};
  sc.particles = {ex};
  scene::WallConfig wall = ts::plane_wall("floor", "steel", Vec3(0, 0, -1), Vec3::UnitZ());
  if (wall_velocity.norm() > 0)
    wall.motion = scene::VelocityMotion{{wall_velocity.x(), wall_velocity.y(), wall_velocity.z()}};
  sc.walls = {wall};
  scene::ToolConfig tool;
  tool.name = "bucket";
  tool.material = "steel";
  scene::MeshToolConfig mesh;
  mesh.file = std::string(SOIL_DEM_SOURCE_DIR) + "/urdf/meshes/bucket_plain.stl";
  mesh.motion.origin = {0, 0, 2.5};
  mesh.motion.velocity = {tool_velocity.x(), tool_velocity.y(), tool_velocity.z()};
  mesh.motion.angular_velocity = {tool_spin.x(), tool_spin.y(), tool_spin.z()};
  tool.source = mesh;
  sc.tools = {tool};
  sc.simulation.duration = 0.1;
  ts::set_fraction_of_critical(sc, 0.2);
  return sc;
}

double critical(const scene::SceneConfig& sc) {
  RunOptions o;
  o.threads = 1;
  return Simulation(sc, o).time_step().critical;
}

TEST(CriticalStep, FastToolLowersItExactlyAsAWallOfTheSameSpeed) {
  const double v = 8.0;  // m/s, well above the grains' (zero) and the fall speed
  const double still = critical(scene_with(Vec3::Zero(), Vec3::Zero()));
  const double wall = critical(scene_with(Vec3(0, 0, v), Vec3::Zero()));
  const double tool = critical(scene_with(Vec3::Zero(), Vec3(0, -v, 0)));
  std::printf("critical step: all still %.6g s, wall at %g m/s %.6g s, tool at %g m/s %.6g s\n", still, v, wall, v,
              tool);
  EXPECT_LT(wall, 0.97 * still);  // the faster impact stiffens the Hertz contact
  EXPECT_EQ(tool, wall);
}

TEST(CriticalStep, ToolSpinCountsWithItsReach) {
  // A spinning tool's points move at up to |w| times their distance from the body origin: the
  // step must be below the one of a tool translating at |w| times a lever shorter than the reach.
  const double w = 2.0;  // rad/s; the bucket reaches over a metre from its origin
  const double spinning = critical(scene_with(Vec3::Zero(), Vec3::Zero(), Vec3(0, w, 0)));
  const double one_metre = critical(scene_with(Vec3::Zero(), Vec3(w * 1.0, 0, 0)));
  EXPECT_LT(spinning, one_metre);
}

}  // namespace
}  // namespace soil_dem
