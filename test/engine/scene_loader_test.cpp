// Tests for the scene loader: one test per validation rule (the message must name the file, the key
// path, the value and the allowed range or choices), plus valid parsing, overrides and malformed YAML.
#include "soil_dem/scene/scene_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem::scene {
namespace {

using ::testing::HasSubstr;

// A valid scene, one section per field, so each test replaces exactly the section it breaks.
struct SceneText {
  std::string name = "name: test\n";
  std::string materials =
      "materials:\n"
      "  - {name: sand, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
      "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n";
  std::string interactions =
      "interactions:\n"
      "  - {materials: [sand, sand], normal: hertz, restitution: 0.5, friction: 0.5,"
      " rolling_friction: 0.1, rolling_damping: 0.2}\n"
      "  - {materials: [steel, sand], normal: linear, normal_stiffness: 1e5,"
      " tangential_stiffness: 3e4, restitution: 0.6, friction: 0.3}\n";
  std::string domain = "domain: {min: [0, 0, 0], max: [0.2, 0.2, 0.3]}\n";
  std::string particles =
      "particles:\n"
      "  - explicit: {material: sand, spheres: [\n"
      "      {position: [0.15, 0.05, 0.05], radius: 0.005, velocity: [0, 0, -1],"
      " angular_velocity: [1, 2, 3]},\n"
      "      {position: [0.15, 0.05, 0.15], radius: 0.005, fixed: true}]}\n"
      "  - lattice: {material: sand, region: {min: [0.01, 0.01, 0.01], max: [0.09, 0.09, 0.09]},"
      " radius: 0.004, spacing: 0.01, jitter: 0.0005, counts: [8, 8, 8]}\n"
      "  - random:\n"
      "      material: sand\n"
      "      region: {box: {min: [0.1, 0.1, 0.22], max: [0.19, 0.19, 0.29]}}\n"
      "      grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}\n"
      "      count: 100\n"
      "      max_attempts_per_particle: 500\n";
  std::string walls =
      "walls:\n"
      "  - {name: floor, material: steel, plane: {point: [0, 0, 0], normal: [0, 0, 2]}}\n"
      "  - {name: box, material: steel, box: {min: [0, 0, 0], max: [0.2, 0.2, 0.3],"
      " faces: [xmin, xmax, ymin, ymax]}}\n"
      "  - {name: lid, material: steel, plane: {point: [0, 0, 0.3], normal: [0, 0, -1]},"
      " motion: {servo: {target_force: 100, gain: 1e-4, max_speed: 0.01}}}\n";
  std::string simulation =
      "simulation:\n"
      "  gravity: [0, 0, -9.81]\n"
      "  time_step: {dt: 1e-5}\n"
      "  duration: 0.5\n"
      "  seed: 7\n"
      "  skin: 0.001\n"
      "  global_damping: 0.1\n"
      "  threads: 2\n"
      "  blowup_factor: 20\n";
  std::string extra;  // deposition / outputs / anything else

  std::string str() const {
    return name + materials + interactions + domain + particles + walls + simulation + extra;
  }
};

// Only a section replaced by text built from a template: "simulation: {duration: 1, X}".
std::string simulation_with(const std::string& entries) {
  return "simulation: {duration: 0.5, " + entries + "}\n";
}

std::string one_sphere_particles() {
  return "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005}]}\n";
}

std::string random_source(const std::string& body) {
  return "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005}]}\n"
         "  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}, radius: 0.004,"
         " spacing: 0.01}\n"
         "  - random: {material: sand, " + body + "}\n";
}

std::string box_region() { return "region: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}}"; }
std::string uniform_grading() { return "grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}"; }

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene_text(text, "scene.yaml", overrides);
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

// -------------------------------------------------------------------------------------------
// Valid scenes
// -------------------------------------------------------------------------------------------

TEST(SceneLoader, BaseSceneIsValid) { EXPECT_EQ(error_of(SceneText{}.str()), "<no error>"); }

TEST(SceneLoader, FullSceneParsesIntoStructs) {
  const SceneConfig s = parse_scene_text(SceneText{}.str(), "scene.yaml");
  EXPECT_EQ(s.source, "scene.yaml");
  EXPECT_EQ(s.name, "test");
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[1].name, "steel");
  EXPECT_DOUBLE_EQ(s.materials[0].density, 2650);
  EXPECT_DOUBLE_EQ(s.materials[1].youngs_modulus, 2.0e11);
  EXPECT_DOUBLE_EQ(s.materials[0].poisson_ratio, 0.25);

  ASSERT_EQ(s.interactions.size(), 2u);
  EXPECT_EQ(s.interactions[0].normal, NormalLaw::hertz);
  EXPECT_DOUBLE_EQ(s.interactions[0].rolling_friction, 0.1);
  EXPECT_DOUBLE_EQ(s.interactions[0].rolling_damping, 0.2);
  EXPECT_EQ(s.interactions[1].material_a, "steel");
  EXPECT_EQ(s.interactions[1].material_b, "sand");
  EXPECT_EQ(s.interactions[1].normal, NormalLaw::linear);
  EXPECT_DOUBLE_EQ(s.interactions[1].normal_stiffness, 1e5);
  EXPECT_DOUBLE_EQ(s.interactions[1].tangential_stiffness, 3e4);
  EXPECT_DOUBLE_EQ(s.interactions[1].restitution, 0.6);
  EXPECT_DOUBLE_EQ(s.interactions[1].friction, 0.3);

  EXPECT_DOUBLE_EQ(s.domain.max.z, 0.3);

  ASSERT_EQ(s.particles.size(), 3u);
  const auto& ex = std::get<ExplicitParticles>(s.particles[0]);
  EXPECT_EQ(ex.material, "sand");
  ASSERT_EQ(ex.spheres.size(), 2u);
  EXPECT_DOUBLE_EQ(ex.spheres[0].position.x, 0.15);
  EXPECT_DOUBLE_EQ(ex.spheres[0].velocity.z, -1);
  EXPECT_DOUBLE_EQ(ex.spheres[0].angular_velocity.y, 2);
  EXPECT_FALSE(ex.spheres[0].fixed);
  EXPECT_TRUE(ex.spheres[1].fixed);
  const auto& lat = std::get<LatticeParticles>(s.particles[1]);
  EXPECT_DOUBLE_EQ(lat.spacing, 0.01);
  EXPECT_DOUBLE_EQ(lat.jitter, 0.0005);
  ASSERT_TRUE(lat.counts.has_value());
  EXPECT_EQ((*lat.counts)[2], 8);
  const auto& rnd = std::get<RandomParticles>(s.particles[2]);
  EXPECT_DOUBLE_EQ(std::get<BoxRegion>(rnd.region).max.z, 0.29);
  EXPECT_DOUBLE_EQ(std::get<UniformGrading>(rnd.grading).max_diameter, 0.006);
  ASSERT_TRUE(rnd.count.has_value());
  EXPECT_EQ(*rnd.count, 100);
  EXPECT_FALSE(rnd.solid_fraction.has_value());
  EXPECT_EQ(rnd.max_attempts_per_particle, 500);

  ASSERT_EQ(s.walls.size(), 3u);
  EXPECT_EQ(s.walls[0].name, "floor");
  EXPECT_TRUE(std::holds_alternative<FixedMotion>(s.walls[0].motion));
  const auto& box = std::get<BoxWall>(s.walls[1].geometry);
  ASSERT_EQ(box.faces.size(), 4u);
  EXPECT_EQ(box.faces[3], BoxFace::ymax);
  const auto& servo = std::get<ServoMotion>(s.walls[2].motion);
  EXPECT_DOUBLE_EQ(servo.target_force, 100);
  EXPECT_DOUBLE_EQ(servo.gain, 1e-4);
  EXPECT_DOUBLE_EQ(servo.max_speed, 0.01);

  EXPECT_DOUBLE_EQ(s.simulation.gravity.z, -9.81);
  ASSERT_TRUE(s.simulation.time_step.dt.has_value());
  EXPECT_DOUBLE_EQ(*s.simulation.time_step.dt, 1e-5);
  EXPECT_FALSE(s.simulation.time_step.fraction_of_critical.has_value());
  EXPECT_DOUBLE_EQ(s.simulation.duration, 0.5);
  EXPECT_EQ(s.simulation.seed, 7u);
  EXPECT_DOUBLE_EQ(s.simulation.skin, 0.001);
  EXPECT_DOUBLE_EQ(s.simulation.global_damping, 0.1);
  EXPECT_EQ(s.simulation.threads, 2);
  EXPECT_DOUBLE_EQ(s.simulation.blowup_factor, 20);
  EXPECT_FALSE(s.deposition.enabled);
  EXPECT_FALSE(s.outputs.timeseries.has_value());
}

TEST(SceneLoader, DefaultsAreFilledIn) {
  SceneText t;
  t.name = "";
  t.materials = "materials: [{name: sand}, {name: steel}]\n";
  t.interactions =
      "interactions:\n  - {materials: [sand, sand]}\n"
      "  - {materials: [sand, steel], normal: linear, normal_stiffness: 7e4}\n";
  t.particles = one_sphere_particles();
  t.walls = "walls: [{name: b, material: steel, box: {min: [0, 0, 0], max: [1, 1, 1]}}]\n";
  t.simulation = "simulation: {duration: 1}\n";
  const SceneConfig s = parse_scene_text(t.str(), "dir/settle.yaml");
  EXPECT_EQ(s.name, "settle");
  EXPECT_DOUBLE_EQ(s.materials[0].density, 2600);
  EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 1e7);
  EXPECT_DOUBLE_EQ(s.materials[0].poisson_ratio, 0.3);
  EXPECT_EQ(s.interactions[0].normal, NormalLaw::hertz);
  EXPECT_DOUBLE_EQ(s.interactions[0].restitution, 0.5);
  EXPECT_DOUBLE_EQ(s.interactions[0].friction, 0.5);
  EXPECT_DOUBLE_EQ(s.interactions[0].rolling_friction, 0.0);
  EXPECT_DOUBLE_EQ(s.interactions[1].tangential_stiffness, 2e4);  // 2/7 of k_n
  EXPECT_EQ(std::get<BoxWall>(s.walls[0].geometry).faces.size(), 6u);
  ASSERT_TRUE(s.simulation.time_step.fraction_of_critical.has_value());
  EXPECT_DOUBLE_EQ(*s.simulation.time_step.fraction_of_critical, 0.2);
  EXPECT_FALSE(s.simulation.time_step.dt.has_value());
  EXPECT_DOUBLE_EQ(s.simulation.gravity.z, -9.81);
  EXPECT_EQ(s.simulation.seed, 1u);
  EXPECT_DOUBLE_EQ(s.simulation.blowup_factor, 10);
}

TEST(SceneLoader, DirectionsAreNormalised) {
  SceneText t;
  t.walls = "walls:\n  - {name: floor, material: steel, plane: {point: [0, 0, 0], normal: [0, 3, 4]}}\n"
            "  - {name: drum, material: steel, cylinder: {axis_point: [0.1, 0.1, 0],"
            " axis_direction: [0, 0, 5], radius: 0.1}}\n";
  const SceneConfig s = parse_scene_text(t.str(), "scene.yaml");
  const auto& plane = std::get<PlaneWall>(s.walls[0].geometry);
  EXPECT_DOUBLE_EQ(plane.normal.y, 0.6);
  EXPECT_DOUBLE_EQ(plane.normal.z, 0.8);
  const auto& cyl = std::get<CylinderWall>(s.walls[1].geometry);
  EXPECT_DOUBLE_EQ(cyl.axis_direction.z, 1.0);
  EXPECT_DOUBLE_EQ(cyl.radius, 0.1);
}

TEST(SceneLoader, RandomWithCylinderSieveAndSolidFraction) {
  SceneText t;
  t.particles = random_source(
      "region: {cylinder: {base_center: [0.1, 0.1, 0], radius: 0.05, height: 0.1}},"
      " grading: {sieve: [[0.002, 0], [0.004, 50], [0.006, 100]]}, solid_fraction: 0.3");
  const SceneConfig s = parse_scene_text(t.str(), "scene.yaml");
  const auto& rnd = std::get<RandomParticles>(s.particles[2]);
  const auto& cyl = std::get<CylinderRegion>(rnd.region);
  EXPECT_DOUBLE_EQ(cyl.base_center.x, 0.1);
  EXPECT_DOUBLE_EQ(cyl.radius, 0.05);
  EXPECT_DOUBLE_EQ(cyl.height, 0.1);
  const auto& sieve = std::get<SieveGrading>(rnd.grading);
  ASSERT_EQ(sieve.points.size(), 3u);
  EXPECT_DOUBLE_EQ(sieve.points[1].diameter, 0.004);
  EXPECT_DOUBLE_EQ(sieve.points[1].percent_passing, 50);
  ASSERT_TRUE(rnd.solid_fraction.has_value());
  EXPECT_DOUBLE_EQ(*rnd.solid_fraction, 0.3);
  EXPECT_FALSE(rnd.count.has_value());
  EXPECT_EQ(rnd.max_attempts_per_particle, 1000);
}

TEST(SceneLoader, ScaledLinearAndVelocityMotionAndFraction) {
  SceneText t;
  t.interactions =
      "interactions:\n  - {materials: [sand, sand], normal: scaled_linear, tangential_stiffness_ratio: 0.5}\n"
      "  - {materials: [sand, steel], normal: scaled_linear}\n";
  t.walls = "walls: [{name: w, material: steel, plane: {point: [0, 0, 0], normal: [0, 0, 1]},"
            " motion: {velocity: [0, 0, 0.01]}}]\n";
  t.simulation = simulation_with("time_step: {fraction_of_critical: 0.1, allow_unstable: true}");
  const SceneConfig s = parse_scene_text(t.str(), "scene.yaml");
  EXPECT_EQ(s.interactions[0].normal, NormalLaw::scaled_linear);
  EXPECT_DOUBLE_EQ(s.interactions[0].tangential_stiffness_ratio, 0.5);
  EXPECT_DOUBLE_EQ(s.interactions[1].tangential_stiffness_ratio, 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(std::get<VelocityMotion>(s.walls[0].motion).velocity.z, 0.01);
  EXPECT_DOUBLE_EQ(*s.simulation.time_step.fraction_of_critical, 0.1);
  EXPECT_TRUE(s.simulation.time_step.allow_unstable);
}

TEST(SceneLoader, DepositionAndOutputsParse) {
  SceneText t;
  t.extra =
      "deposition: {kinetic_energy_per_particle: 1e-8, max_time: 5, check_interval: 0.02}\n"
      "outputs:\n"
      "  timeseries: {file: ts.csv, interval: 1e-3, quantities: [time, kinetic_energy, wall_forces,"
      " coordination_number]}\n"
      "  traces: {interval: 2e-3, ids: [0, 5]}\n"
      "  frames: {file: f.h5, interval: 0.01, contacts: true, compression: 6}\n";
  const SceneConfig s = parse_scene_text(t.str(), "scene.yaml");
  EXPECT_TRUE(s.deposition.enabled);  // section present -> enabled by default
  EXPECT_DOUBLE_EQ(s.deposition.kinetic_energy_per_particle, 1e-8);
  EXPECT_DOUBLE_EQ(s.deposition.max_time, 5);
  EXPECT_DOUBLE_EQ(s.deposition.check_interval, 0.02);
  ASSERT_TRUE(s.outputs.timeseries.has_value());
  EXPECT_EQ(s.outputs.timeseries->file, "ts.csv");
  EXPECT_EQ(s.outputs.timeseries->quantities,
            (std::vector<SeriesQuantity>{SeriesQuantity::time, SeriesQuantity::kinetic_energy,
                                         SeriesQuantity::wall_forces, SeriesQuantity::coordination_number}));
  ASSERT_TRUE(s.outputs.traces.has_value());
  EXPECT_EQ(s.outputs.traces->file, "traces.csv");
  EXPECT_EQ(s.outputs.traces->ids, (std::vector<long>{0, 5}));
  ASSERT_TRUE(s.outputs.frames.has_value());
  EXPECT_TRUE(s.outputs.frames->contacts);
  EXPECT_EQ(s.outputs.frames->compression, 6);
}

TEST(SceneLoader, DepositionCanBeDisabledExplicitly) {
  SceneText t;
  t.extra = "deposition: {enabled: false}\n";
  EXPECT_FALSE(parse_scene_text(t.str(), "scene.yaml").deposition.enabled);
}

TEST(SceneLoader, TouchingExplicitSpheresAreAllowed) {
  SceneText t;
  t.particles =
      "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005},"
      " {position: [0.11, 0.1, 0.1], radius: 0.005}]}\n";
  EXPECT_EQ(error_of(t.str()), "<no error>");
}

TEST(SceneLoader, LoadSceneFileReadsFileAndNamesIt) {
  const std::string path = ::testing::TempDir() + "scene_loader_test_scene.yaml";
  {
    std::ofstream out(path);
    out << SceneText{}.str();
  }
  const SceneConfig s = load_scene_file(path, {"simulation.duration=3"});
  EXPECT_EQ(s.source, path);
  EXPECT_DOUBLE_EQ(s.simulation.duration, 3);
  std::remove(path.c_str());
}

TEST(SceneLoader, LoadSceneFileMissingFile) {
  try {
    load_scene_file("/nonexistent/dir/scene.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/scene.yaml: cannot open scene file"));
  }
}

// -------------------------------------------------------------------------------------------
// Overrides
// -------------------------------------------------------------------------------------------

TEST(SceneOverrides, Scalar) {
  const SceneConfig s = parse_scene_text(SceneText{}.str(), "scene.yaml", {"simulation.duration=2.5"});
  EXPECT_DOUBLE_EQ(s.simulation.duration, 2.5);
}

TEST(SceneOverrides, Nested) {
  const SceneConfig s = parse_scene_text(SceneText{}.str(), "scene.yaml", {"simulation.time_step.dt=2e-6"});
  EXPECT_DOUBLE_EQ(*s.simulation.time_step.dt, 2e-6);
}

TEST(SceneOverrides, ListIndex) {
  const SceneConfig s = parse_scene_text(SceneText{}.str(), "scene.yaml", {"materials.1.density=2000"});
  EXPECT_DOUBLE_EQ(s.materials[1].density, 2000);
  EXPECT_DOUBLE_EQ(s.materials[0].density, 2650);
}

TEST(SceneOverrides, ListValueCreatesMissingKeys) {
  // walls.0 has no motion key: the override creates motion and motion.velocity.
  const SceneConfig s =
      parse_scene_text(SceneText{}.str(), "scene.yaml", {"walls.0.motion.velocity=[0,0,-0.01]"});
  EXPECT_DOUBLE_EQ(std::get<VelocityMotion>(s.walls[0].motion).velocity.z, -0.01);
}

TEST(SceneOverrides, CreatesMissingSection) {
  SceneText t;
  const SceneConfig s = parse_scene_text(t.str(), "scene.yaml", {"deposition.max_time=3"});
  EXPECT_TRUE(s.deposition.enabled);
  EXPECT_DOUBLE_EQ(s.deposition.max_time, 3);
}

TEST(SceneOverrides, ReplacesWholeList) {
  const SceneConfig s = parse_scene_text(SceneText{}.str(), "scene.yaml",
                                         {"walls.1.box.faces=[zmin]"});
  EXPECT_EQ(std::get<BoxWall>(s.walls[1].geometry).faces, std::vector<BoxFace>{BoxFace::zmin});
}

TEST(SceneOverrides, AppliedInOrder) {
  const SceneConfig s = parse_scene_text(SceneText{}.str(), "scene.yaml",
                                         {"simulation.seed=3", "simulation.seed=4", "name=other"});
  EXPECT_EQ(s.simulation.seed, 4u);
  EXPECT_EQ(s.name, "other");
}

TEST(SceneOverrides, BadIndexNamesOverride) {
  EXPECT_THAT(error_of(SceneText{}.str(), {"materials.5.density=1"}),
              HasSubstr("scene.yaml: override 'materials.5.density=1': materials.5: index 5 is out of range"
                        " (list has 2 entries)"));
}

TEST(SceneOverrides, NonNumericIndexIntoList) {
  EXPECT_THAT(error_of(SceneText{}.str(), {"materials.sand.density=1"}),
              HasSubstr("override 'materials.sand.density=1': materials.sand: 'sand' is not a list index"));
}

TEST(SceneOverrides, KeyBelowScalar) {
  EXPECT_THAT(error_of(SceneText{}.str(), {"simulation.duration.x=1"}),
              HasSubstr("override 'simulation.duration.x=1': simulation.duration is a single value"));
}

TEST(SceneOverrides, MissingEquals) {
  EXPECT_THAT(error_of(SceneText{}.str(), {"simulation.duration"}),
              HasSubstr("scene.yaml: override 'simulation.duration': expected key.path=value"));
}

TEST(SceneOverrides, MalformedValue) {
  EXPECT_THAT(error_of(SceneText{}.str(), {"simulation.gravity=[0,0"}),
              HasSubstr("override 'simulation.gravity=[0,0': malformed YAML value"));
}

TEST(SceneOverrides, ValueIsValidated) {
  EXPECT_THAT(error_of(SceneText{}.str(), {"simulation.duration=-1"}),
              HasSubstr("scene.yaml: simulation.duration: value -1 is out of range (0, inf)"));
}

TEST(SceneOverrides, NewUnknownKeyIsRejected) {
  EXPECT_THAT(error_of(SceneText{}.str(), {"simulation.gravty=[0,0,-1]"}),
              HasSubstr("scene.yaml: simulation.gravty: unknown key"));
}

// -------------------------------------------------------------------------------------------
// Syntax, types, unknown and missing keys
// -------------------------------------------------------------------------------------------

TEST(SceneSyntax, MalformedYamlGivesLineAndColumn) {
  const std::string text = "name: a\nsimulation: {duration: 1}\nseed: 1\n  x: 2\n";
  EXPECT_EQ(error_of(text), "scene.yaml: line 4, column 4: malformed YAML: illegal map value");
}

TEST(SceneSyntax, UnclosedFlowList) {
  EXPECT_THAT(error_of("name: a\ndomain: {min: [0, 0, 0\n"), HasSubstr("scene.yaml: line 3, column 1: malformed YAML: "));
}

TEST(SceneSyntax, EmptyText) { EXPECT_EQ(error_of(""), "scene.yaml: scene is empty"); }

TEST(SceneSyntax, TopLevelMustBeMap) {
  EXPECT_EQ(error_of("- 1\n- 2\n"), "scene.yaml: expected a map at the top level, got a list");
}

TEST(SceneSyntax, DuplicateKey) {
  SceneText t;
  t.simulation += "  duration: 2\n";
  EXPECT_THAT(error_of(t.str()), HasSubstr("scene.yaml: simulation.duration: duplicate key"));
}

TEST(SceneTypes, StringWhereNumberExpected) {
  SceneText t;
  t.simulation = "simulation: {duration: abc}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.duration: expected a number, got 'abc'");
}

TEST(SceneTypes, MapWhereListExpected) {
  SceneText t;
  t.materials = "materials: {name: sand}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials: expected a list, got a map");
}

TEST(SceneTypes, ListWhereMapExpected) {
  SceneText t;
  t.domain = "domain: [0, 1]\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: domain: expected a map, got a list");
}

TEST(SceneTypes, VectorNeedsThreeNumbers) {
  SceneText t;
  t.simulation = simulation_with("gravity: [0, -9.81]");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.gravity: expected a list of 3 numbers, got 2 items");
}

TEST(SceneTypes, VectorComponentMustBeNumber) {
  SceneText t;
  t.simulation = simulation_with("gravity: [0, x, -9.81]");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.gravity.1: expected a number, got 'x'");
}

TEST(SceneTypes, NanRejected) {
  SceneText t;
  t.materials = "materials: [{name: sand, density: .nan}, {name: steel}]\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials.0.density: expected a finite number, got '.nan'");
}

TEST(SceneTypes, InfinityRejected) {
  SceneText t;
  t.simulation = "simulation: {duration: .inf}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.duration: expected a finite number, got '.inf'");
}

TEST(SceneTypes, NullWhereNumberExpected) {
  SceneText t;
  t.simulation = "simulation: {duration: }\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.duration: expected a number, got null");
}

TEST(SceneTypes, BooleanExpected) {
  SceneText t;
  t.particles = "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1],"
                " radius: 0.005, fixed: maybe}]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0.explicit.spheres.0.fixed: expected true or false, got 'maybe'");
}

TEST(SceneTypes, IntegerExpected) {
  SceneText t;
  t.particles = random_source(box_region() + ", " + uniform_grading() + ", count: 1.5");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.count: expected an integer, got '1.5'");
}

TEST(SceneKeys, UnknownKeyListsAllowedKeys) {
  SceneText t;
  t.simulation += "  gravty: [0, 0, -1]\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: simulation.gravty: unknown key (allowed: gravity, preset, time_step, softening,"
            " coarse_graining, grain_budget, duration, seed, skin, skin_fraction,"
            " global_damping, threads, blowup_factor, energy_growth_factor, overlap_limit, plane_strain, sleep)");
}

TEST(SceneKeys, UnknownNestedKey) {
  SceneText t;
  t.materials = "materials: [{name: sand, densty: 1}, {name: steel}]\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: materials.0.densty: unknown key (allowed: name, density, youngs_modulus, poisson_ratio)");
}

TEST(SceneKeys, UnknownTopLevelKey) {
  SceneText t;
  t.extra = "output: {}\n";
  EXPECT_THAT(error_of(t.str()), HasSubstr("scene.yaml: output: unknown key (allowed: name, materials,"));
}

TEST(SceneKeys, MissingRequiredKey) {
  SceneText t;
  t.simulation = "simulation: {seed: 1}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.duration: missing required key");
}

TEST(SceneKeys, MissingRequiredKeyHintsAtMisspelling) {
  SceneText t;
  t.simulation = "simulation: {duratoin: 1}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: simulation.duration: missing required key (is 'duratoin' a misspelling?)");
}

TEST(SceneKeys, MissingTopLevelSection) {
  SceneText t;
  t.domain = "";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: domain: missing required key");
}

// -------------------------------------------------------------------------------------------
// Materials
// -------------------------------------------------------------------------------------------

std::string materials_with(const std::string& sand_entries) {
  return "materials: [{name: sand, " + sand_entries + "}, {name: steel}]\n";
}

TEST(SceneMaterials, DensityPositive) {
  SceneText t;
  t.materials = materials_with("density: 0");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials.0.density: value 0 is out of range (0, inf)");
}

TEST(SceneMaterials, YoungsModulusPositive) {
  SceneText t;
  t.materials = materials_with("youngs_modulus: -1e6");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials.0.youngs_modulus: value -1e+06 is out of range (0, inf)");
}

TEST(SceneMaterials, PoissonRatioBelowHalf) {
  SceneText t;
  t.materials = materials_with("poisson_ratio: 0.5");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials.0.poisson_ratio: value 0.5 is out of range [0, 0.5)");
}

TEST(SceneMaterials, PoissonRatioNonNegative) {
  SceneText t;
  t.materials = materials_with("poisson_ratio: -0.1");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials.0.poisson_ratio: value -0.1 is out of range [0, 0.5)");
}

TEST(SceneMaterials, NamesUnique) {
  SceneText t;
  t.materials = "materials: [{name: sand}, {name: steel}, {name: sand}]\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: materials.2.name: duplicate material name 'sand' (already used by materials.0)");
}

TEST(SceneMaterials, NameNonEmpty) {
  SceneText t;
  t.materials = "materials: [{name: ''}, {name: steel}]\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials.0.name: name must not be empty");
}

TEST(SceneMaterials, AtLeastOne) {
  SceneText t;
  t.materials = "materials: []\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: materials: list must not be empty");
}

// -------------------------------------------------------------------------------------------
// Interactions
// -------------------------------------------------------------------------------------------

std::string interactions_with(const std::string& sand_sand_entries) {
  return "interactions:\n  - {materials: [sand, sand], " + sand_sand_entries +
         "}\n  - {materials: [sand, steel]}\n";
}

TEST(SceneInteractions, RestitutionAboveZero) {
  SceneText t;
  t.interactions = interactions_with("restitution: 0");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.restitution: value 0 is out of range (0, 1]");
}

TEST(SceneInteractions, RestitutionAtMostOne) {
  SceneText t;
  t.interactions = interactions_with("restitution: 1.2");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.restitution: value 1.2 is out of range (0, 1]");
}

TEST(SceneInteractions, FrictionRange) {
  SceneText t;
  t.interactions = interactions_with("friction: 11");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.friction: value 11 is out of range [0, 10]");
}

TEST(SceneInteractions, RollingFrictionRange) {
  SceneText t;
  t.interactions = interactions_with("rolling_friction: -0.01");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.rolling_friction: value -0.01 is out of range [0, 10]");
}

TEST(SceneInteractions, RollingDampingRange) {
  SceneText t;
  t.interactions = interactions_with("rolling_damping: 1.5");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.rolling_damping: value 1.5 is out of range [0, 1]");
}

TEST(SceneInteractions, LinearNeedsNormalStiffness) {
  SceneText t;
  t.interactions = interactions_with("normal: linear");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.normal_stiffness: missing required key");
}

TEST(SceneInteractions, LinearNormalStiffnessPositive) {
  SceneText t;
  t.interactions = interactions_with("normal: linear, normal_stiffness: 0");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.normal_stiffness: value 0 is out of range (0, inf)");
}

TEST(SceneInteractions, TangentialStiffnessNonNegative) {
  SceneText t;
  t.interactions = interactions_with("normal: linear, normal_stiffness: 1e5, tangential_stiffness: -1");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions.0.tangential_stiffness: value -1 is out of range [0, inf)");
}

TEST(SceneInteractions, StiffnessOnlyForLinearLaw) {
  SceneText t;
  t.interactions = interactions_with("normal: hertz, normal_stiffness: 1e5");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: interactions.0.normal_stiffness: only allowed with normal: linear");
}

TEST(SceneInteractions, StiffnessRatioRange) {
  SceneText t;
  t.interactions = interactions_with("normal: scaled_linear, tangential_stiffness_ratio: 12");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions.0.tangential_stiffness_ratio: value 12 is out of range [0, 10]");
}

TEST(SceneInteractions, UnknownLaw) {
  SceneText t;
  t.interactions = interactions_with("normal: herz");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions.0.normal: unknown value 'herz' (allowed: linear, scaled_linear, hertz)");
}

TEST(SceneInteractions, UnknownMaterial) {
  SceneText t;
  t.interactions = "interactions:\n  - {materials: [sand, sand]}\n  - {materials: [sand, stel]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions.1.materials.1: unknown material 'stel' (defined: sand, steel)");
}

TEST(SceneInteractions, ExactlyTwoMaterials) {
  SceneText t;
  t.interactions = "interactions:\n  - {materials: [sand]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions.0.materials: expected a list of 2 material names, got 1 item");
}

TEST(SceneInteractions, DuplicatePairInEitherOrder) {
  SceneText t;
  t.interactions += "  - {materials: [sand, steel]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions.2.materials: duplicate pair (sand, steel), already defined by interactions.1");
}

TEST(SceneInteractions, MissingParticleParticlePair) {
  SceneText t;
  t.materials = "materials: [{name: sand}, {name: steel}, {name: clay}]\n";
  t.particles = one_sphere_particles() +
                "  - lattice: {material: clay, region: {min: [0, 0, 0], max: [0.05, 0.05, 0.05]},"
                " radius: 0.004, spacing: 0.01}\n";
  t.interactions += "  - {materials: [clay, clay]}\n  - {materials: [clay, steel]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions: missing interaction for material pair (sand, clay) (particles meet particles)");
}

TEST(SceneInteractions, MissingParticleWallPair) {
  SceneText t;
  t.interactions = "interactions:\n  - {materials: [sand, sand]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: interactions: missing interaction for material pair (sand, steel) (particles meet walls)");
}

TEST(SceneInteractions, UnusedMaterialNeedsNoPair) {
  SceneText t;
  t.materials = "materials: [{name: sand}, {name: steel}, {name: unused}]\n";
  EXPECT_EQ(error_of(t.str()), "<no error>");
}

// -------------------------------------------------------------------------------------------
// Domain and particles
// -------------------------------------------------------------------------------------------

TEST(SceneDomain, MinBelowMax) {
  SceneText t;
  t.domain = "domain: {min: [0, 0, 0.3], max: [0.2, 0.2, 0.3]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: domain.max.2: value 0.3 is out of range (0.3, inf) (max must exceed min on every axis)");
}

TEST(SceneParticles, NoParticlesIsAnError) {
  SceneText t;
  t.particles = "particles: []\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles: scene has no particles");
}

TEST(SceneParticles, MissingParticlesSectionIsAnError) {
  SceneText t;
  t.particles = "";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles: scene has no particles");
}

TEST(SceneParticles, ExactlyOneSourceKind) {
  SceneText t;
  t.particles = "particles:\n  - {explicit: {material: sand, spheres: []}, lattice: {material: sand}}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0: exactly one of 'explicit', 'lattice', 'random', 'clumps' is required");
}

TEST(SceneParticles, UnknownMaterial) {
  SceneText t;
  t.particles = "particles:\n  - explicit: {material: snad, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005}]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0.explicit.material: unknown material 'snad' (defined: sand, steel)");
}

TEST(SceneParticles, ExplicitRadiusPositive) {
  SceneText t;
  t.particles = "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1], radius: -0.005}]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0.explicit.spheres.0.radius: value -0.005 is out of range (0, inf)");
}

TEST(SceneParticles, ExplicitSphereInsideDomain) {
  SceneText t;
  t.particles = "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005},"
                " {position: [0.1, 0.1, 0.298], radius: 0.005}]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0.explicit.spheres.1: sphere at (0.1, 0.1, 0.298) with radius 0.005 is not"
            " inside the domain [(0, 0, 0), (0.2, 0.2, 0.3)]");
}

TEST(SceneParticles, ExplicitSpheresMustNotOverlap) {
  SceneText t;
  t.particles = "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005},"
                " {position: [0.15, 0.1, 0.1], radius: 0.005}, {position: [0.108, 0.1, 0.1], radius: 0.005}]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0.explicit.spheres.2: overlaps particles.0.explicit.spheres.0"
            " (centre distance 0.008 < sum of radii 0.01)");
}

TEST(SceneParticles, OverlapAcrossExplicitSources) {
  SceneText t;
  t.particles = "particles:\n  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.1], radius: 0.005}]}\n"
                "  - explicit: {material: sand, spheres: [{position: [0.1, 0.1, 0.105], radius: 0.005}]}\n";
  EXPECT_THAT(error_of(t.str()),
              HasSubstr("scene.yaml: particles.1.explicit.spheres.0: overlaps particles.0.explicit.spheres.0"));
}

TEST(SceneParticles, OverlapFoundInLargeList) {
  // 40 x 40 x 10 touching spheres (16000) plus one overlapping the middle of the pack.
  std::string spheres;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) {
      for (int k = 0; k < 10; ++k) {
        spheres += "{position: [" + std::to_string(0.005 + 0.01 * i) + ", " + std::to_string(0.005 + 0.01 * j) +
                   ", " + std::to_string(0.005 + 0.01 * k) + "], radius: 0.005},";
      }
    }
  }
  spheres += "{position: [0.2, 0.2, 0.05], radius: 0.005}";
  SceneText t;
  t.domain = "domain: {min: [0, 0, 0], max: [0.4, 0.4, 0.1]}\n";
  t.walls = "";
  t.interactions = "interactions: [{materials: [sand, sand]}]\n";
  t.particles = "particles:\n  - explicit: {material: sand, spheres: [" + spheres + "]}\n";
  EXPECT_THAT(error_of(t.str()), HasSubstr("particles.0.explicit.spheres.16000: overlaps particles.0.explicit.spheres."));
}

TEST(SceneParticles, LatticeSpacingAtLeastDiameter) {
  SceneText t;
  t.particles = "particles:\n  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]},"
                " radius: 0.005, spacing: 0.008}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0.lattice.spacing: value 0.008 is out of range [0.01, inf) (spacing >= 2 radius)");
}

TEST(SceneParticles, LatticeJitterRange) {
  SceneText t;
  t.particles = "particles:\n  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]},"
                " radius: 0.005, spacing: 0.011, jitter: 0.001}\n";
  EXPECT_THAT(error_of(t.str()),
              HasSubstr("scene.yaml: particles.0.lattice.jitter: value 0.001 is out of range [0, 0.0005]"
                        " (jitter <= (spacing - 2 radius) / 2)"));
}

TEST(SceneParticles, LatticeJitterAtExactLimitIsAccepted) {
  SceneText t;
  t.particles = "particles:\n  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]},"
                " radius: 0.005, spacing: 0.011, jitter: 0.0005}\n";
  const SceneConfig s = parse_scene_text(t.str(), "scene.yaml");
  EXPECT_NEAR(std::get<LatticeParticles>(s.particles[0]).jitter, 0.0005, 1e-15);
}

TEST(SceneParticles, LatticeRegionMinBelowMax) {
  SceneText t;
  t.particles = "particles:\n  - lattice: {material: sand, region: {min: [0, 0.1, 0], max: [0.1, 0.05, 0.1]},"
                " radius: 0.005, spacing: 0.011}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.0.lattice.region.max.1: value 0.05 is out of range"
                               " (0.1, inf) (max must exceed min on every axis)");
}

TEST(SceneParticles, LatticeCountsPositive) {
  SceneText t;
  t.particles = "particles:\n  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]},"
                " radius: 0.005, spacing: 0.011, counts: [2, 0, 2]}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.0.lattice.counts.1: value 0 is out of range [1, 1e+09]");
}

TEST(SceneParticles, RandomCylinderRadiusPositive) {
  SceneText t;
  t.particles = random_source("region: {cylinder: {base_center: [0, 0, 0], radius: 0, height: 0.1}}, " +
                              uniform_grading() + ", count: 10");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random.region.cylinder.radius: value 0 is out of range (0, inf)");
}

TEST(SceneParticles, RandomCylinderHeightPositive) {
  SceneText t;
  t.particles = random_source("region: {cylinder: {base_center: [0, 0, 0], radius: 0.1, height: -1}}, " +
                              uniform_grading() + ", count: 10");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random.region.cylinder.height: value -1 is out of range (0, inf)");
}

TEST(SceneParticles, RandomRegionExactlyOneShape) {
  SceneText t;
  t.particles = random_source("region: {}, " + uniform_grading() + ", count: 10");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random.region: exactly one of 'box', 'cylinder' is required");
}

TEST(SceneParticles, RandomGradingExactlyOne) {
  SceneText t;
  t.particles = random_source(box_region() + ", grading: {unifrom: {}}, count: 10");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random.grading: exactly one of 'uniform', 'sieve' is required");
}

TEST(SceneParticles, UniformMinDiameterPositive) {
  SceneText t;
  t.particles = random_source(box_region() + ", grading: {uniform: {min_diameter: 0, max_diameter: 0.006}}, count: 10");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random.grading.uniform.min_diameter: value 0 is out of range (0, inf)");
}

TEST(SceneParticles, UniformMaxAtLeastMin) {
  SceneText t;
  t.particles = random_source(box_region() + ", grading: {uniform: {min_diameter: 0.006, max_diameter: 0.004}}, count: 10");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.grading.uniform.max_diameter: value 0.004 is out of"
                               " range [0.006, inf) (max_diameter >= min_diameter)");
}

std::string sieve(const std::string& points) {
  return random_source(box_region() + ", grading: {sieve: " + points + "}, count: 10");
}

TEST(SceneParticles, SieveDiametersPositive) {
  SceneText t;
  t.particles = sieve("[[0, 0], [0.004, 100]]");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.grading.sieve.0.0: value 0 is out of range (0, inf)");
}

TEST(SceneParticles, SieveDiametersStrictlyIncreasing) {
  SceneText t;
  t.particles = sieve("[[0.002, 0], [0.004, 50], [0.004, 100]]");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.grading.sieve.2.0: value 0.004 is out of range"
                               " (0.004, inf) (diameters must increase strictly)");
}

TEST(SceneParticles, SievePercentNonDecreasing) {
  SceneText t;
  t.particles = sieve("[[0.002, 60], [0.004, 50], [0.006, 100]]");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.grading.sieve.1.1: value 50 is out of range"
                               " [60, 100] (percent passing must not decrease)");
}

TEST(SceneParticles, SievePercentAtMost100) {
  SceneText t;
  t.particles = sieve("[[0.002, 0], [0.004, 120]]");
  EXPECT_THAT(error_of(t.str()),
              HasSubstr("scene.yaml: particles.2.random.grading.sieve.1.1: value 120 is out of range [0, 100]"));
}

TEST(SceneParticles, SieveLastPointIs100) {
  SceneText t;
  t.particles = sieve("[[0.002, 0], [0.004, 90]]");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.grading.sieve.1.1: value 90 is out of range"
                               " [100, 100] (the last point must have 100 percent passing)");
}

TEST(SceneParticles, SieveNeedsTwoPoints) {
  SceneText t;
  t.particles = sieve("[[0.004, 100]]");
  EXPECT_THAT(error_of(t.str()),
              HasSubstr("scene.yaml: particles.2.random.grading.sieve: expected at least 2 points"));
}

TEST(SceneParticles, CountXorSolidFraction) {
  SceneText t;
  t.particles = random_source(box_region() + ", " + uniform_grading() + ", count: 10, solid_fraction: 0.3");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random: exactly one of 'count', 'solid_fraction' is required");
}

TEST(SceneParticles, CountOrSolidFractionRequired) {
  SceneText t;
  t.particles = random_source(box_region() + ", " + uniform_grading());
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random: exactly one of 'count', 'solid_fraction' is required");
}

TEST(SceneParticles, CountAtLeastOne) {
  SceneText t;
  t.particles = random_source(box_region() + ", " + uniform_grading() + ", count: 0");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.count: value 0 is out of range [1, inf)");
}

TEST(SceneParticles, SolidFractionRange) {
  SceneText t;
  t.particles = random_source(box_region() + ", " + uniform_grading() + ", solid_fraction: 0.65");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: particles.2.random.solid_fraction: value 0.65 is out of range (0, 0.6]");
}

TEST(SceneParticles, MaxAttemptsAtLeastOne) {
  SceneText t;
  t.particles = random_source(box_region() + ", " + uniform_grading() + ", count: 5, max_attempts_per_particle: 0");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: particles.2.random.max_attempts_per_particle: value 0 is out of range [1, inf)");
}

// -------------------------------------------------------------------------------------------
// Walls
// -------------------------------------------------------------------------------------------

std::string one_wall(const std::string& body) { return "walls:\n  - {name: w, material: steel, " + body + "}\n"; }

TEST(SceneWalls, UnknownMaterial) {
  SceneText t;
  t.walls = "walls:\n  - {name: w, material: stel, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.material: unknown material 'stel' (defined: sand, steel)");
}

TEST(SceneWalls, PlaneNormalNonZero) {
  SceneText t;
  t.walls = one_wall("plane: {point: [0, 0, 0], normal: [0, 0, 0]}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.plane.normal: vector (0, 0, 0) must be non-zero");
}

TEST(SceneWalls, CylinderAxisNonZero) {
  SceneText t;
  t.walls = one_wall("cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 0], radius: 0.1}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.cylinder.axis_direction: vector (0, 0, 0) must be non-zero");
}

TEST(SceneWalls, CylinderRadiusPositive) {
  SceneText t;
  t.walls = one_wall("cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.cylinder.radius: value 0 is out of range (0, inf)");
}

TEST(SceneWalls, BoxFaceNames) {
  SceneText t;
  t.walls = one_wall("box: {min: [0, 0, 0], max: [1, 1, 1], faces: [xmin, top]}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.box.faces.1: unknown value 'top' (allowed: xmin, xmax, ymin,"
                               " ymax, zmin, zmax)");
}

TEST(SceneWalls, BoxFacesNoRepeats) {
  SceneText t;
  t.walls = one_wall("box: {min: [0, 0, 0], max: [1, 1, 1], faces: [zmin, xmin, zmin]}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.box.faces.2: face 'zmin' is listed twice");
}

TEST(SceneWalls, BoxMinBelowMax) {
  SceneText t;
  t.walls = one_wall("box: {min: [0, 0, 0], max: [-1, 1, 1]}");
  EXPECT_THAT(error_of(t.str()), HasSubstr("scene.yaml: walls.0.box.max.0: value -1 is out of range (0, inf)"));
}

TEST(SceneWalls, ExactlyOneGeometry) {
  SceneText t;
  t.walls = "walls:\n  - {name: w, material: steel}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0: exactly one of 'plane', 'box', 'cylinder' is required");
}

TEST(SceneWalls, ServoGainPositive) {
  SceneText t;
  t.walls = one_wall("plane: {point: [0, 0, 0], normal: [0, 0, 1]},"
                     " motion: {servo: {target_force: 10, gain: 0, max_speed: 0.01}}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.motion.servo.gain: value 0 is out of range (0, inf)");
}

TEST(SceneWalls, ServoMaxSpeedPositive) {
  SceneText t;
  t.walls = one_wall("plane: {point: [0, 0, 0], normal: [0, 0, 1]},"
                     " motion: {servo: {target_force: 10, gain: 1e-4, max_speed: -0.01}}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.motion.servo.max_speed: value -0.01 is out of range (0, inf)");
}

TEST(SceneWalls, MotionExactlyOneKind) {
  SceneText t;
  t.walls = one_wall("plane: {point: [0, 0, 0], normal: [0, 0, 1]},"
                     " motion: {velocity: [0, 0, 1], servo: {target_force: 1, gain: 1, max_speed: 1}}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.0.motion: at most one of 'velocity', 'servo' may be given, got 'velocity', 'servo'");
}

TEST(SceneWalls, NamesUnique) {
  SceneText t;
  t.walls += "  - {name: floor, material: steel, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: walls.3.name: duplicate wall name 'floor' (already used by walls.0)");
}

// -------------------------------------------------------------------------------------------
// Simulation, deposition, outputs
// -------------------------------------------------------------------------------------------

TEST(SceneSimulation, DurationPositive) {
  SceneText t;
  t.simulation = "simulation: {duration: 0}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.duration: value 0 is out of range (0, inf)");
}

TEST(SceneSimulation, DtPositive) {
  SceneText t;
  t.simulation = simulation_with("time_step: {dt: -1e-5}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.time_step.dt: value -1e-05 is out of range (0, inf)");
}

TEST(SceneSimulation, DtXorFraction) {
  SceneText t;
  t.simulation = simulation_with("time_step: {dt: 1e-5, fraction_of_critical: 0.2}");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.time_step: at most one of 'dt', 'fraction_of_critical'"
                               " may be given, got 'dt', 'fraction_of_critical'");
}

TEST(SceneSimulation, FractionOfCriticalRange) {
  SceneText t;
  t.simulation = simulation_with("time_step: {fraction_of_critical: 1.5}");
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: simulation.time_step.fraction_of_critical: value 1.5 is out of range (0, 1]");
}

TEST(SceneSimulation, SkinNonNegative) {
  SceneText t;
  t.simulation = simulation_with("skin: -0.001");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.skin: value -0.001 is out of range [0, inf)");
}

TEST(SceneSimulation, GlobalDampingBelowOne) {
  SceneText t;
  t.simulation = simulation_with("global_damping: 1");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.global_damping: value 1 is out of range [0, 1)");
}

TEST(SceneSimulation, ThreadsNonNegative) {
  SceneText t;
  t.simulation = simulation_with("threads: -2");
  EXPECT_THAT(error_of(t.str()), HasSubstr("scene.yaml: simulation.threads: value -2 is out of range [0, "));
}

TEST(SceneSimulation, BlowupFactorAboveOne) {
  SceneText t;
  t.simulation = simulation_with("blowup_factor: 1");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.blowup_factor: value 1 is out of range (1, inf)");
}

TEST(SceneSimulation, SeedNonNegative) {
  SceneText t;
  t.simulation = simulation_with("seed: -1");
  EXPECT_EQ(error_of(t.str()), "scene.yaml: simulation.seed: value -1 is out of range [0, inf)");
}

TEST(SceneDeposition, EnergyThresholdPositive) {
  SceneText t;
  t.extra = "deposition: {kinetic_energy_per_particle: 0}\n";
  EXPECT_EQ(error_of(t.str()),
            "scene.yaml: deposition.kinetic_energy_per_particle: value 0 is out of range (0, inf)");
}

TEST(SceneDeposition, MaxTimePositive) {
  SceneText t;
  t.extra = "deposition: {max_time: -5}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: deposition.max_time: value -5 is out of range (0, inf)");
}

TEST(SceneDeposition, CheckIntervalPositive) {
  SceneText t;
  t.extra = "deposition: {check_interval: 0}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: deposition.check_interval: value 0 is out of range (0, inf)");
}

TEST(SceneOutputs, IntervalPositive) {
  SceneText t;
  t.extra = "outputs: {timeseries: {interval: 0, quantities: [time]}}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: outputs.timeseries.interval: value 0 is out of range (0, inf)");
}

TEST(SceneOutputs, UnknownQuantity) {
  SceneText t;
  t.extra = "outputs: {timeseries: {interval: 1e-3, quantities: [time, kinetic]}}\n";
  EXPECT_THAT(error_of(t.str()), HasSubstr("scene.yaml: outputs.timeseries.quantities.1: unknown value 'kinetic'"
                                           " (allowed: time, step, kinetic_energy,"));
}

TEST(SceneOutputs, CompressionRange) {
  SceneText t;
  t.extra = "outputs: {frames: {interval: 0.01, compression: 10}}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: outputs.frames.compression: value 10 is out of range [0, 9]");
}

TEST(SceneOutputs, TraceIdsNonNegative) {
  SceneText t;
  t.extra = "outputs: {traces: {interval: 0.01, ids: [0, -3]}}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: outputs.traces.ids.1: value -3 is out of range [0, inf)");
}

TEST(SceneOutputs, TraceIntervalPositive) {
  SceneText t;
  t.extra = "outputs: {traces: {interval: -1, ids: [0]}}\n";
  EXPECT_EQ(error_of(t.str()), "scene.yaml: outputs.traces.interval: value -1 is out of range (0, inf)");
}


// -------------------------------------------------------------------------------------------
// Tools
// -------------------------------------------------------------------------------------------

namespace tools {

const std::string kUrdf = std::string(SOIL_DEM_SOURCE_DIR) + "/urdf/excavator_plain.urdf";
const std::string kStl = std::string(SOIL_DEM_SOURCE_DIR) + "/urdf/meshes/bucket_plain.stl";

std::string trajectory_points() {
  return "        points:\n"
         "          - {time_from_start: 0.0, positions: [0.1, -0.4, 0.2]}\n"
         "          - {time_from_start: 1.0, positions: [0.0, -0.2, 0.0], velocities: [0, 0, 0]}\n"
         "          - {time_from_start: 2.0, positions: [0.0, 0.0, -0.2], velocities: [0, 0, 0],"
         " accelerations: [0, 0, 0]}\n";
}

std::string robot_tool(const std::string& urdf = kUrdf, const std::string& joints = "[boom_joint, stick_joint, bucket_joint]",
                       const std::string& points = trajectory_points()) {
  return "tools:\n"
         "  - name: bucket\n"
         "    material: steel\n"
         "    robot:\n"
         "      urdf: " + urdf + "\n"
         "      trajectory:\n"
         "        joints: " + joints + "\n" + points;
}

std::string with_tools(const std::string& tools) {
  SceneText t;
  t.extra = tools;
  return t.str();
}

}  // namespace tools

TEST(SceneTools, RobotToolParses) {
  const SceneConfig s = parse_scene_text(tools::with_tools(tools::robot_tool()), "scene.yaml");
  ASSERT_EQ(s.tools.size(), 1u);
  const ToolConfig& t = s.tools[0];
  EXPECT_EQ(t.name, "bucket");
  EXPECT_EQ(t.material, "steel");
  EXPECT_DOUBLE_EQ(t.sphero_radius, 0.01);
  EXPECT_FALSE(t.strike_plane.has_value());
  const auto& r = std::get<RobotToolConfig>(t.source);
  EXPECT_EQ(r.urdf, tools::kUrdf);
  EXPECT_EQ(r.bucket_link, "bucket");
  ASSERT_TRUE(r.trajectory.has_value());
  EXPECT_EQ(r.trajectory->joints, (std::vector<std::string>{"boom_joint", "stick_joint", "bucket_joint"}));
  ASSERT_EQ(r.trajectory->points.size(), 3u);
  EXPECT_DOUBLE_EQ(r.trajectory->points[1].time_from_start, 1.0);
  EXPECT_DOUBLE_EQ(r.trajectory->points[2].positions[2], -0.2);
  EXPECT_TRUE(r.trajectory->points[0].velocities.empty());
  EXPECT_EQ(r.trajectory->points[2].accelerations.size(), 3u);
}

TEST(SceneTools, RelativeUrdfResolvesAgainstSceneFolder) {
  const std::string scene_path = std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/x.yaml";
  const SceneConfig s =
      parse_scene_text(tools::with_tools(tools::robot_tool("../../urdf/excavator_plain.urdf")), scene_path);
  EXPECT_EQ(std::get<RobotToolConfig>(s.tools[0].source).urdf,
            std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/../../urdf/excavator_plain.urdf");
}

TEST(SceneTools, MeshToolParses) {
  const SceneConfig s = parse_scene_text(
      tools::with_tools("tools:\n  - {name: plate, material: steel, sphero_radius: 0.02, mesh: {file: " + tools::kStl +
                        ", scale: [0.1, 0.1, 0.1], motion: {velocity: [1, 0, 0], angular_velocity: [0, 0, 1],"
                        " origin: [0.1, 0.1, 0.1]}}, strike_plane: {point: [0.15, 0, 0], normal: [0, 0, -2]}}\n"),
      "scene.yaml");
  const ToolConfig& t = s.tools[0];
  EXPECT_DOUBLE_EQ(t.sphero_radius, 0.02);
  const auto& m = std::get<MeshToolConfig>(t.source);
  EXPECT_EQ(m.file, tools::kStl);
  EXPECT_DOUBLE_EQ(m.scale.y, 0.1);
  EXPECT_DOUBLE_EQ(m.motion.velocity.x, 1);
  EXPECT_DOUBLE_EQ(m.motion.angular_velocity.z, 1);
  EXPECT_DOUBLE_EQ(m.motion.origin.z, 0.1);
  ASSERT_TRUE(t.strike_plane.has_value());
  EXPECT_DOUBLE_EQ(t.strike_plane->normal.z, -1);
}

TEST(SceneTools, WearDefaultsAndKeys) {
  const SceneConfig d = parse_scene_text(tools::with_tools(tools::robot_tool()), "scene.yaml");
  EXPECT_DOUBLE_EQ(d.tools[0].wear.coefficient, 1e-4);
  EXPECT_DOUBLE_EQ(d.tools[0].wear.hardness, 2e9);
  const SceneConfig s = parse_scene_text(
      tools::with_tools("tools:\n  - {name: plate, material: steel, mesh: {file: " + tools::kStl +
                        "}, wear: {coefficient: 3e-4, hardness: 1.5e9}}\n"),
      "scene.yaml");
  EXPECT_DOUBLE_EQ(s.tools[0].wear.coefficient, 3e-4);
  EXPECT_DOUBLE_EQ(s.tools[0].wear.hardness, 1.5e9);
  const std::string msg = error_of(tools::with_tools("tools:\n  - {name: plate, material: steel, mesh: {file: " +
                                                     tools::kStl + "}, wear: {hardness: 0}}\n"));
  EXPECT_THAT(msg, HasSubstr("hardness"));
  const std::string msg2 = error_of(tools::with_tools("tools:\n  - {name: plate, material: steel, mesh: {file: " +
                                                      tools::kStl + "}, wear: {coefficent: 1}}\n"));
  EXPECT_THAT(msg2, HasSubstr("coefficent"));
}

TEST(SceneTools, ContactModelDefaultsKeysAndRanges) {
  const SceneConfig d = parse_scene_text(tools::with_tools(tools::robot_tool()), "scene.yaml");
  EXPECT_NEAR(d.tools[0].contact.merge_angle, 20 * M_PI / 180, 1e-15);
  EXPECT_EQ(d.tools[0].contact.curvature, scene::ToolCurvature::flat);
  const std::string head = "tools:\n  - {name: plate, material: steel, mesh: {file: " + tools::kStl + "}, ";
  const SceneConfig s = parse_scene_text(
      tools::with_tools(head + "contact: {merge_angle: 0.1, curvature: rounded}}\n"), "scene.yaml");
  EXPECT_DOUBLE_EQ(s.tools[0].contact.merge_angle, 0.1);
  EXPECT_EQ(s.tools[0].contact.curvature, scene::ToolCurvature::rounded);
  EXPECT_THAT(error_of(tools::with_tools(head + "contact: {merge_angle: 1.6}}\n")),
              HasSubstr("tools.0.contact.merge_angle"));
  EXPECT_THAT(error_of(tools::with_tools(head + "contact: {curvature: round}}\n")),
              HasSubstr("tools.0.contact.curvature"));
  EXPECT_THAT(error_of(tools::with_tools(head + "contact: {merge: 0.1}}\n")), HasSubstr("merge"));
}

TEST(SceneTools, BadUrdfPath) {
  const std::string msg = error_of(tools::with_tools(tools::robot_tool("/no/such/excavator.urdf")));
  EXPECT_THAT(msg, HasSubstr("scene.yaml: tools.0.robot.urdf: cannot open '/no/such/excavator.urdf'"));
}

TEST(SceneTools, MissingBucketLink) {
  std::string text = tools::robot_tool();
  text.replace(text.find("      trajectory:"), 0, "      bucket_link: shovel\n");
  const std::string msg = error_of(tools::with_tools(text));
  EXPECT_THAT(msg, HasSubstr("tools.0.robot.urdf"));
  EXPECT_THAT(msg, HasSubstr("shovel"));
}

TEST(SceneTools, UnknownJoint) {
  const std::string msg =
      error_of(tools::with_tools(tools::robot_tool(tools::kUrdf, "[boom_joint, stik_joint, bucket_joint]")));
  EXPECT_THAT(msg, HasSubstr("scene.yaml: tools.0.robot.trajectory.joints.1: unknown joint 'stik_joint'"));
  EXPECT_THAT(msg, HasSubstr("stick_joint"));
}

TEST(SceneTools, RepeatedJoint) {
  const std::string msg =
      error_of(tools::with_tools(tools::robot_tool(tools::kUrdf, "[boom_joint, boom_joint, bucket_joint]")));
  EXPECT_THAT(msg, HasSubstr("tools.0.robot.trajectory.joints.1: joint 'boom_joint' is listed twice"));
}

TEST(SceneTools, NonIncreasingTimes) {
  const std::string points =
      "        points:\n"
      "          - {time_from_start: 0.0, positions: [0.1, -0.4, 0.2]}\n"
      "          - {time_from_start: 1.0, positions: [0.0, -0.2, 0.0]}\n"
      "          - {time_from_start: 1.0, positions: [0.0, 0.0, -0.2]}\n";
  const std::string msg = error_of(tools::with_tools(tools::robot_tool(tools::kUrdf, "[boom_joint, stick_joint, bucket_joint]", points)));
  EXPECT_THAT(msg, HasSubstr("tools.0.robot.trajectory.points.2.time_from_start: time_from_start 1 s must be greater"));
}

TEST(SceneTools, WrongNumberOfPositions) {
  const std::string points =
      "        points:\n"
      "          - {time_from_start: 0.0, positions: [0.1, -0.4]}\n";
  const std::string msg = error_of(tools::with_tools(tools::robot_tool(tools::kUrdf, "[boom_joint, stick_joint, bucket_joint]", points)));
  EXPECT_THAT(msg, HasSubstr("tools.0.robot.trajectory.points.0.positions: expected a list of 3 numbers"));
}

TEST(SceneTools, NanInWaypoint) {
  const std::string points =
      "        points:\n"
      "          - {time_from_start: 0.0, positions: [0.1, .nan, 0.2]}\n";
  const std::string msg = error_of(tools::with_tools(tools::robot_tool(tools::kUrdf, "[boom_joint, stick_joint, bucket_joint]", points)));
  EXPECT_THAT(msg, HasSubstr("tools.0.robot.trajectory.points.0.positions.1: expected a finite number"));
}

TEST(SceneTools, JointLimitViolation) {
  const std::string points =
      "        points:\n"
      "          - {time_from_start: 0.0, positions: [0.1, -0.4, 0.2]}\n"
      "          - {time_from_start: 1.0, positions: [2.0, -0.4, 0.2]}\n";
  const std::string msg = error_of(tools::with_tools(tools::robot_tool(tools::kUrdf, "[boom_joint, stick_joint, bucket_joint]", points)));
  EXPECT_THAT(msg, HasSubstr("tools.0.robot.trajectory"));
  EXPECT_THAT(msg, HasSubstr("boom_joint"));
}

TEST(SceneTools, AccelerationsNeedVelocities) {
  const std::string points =
      "        points:\n"
      "          - {time_from_start: 0.0, positions: [0.1, -0.4, 0.2], accelerations: [0, 0, 0]}\n";
  const std::string msg = error_of(tools::with_tools(tools::robot_tool(tools::kUrdf, "[boom_joint, stick_joint, bucket_joint]", points)));
  EXPECT_THAT(msg, HasSubstr("points.0.accelerations: accelerations need velocities"));
}

TEST(SceneTools, MissingPair) {
  SceneText t;
  t.materials += "  - {name: rubber}\n";
  std::string tool = tools::robot_tool();
  tool.replace(tool.find("material: steel"), 15, "material: rubber");
  t.extra = tool;
  EXPECT_THAT(error_of(t.str()),
              HasSubstr("interactions: missing interaction for material pair (sand, rubber) (particles meet tools)"));
}

TEST(SceneTools, UnknownMaterial) {
  std::string tool = tools::robot_tool();
  tool.replace(tool.find("material: steel"), 15, "material: stel");
  EXPECT_THAT(error_of(tools::with_tools(tool)), HasSubstr("tools.0.material: unknown material 'stel'"));
}

TEST(SceneTools, ExactlyOneSource) {
  const std::string msg = error_of(tools::with_tools("tools:\n  - {name: b, material: steel}\n"));
  EXPECT_THAT(msg, HasSubstr("tools.0: exactly one of 'robot', 'mesh' is required"));
}

TEST(SceneTools, SpheroRadiusPositive) {
  const std::string msg = error_of(tools::with_tools(
      "tools:\n  - {name: b, material: steel, sphero_radius: 0, mesh: {file: " + tools::kStl + "}}\n"));
  EXPECT_THAT(msg, HasSubstr("tools.0.sphero_radius: value 0 is out of range (0, inf)"));
}

TEST(SceneTools, MissingMeshFile) {
  const std::string msg =
      error_of(tools::with_tools("tools:\n  - {name: b, material: steel, mesh: {file: /no/such.stl}}\n"));
  EXPECT_THAT(msg, HasSubstr("tools.0.mesh.file: cannot open '/no/such.stl'"));
}

TEST(SceneTools, UnknownKey) {
  const std::string msg = error_of(tools::with_tools(
      "tools:\n  - {name: b, material: steel, mesh: {file: " + tools::kStl + ", motoin: {}}}\n"));
  EXPECT_THAT(msg, HasSubstr("tools.0.mesh.motoin: unknown key"));
}

TEST(SceneTools, DuplicateName) {
  const std::string one = "  - {name: b, material: steel, mesh: {file: " + tools::kStl + "}}\n";
  EXPECT_THAT(error_of(tools::with_tools("tools:\n" + one + one)),
              HasSubstr("tools.1.name: duplicate tool name 'b'"));
}

TEST(SceneTools, ArcSweepNonZero) {
  const std::string msg = error_of(
      tools::with_tools("tools:\n  - name: b\n    material: steel\n    robot:\n      urdf: " + tools::kUrdf +
                        "\n      arc: {centre: [6.0, 2.7], start_angle: -1.0, sweep: 0}\n"));
  EXPECT_THAT(msg, HasSubstr("tools.0.robot.arc.sweep: sweep must not be 0"));
}

TEST(SceneTools, ArcParses) {
  const SceneConfig s = parse_scene_text(
      tools::with_tools("tools:\n  - name: b\n    material: steel\n    robot:\n      urdf: " + tools::kUrdf +
                        "\n      arc: {centre: [6.0, 2.7], radius: 3.2, start_angle: -1.0, sweep: -1.14,"
                        " tip_speed: 0.41, pitch_offset: -0.35}\n"),
      "scene.yaml");
  const auto& r = std::get<RobotToolConfig>(s.tools[0].source);
  ASSERT_TRUE(r.arc.has_value());
  EXPECT_DOUBLE_EQ(r.arc->centre_z, 2.7);
  EXPECT_DOUBLE_EQ(r.arc->sweep, -1.14);
  EXPECT_TRUE(r.arc->pitch_follows_arc);
  EXPECT_EQ(r.tip_link, "");  // the URDF's bucket_tip
}

TEST(SceneTools, TipLinkParsesAndAnUnknownOneIsNamed) {
  const std::string teeth = tools::kUrdf.substr(0, tools::kUrdf.rfind('/')) + "/excavator_teeth.urdf";
  const auto scene_with = [&](const std::string& tip) {
    return tools::with_tools("tools:\n  - name: b\n    material: steel\n    robot:\n      urdf: " + teeth +
                             "\n      tip_link: " + tip +
                             "\n      arc: {centre: [6.0, 2.7], start_angle: -1.0, sweep: -1.14}\n");
  };
  const SceneConfig s = parse_scene_text(scene_with("teeth_tip"), "scene.yaml");
  EXPECT_EQ(std::get<RobotToolConfig>(s.tools[0].source).tip_link, "teeth_tip");
  EXPECT_THAT(error_of(scene_with("tooth")), HasSubstr("has no link 'tooth' (tip link)"));
}

}  // namespace
}  // namespace soil_dem::scene
