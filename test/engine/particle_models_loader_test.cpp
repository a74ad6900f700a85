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

std::string expansion_scene(const std::string& expansion) {
  return kMaterials +
         "domain: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}\n"
         "particles:\n"
         "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}},"
         " grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 10}\n"
         "simulation: {duration: 0.1}\n"
         "preparation: {radius_expansion: {" + expansion + "}}\n";
}

TEST(PreparationKeys, ValidExpansionLoads) {
  const auto s = parse_scene_text(expansion_scene("target_porosity: 0.4, friction: 0.1, tolerance: 0.01,"
                                                  " region: {min: [0.01, 0.01, 0.01], max: [0.09, 0.09, 0.05]}"),
                                  "scene.yaml");
  EXPECT_TRUE(s.preparation.enabled);
  EXPECT_EQ(s.preparation.radius_expansion.target_porosity, 0.4);
  EXPECT_EQ(s.preparation.radius_expansion.friction, 0.1);
  ASSERT_TRUE(s.preparation.radius_expansion.region.has_value());
  EXPECT_EQ(s.preparation.radius_expansion.region->max.z, 0.05);
}

TEST(PreparationKeys, TargetBelowRandomClosePacking) {
  // Uniform 4-6 mm: delta = 0.1155, S = 0: phi_rcp = 0.6416, porosity 0.3584.
  EXPECT_THAT(error_of(expansion_scene("target_porosity: 0.3")),
              HasSubstr("scene.yaml: preparation.radius_expansion.target_porosity: value 0.3 cannot be reached: it"
                        " is below the random close packing porosity 0.358"));
}

TEST(PreparationKeys, TargetAboveRandomLoosePacking) {
  EXPECT_THAT(error_of(expansion_scene("target_porosity: 0.5")),
              HasSubstr("scene.yaml: preparation.radius_expansion.target_porosity: value 0.5 cannot be reached: it"
                        " is above the random loose packing porosity 0.445"));
}

TEST(PreparationKeys, RangesAndMissingTarget) {
  EXPECT_EQ(error_of(expansion_scene("friction: 0")),
            "scene.yaml: preparation.radius_expansion.target_porosity: missing required key");
  EXPECT_EQ(error_of(expansion_scene("target_porosity: 0.4, tolerance: 0.2")),
            "scene.yaml: preparation.radius_expansion.tolerance: value 0.2 is out of range (0, 0.05]");
  EXPECT_EQ(error_of(expansion_scene("target_porosity: 1.2")),
            "scene.yaml: preparation.radius_expansion.target_porosity: value 1.2 is out of range (0, 1)");
}

TEST(PreparationKeys, DepositionFrictionRange) {
  EXPECT_EQ(error_of(kMaterials +
                     "domain: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}\n"
                     "particles: [{explicit: {material: sand, spheres: [{position: [0.05, 0.05, 0.05], radius: 0.005}]}}]\n"
                     "simulation: {duration: 0.1}\n"
                     "deposition: {friction: -1}\n"),
            "scene.yaml: deposition.friction: value -1 is out of range [0, 10]");
}

std::string clump_scene(const std::string& tmpl, const std::string& extra = "") {
  return kMaterials +
         "domain: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}\n"
         "particles: [{clumps: {material: sand, template: " + tmpl +
         ", region: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}, count: 3" + extra + "}}]\n"
         "simulation: {duration: 0.1}\n";
}

TEST(ClumpKeys, BuiltinAndGivenTemplatesLoad) {
  const auto a = parse_scene_text(clump_scene("flat", ", scale: 0.01"), "scene.yaml");
  const auto& ca = std::get<ClumpParticles>(a.particles[0]);
  EXPECT_EQ(ca.template_name, "flat");
  EXPECT_EQ(ca.scale, 0.01);
  EXPECT_EQ(ca.count, 3);
  const auto b = parse_scene_text(
      clump_scene("{spheres: [{centre: [0, 0, 0], radius: 0.004}, {centre: [0.005, 0, 0], radius: 0.003}]}"),
      "scene.yaml");
  const auto& cb = std::get<ClumpParticles>(b.particles[0]);
  ASSERT_EQ(cb.spheres.size(), 2u);
  EXPECT_EQ(cb.spheres[1].centre.x, 0.005);
  EXPECT_EQ(cb.spheres[1].radius, 0.003);
}

TEST(ClumpKeys, TemplateWithoutSpheres) {
  EXPECT_EQ(error_of(clump_scene("{spheres: []}")),
            "scene.yaml: particles.0.clumps.template.spheres: list must not be empty");
}

TEST(ClumpKeys, CoincidentSpheres) {
  EXPECT_EQ(error_of(clump_scene("{spheres: [{centre: [0, 0, 0], radius: 0.004}, {centre: [0.001, 0, 0],"
                                 " radius: 0.003}, {centre: [0, 0, 0], radius: 0.002}]}")),
            "scene.yaml: particles.0.clumps.template.spheres.2: sphere at (0, 0, 0) coincides with sphere 0 of"
            " the template (same centre); a clump needs distinct sphere centres");
}

TEST(ClumpKeys, UnknownTemplateAndBadRadius) {
  EXPECT_EQ(error_of(clump_scene("cube")),
            "scene.yaml: particles.0.clumps.template: unknown template 'cube' (built in: equant, flat; or give"
            " {spheres: [...]})");
  EXPECT_EQ(error_of(clump_scene("{spheres: [{centre: [0, 0, 0], radius: 0}]}")),
            "scene.yaml: particles.0.clumps.template.spheres.0.radius: value 0 is out of range (0, inf)");
}

TEST(ClumpKeys, PlanarOnlyInPlaneStrainAndExpandedNotLayered) {
  const auto plane = [](const std::string& tmpl) {
    std::string text = clump_scene(tmpl);
    text.replace(text.find("domain: {min: [0, 0, 0]"), 23, "domain: {min: [0, -1, 0]");
    text.replace(text.find("{duration: 0.1}"), 15, "{duration: 0.1, plane_strain: true}");
    return text;
  };
  EXPECT_EQ(error_of(plane("equant")),
            "scene.yaml: particles.0.clumps.template: plane strain takes planar clumps only (every sphere centre in"
            " one plane, e.g. the built-in 'flat'); 'equant' is not planar");
  EXPECT_EQ(error_of(plane("{spheres: [{centre: [0, 0, 0], radius: 0.004}, {centre: [0.005, 0, 0], radius: 0.003},"
                           " {centre: [0, 0.004, 0], radius: 0.003}, {centre: [0, 0, 0.004], radius: 0.003}]}")),
            "scene.yaml: particles.0.clumps.template: plane strain takes planar clumps only (every sphere centre in"
            " one plane, e.g. the built-in 'flat'); the given spheres are not planar");
  EXPECT_NO_THROW(parse_scene_text(plane("flat"), "scene.yaml"));  // its plane is turned onto x-z
  EXPECT_NO_THROW(parse_scene_text(plane("{spheres: [{centre: [0, 0, 0], radius: 0.004}, {centre: [0.005, 0.002, 0],"
                                         " radius: 0.003}]}"), "scene.yaml"));  // two centres: a line
  // Radius expansion takes clumps (3-D and planar), within the bounds of rounded non-spherical
  // packings; undercompaction takes spheres only.
  EXPECT_NO_THROW(parse_scene_text(clump_scene("equant") + "preparation: {radius_expansion: {target_porosity: 0.4}}\n",
                                   "scene.yaml"));
  EXPECT_EQ(error_of(clump_scene("equant") + "preparation: {radius_expansion: {target_porosity: 0.2}}\n"),
            "scene.yaml: preparation.radius_expansion.target_porosity: value 0.2 cannot be reached: it is below 0.25,"
            " denser than random packings of rounded non-spherical grains (phi up to about 0.74)");
  EXPECT_NO_THROW(parse_scene_text(plane("flat") + "preparation: {radius_expansion: {target_porosity: 0.2}}\n",
                                   "scene.yaml"));
  EXPECT_EQ(error_of(plane("flat") + "preparation: {radius_expansion: {target_porosity: 0.35}}\n"),
            "scene.yaml: preparation.radius_expansion.target_porosity: value 0.35 cannot be reached: it is above 0.3,"
            " looser than random packings of frictional grains hold under gravity");
  EXPECT_EQ(error_of(clump_scene("equant") + "preparation: {undercompaction: {target_porosity: 0.4, layers: 2}}\n"),
            "scene.yaml: preparation.undercompaction.target_porosity: undercompaction takes spheres; the scene has"
            " clumps");
}

}  // namespace
}  // namespace soil_dem::scene
