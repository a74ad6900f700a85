// Scene keys of the cohesion and bond models: valid parsing, and one test per validation rule
// (the message names the file, the key path and the value or the reason).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "soil_dem/scene/scene_loader.h"

namespace soil_dem::scene {
namespace {

using ::testing::HasSubstr;

// A valid scene whose clay-clay interaction line is replaced by each test.
std::string scene_with(const std::string& clay_interaction, const std::string& walls = "") {
  return "name: cohesion\n"
         "materials:\n"
         "  - {name: clay, density: 2000, youngs_modulus: 1e7, poisson_ratio: 0.3}\n"
         "  - {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}\n"
         "interactions:\n"
         "  - " + clay_interaction + "\n"
         "  - {materials: [clay, steel], normal: hertz}\n"
         "domain: {min: [0, 0, 0], max: [0.2, 0.2, 0.2]}\n"
         "particles:\n"
         "  - explicit: {material: clay, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005},"
         " {position: [0.1, 0.1, 0.111], radius: 0.005}]}\n" +
         walls + "simulation: {duration: 0.1}\n";
}

std::string error_of(const std::string& text) {
  try {
    parse_scene_text(text, "scene.yaml", {});
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

const std::string kLuding =
    "{materials: [clay, clay], normal: linear, normal_stiffness: 3.5e5, friction: 0.34,"
    " cohesion: {model: luding, unloading_stiffness: 5e5, cohesive_stiffness: 5e5,"
    " plastic_overlap_fraction: 0.1}}";
const std::string kCapillary =
    "{materials: [clay, clay], normal: hertz,"
    " cohesion: {model: capillary, max_force: 0.01, rupture_distance: 0.001}}";
const std::string kBond =
    "{materials: [clay, clay], normal: hertz, bond: {gap: 0.002, normal_stiffness: 1e10,"
    " shear_stiffness: 5e9, radius_multiplier: 0.8, tensile_strength: 1e6, shear_strength: 2e6}}";

TEST(CohesionKeys, LudingParses) {
  const SceneConfig s = parse_scene_text(scene_with(kLuding), "scene.yaml", {});
  const CohesionConfig& c = s.interactions[0].cohesion;
  EXPECT_EQ(c.model, CohesionModel::luding);
  EXPECT_DOUBLE_EQ(c.unloading_stiffness, 5e5);
  EXPECT_DOUBLE_EQ(c.cohesive_stiffness, 5e5);
  EXPECT_DOUBLE_EQ(c.plastic_overlap_fraction, 0.1);
  EXPECT_EQ(s.interactions[1].cohesion.model, CohesionModel::none);
  EXPECT_FALSE(s.interactions[0].bond.has_value());
}

TEST(CohesionKeys, CapillaryAndBondParse) {
  const SceneConfig a = parse_scene_text(scene_with(kCapillary), "scene.yaml", {});
  EXPECT_EQ(a.interactions[0].cohesion.model, CohesionModel::capillary);
  EXPECT_DOUBLE_EQ(a.interactions[0].cohesion.max_force, 0.01);
  EXPECT_DOUBLE_EQ(a.interactions[0].cohesion.rupture_distance, 0.001);
  const SceneConfig b = parse_scene_text(scene_with(kBond), "scene.yaml", {});
  ASSERT_TRUE(b.interactions[0].bond.has_value());
  const BondConfig& bc = *b.interactions[0].bond;
  EXPECT_DOUBLE_EQ(bc.gap, 0.002);
  EXPECT_DOUBLE_EQ(bc.normal_stiffness, 1e10);
  EXPECT_DOUBLE_EQ(bc.shear_stiffness, 5e9);
  EXPECT_DOUBLE_EQ(bc.radius_multiplier, 0.8);
  EXPECT_DOUBLE_EQ(bc.tensile_strength, 1e6);
  EXPECT_DOUBLE_EQ(bc.shear_strength, 2e6);
}

TEST(CohesionKeys, CapillaryWithoutRuptureDistanceIsAttractiveAtZeroOverlap) {
  const std::string e = error_of(scene_with(
      "{materials: [clay, clay], cohesion: {model: capillary, max_force: 0.01}}"));
  EXPECT_THAT(e, HasSubstr("scene.yaml: interactions.0.cohesion.rupture_distance: missing required key"));
  EXPECT_THAT(e, HasSubstr("attracts at zero overlap"));
}

TEST(CohesionKeys, CapillaryRuptureDistanceMustBePositive) {
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], cohesion: {model: capillary, max_force: 0.01,"
                                " rupture_distance: 0}}")),
            "scene.yaml: interactions.0.cohesion.rupture_distance: value 0 is out of range (0, inf)");
}

TEST(CohesionKeys, CapillaryForceMustBePositive) {
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], cohesion: {model: capillary, max_force: -1,"
                                " rupture_distance: 0.001}}")),
            "scene.yaml: interactions.0.cohesion.max_force: value -1 is out of range (0, inf)");
}

TEST(CohesionKeys, CapillaryAgainstAWallIsRejected) {
  const std::string capillary_steel =
      "{materials: [clay, clay]}\n"
      "  - {materials: [steel, steel], cohesion: {model: capillary, max_force: 0.01, rupture_distance: 0.001}}";
  EXPECT_THAT(error_of(scene_with(capillary_steel,
                                  "walls:\n  - {name: floor, material: steel, plane: {point: [0, 0, 0],"
                                  " normal: [0, 0, 1]}}\n")),
              HasSubstr("scene.yaml: interactions.1.cohesion: capillary cohesion acts between particles "
                        "only, but material 'steel' is used by a wall"));
}

TEST(CohesionKeys, LudingNeedsLinearNormal) {
  EXPECT_THAT(error_of(scene_with("{materials: [clay, clay], normal: hertz, cohesion: {model: luding,"
                                  " unloading_stiffness: 5e5, cohesive_stiffness: 1e5}}")),
              HasSubstr("scene.yaml: interactions.0.cohesion.model: luding needs normal: linear"));
}

TEST(CohesionKeys, LudingUnloadingStiffnessMustExceedLoading) {
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], normal: linear, normal_stiffness: 3.5e5,"
                                " cohesion: {model: luding, unloading_stiffness: 3.5e5, cohesive_stiffness: 1e5}}")),
            "scene.yaml: interactions.0.cohesion.unloading_stiffness: value 350000 is out of range "
            "(350000, inf)");
}

TEST(CohesionKeys, LudingCohesiveStiffnessNotNegative) {
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], normal: linear, normal_stiffness: 3.5e5,"
                                " cohesion: {model: luding, unloading_stiffness: 5e5, cohesive_stiffness: -1}}")),
            "scene.yaml: interactions.0.cohesion.cohesive_stiffness: value -1 is out of range [0, inf)");
}

TEST(CohesionKeys, LudingPlasticFractionRange) {
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], normal: linear, normal_stiffness: 3.5e5,"
                                " cohesion: {model: luding, unloading_stiffness: 5e5, cohesive_stiffness: 1,"
                                " plastic_overlap_fraction: 1.5}}")),
            "scene.yaml: interactions.0.cohesion.plastic_overlap_fraction: value 1.5 is out of range (0, 1]");
}

TEST(CohesionKeys, UnknownModelAndKey) {
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], cohesion: {model: glue}}")),
            "scene.yaml: interactions.0.cohesion.model: unknown value 'glue' (allowed: none, luding, capillary)");
  EXPECT_THAT(error_of(scene_with("{materials: [clay, clay], cohesion: {model: capillary, max_force: 1,"
                                  " rupture_distance: 0.001, surface_tension: 0.07}}")),
              HasSubstr("interactions.0.cohesion.surface_tension: unknown key"));
}

TEST(BondKeys, StrengthsMustBePositive) {
  const std::string base = "{materials: [clay, clay], bond: {gap: 0, normal_stiffness: 1e10, shear_stiffness: 1e10,";
  EXPECT_EQ(error_of(scene_with(base + " tensile_strength: 0, shear_strength: 1e6}}")),
            "scene.yaml: interactions.0.bond.tensile_strength: value 0 is out of range (0, inf)");
  EXPECT_EQ(error_of(scene_with(base + " tensile_strength: 1e6, shear_strength: -2}}")),
            "scene.yaml: interactions.0.bond.shear_strength: value -2 is out of range (0, inf)");
  EXPECT_EQ(error_of(scene_with(base + " tensile_strength: 1e6}}")),
            "scene.yaml: interactions.0.bond.shear_strength: missing required key");
}

TEST(BondKeys, GeometryAndStiffnessRanges) {
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], bond: {gap: -0.001, normal_stiffness: 1e10,"
                                " shear_stiffness: 1e10, tensile_strength: 1, shear_strength: 1}}")),
            "scene.yaml: interactions.0.bond.gap: value -0.001 is out of range [0, inf)");
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], bond: {gap: 0, normal_stiffness: 0,"
                                " shear_stiffness: 1e10, tensile_strength: 1, shear_strength: 1}}")),
            "scene.yaml: interactions.0.bond.normal_stiffness: value 0 is out of range (0, inf)");
  EXPECT_EQ(error_of(scene_with("{materials: [clay, clay], bond: {gap: 0, normal_stiffness: 1,"
                                " shear_stiffness: 1e10, radius_multiplier: 1.5, tensile_strength: 1,"
                                " shear_strength: 1}}")),
            "scene.yaml: interactions.0.bond.radius_multiplier: value 1.5 is out of range (0, 1]");
}

}  // namespace
}  // namespace soil_dem::scene
