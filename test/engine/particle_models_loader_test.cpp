// Loader rules of the particle models (plane strain, clumps, sample preparation, bed files): each
// bad input must fail with a message naming the file, the key path and the value.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "soil_dem/scene/scene_loader.h"

namespace soil_dem::scene {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text) {
  try {
    parse_scene_text(text, "scene.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

const std::string kMaterials =
    "materials: [{name: sand, density: 2650, youngs_modulus: 5e7, poisson_ratio: 0.25}]\n"
    "interactions: [{materials: [sand, sand], normal: hertz, restitution: 0.5, friction: 0.5}]\n";

std::string plane_scene(const std::string& domain, const std::string& particles) {
  return kMaterials + "domain: " + domain + "\n" + "particles:\n" + particles +
         "simulation: {duration: 0.1, plane_strain: true}\n";
}

const std::string kPlaneDomain = "{min: [0, -0.1, 0], max: [0.2, 0.1, 0.3]}";

TEST(PlaneStrainKeys, ValidSceneLoads) {
  const std::string text = plane_scene(
      kPlaneDomain,
      "  - explicit: {material: sand, spheres: [{position: [0.1, 0, 0.1], radius: 0.005,"
      " angular_velocity: [0, 3, 0]}]}\n"
      "  - random: {material: sand, region: {box: {min: [0, -0.01, 0.15], max: [0.2, 0.01, 0.3]}},"
      " grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 20}\n");
  EXPECT_EQ(error_of(text), "<no error>");
  EXPECT_TRUE(parse_scene_text(text, "scene.yaml").simulation.plane_strain);
}

TEST(PlaneStrainKeys, DomainMustContainThePlane) {
  EXPECT_EQ(error_of(plane_scene("{min: [0, 0, 0], max: [0.2, 0.1, 0.3]}",
                                 "  - explicit: {material: sand, spheres: [{position: [0.1, 0.05, 0.1],"
                                 " radius: 0.005}]}\n")),
            "scene.yaml: domain: plane strain (simulation.plane_strain: true) needs a domain with min y < 0"
            " < max y; got y in [0, 0.1]");
}

TEST(PlaneStrainKeys, ExplicitSphereOffThePlane) {
  EXPECT_EQ(error_of(plane_scene(kPlaneDomain,
                                 "  - explicit: {material: sand, spheres: [{position: [0.1, 0.02, 0.1],"
                                 " radius: 0.005}]}\n")),
            "scene.yaml: particles.0.explicit.spheres.0.position: plane strain: y must be 0, got 0.02");
}

TEST(PlaneStrainKeys, OutOfPlaneVelocityAndSpin) {
  EXPECT_EQ(error_of(plane_scene(kPlaneDomain,
                                 "  - explicit: {material: sand, spheres: [{position: [0.1, 0, 0.1],"
                                 " radius: 0.005, velocity: [1, 2, 0]}]}\n")),
            "scene.yaml: particles.0.explicit.spheres.0.velocity: plane strain: the y component must be 0,"
            " got 2");
  EXPECT_THAT(error_of(plane_scene(kPlaneDomain,
                                   "  - explicit: {material: sand, spheres: [{position: [0.1, 0, 0.1],"
                                   " radius: 0.005, angular_velocity: [1, 0, 0]}]}\n")),
              HasSubstr("particles.0.explicit.spheres.0.angular_velocity: plane strain: only the y component"));
}

TEST(PlaneStrainKeys, RandomRegionMustBeABoxAcrossThePlane) {
  const std::string grading = "grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 5}\n";
  EXPECT_EQ(error_of(plane_scene(kPlaneDomain,
                                 "  - random: {material: sand, region: {cylinder: {base_center: [0.1, 0, 0],"
                                 " radius: 0.05, height: 0.1}}, " + grading)),
            "scene.yaml: particles.0.random.region: plane strain: the region must be a box (disks are placed"
            " on y = 0)");
  EXPECT_EQ(error_of(plane_scene(kPlaneDomain,
                                 "  - random: {material: sand, region: {box: {min: [0, 0.01, 0], max: [0.2,"
                                 " 0.05, 0.3]}}, " + grading)),
            "scene.yaml: particles.0.random.region.box: plane strain: the box must contain the plane y = 0,"
            " got y in [0.01, 0.05]");
}

}  // namespace
}  // namespace soil_dem::scene
