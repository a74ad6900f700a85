// Model reduction (scene/model_reduction.h): the presets fill the knobs the scene leaves open and
// explicit keys win; softening and coarse graining change exactly the stiffnesses, diameters and
// counts their scale laws name; what has no scale law is refused naming the key; and the
// engine's critical step follows (softening s: dt x sqrt(s) for the linear law).
#include "soil_dem/scene/model_reduction.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "soil_dem/core/types.h"
#include "soil_dem/generate/particle_generation.h"
#include "soil_dem/scene/scene_config.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem::scene {
namespace {

using ::testing::HasSubstr;

struct Text {
  std::string interactions =
      "interactions:\n"
      "  - {materials: [sand, sand], normal: linear, normal_stiffness: 4.0e4, tangential_stiffness: 1.0e4,"
      " restitution: 0.4, friction: 0.5}\n"
      "  - {materials: [sand, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5}\n";
  std::string particles =
      "particles:\n"
      "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.2]}},\n"
      "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 1000}\n";
  std::string simulation = "simulation: {duration: 0.1, threads: 1}\n";
  std::string str() const {
    return "name: reduction\n"
           "materials:\n"
           "  - {name: sand, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
           "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n" +
           interactions + "domain: {min: [-0.01, -0.01, -0.01], max: [0.11, 0.11, 0.3]}\n" + particles +
           "walls:\n"
           "  - {name: bin, material: steel, box: {min: [0, 0, 0], max: [0.1, 0.1, 0.3],"
           " faces: [xmin, xmax, ymin, ymax, zmin]}}\n" +
           simulation + "deposition: {kinetic_energy_per_particle: 1.0e-7}\n";
  }
};

SceneConfig parse(const Text& t, const std::vector<std::string>& set = {}) {
  return parse_scene_text(t.str(), "reduction.yaml", set);
}

std::string error_of(const Text& t, const std::vector<std::string>& set = {}) {
  try {
    parse(t, set);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

const RandomParticles& random_source(const SceneConfig& c) { return std::get<RandomParticles>(c.particles.at(0)); }

TEST(ModelReduction, PresetsFillTheKnobsTheSceneLeavesOpen) {
  const Text t;
  const SceneConfig plain = parse(t);
  EXPECT_EQ(plain.simulation.preset, Preset::none);
  EXPECT_DOUBLE_EQ(*plain.simulation.time_step.fraction_of_critical, 0.2);
  EXPECT_DOUBLE_EQ(plain.simulation.softening, 1);
  EXPECT_DOUBLE_EQ(plain.simulation.coarse_graining, 1);
  for (const Preset p : {Preset::accurate, Preset::balanced, Preset::interactive}) {
    const SceneConfig c = parse(t, {std::string("simulation.preset=") + preset_name(p)});
    const PresetKnobs& k = preset_knobs(p);
    EXPECT_EQ(c.simulation.preset, p);
    EXPECT_DOUBLE_EQ(*c.simulation.time_step.fraction_of_critical, k.fraction_of_critical) << preset_name(p);
    EXPECT_DOUBLE_EQ(c.simulation.softening, k.softening) << preset_name(p);
    EXPECT_DOUBLE_EQ(c.simulation.coarse_graining, k.coarse_graining) << preset_name(p);
    EXPECT_DOUBLE_EQ(c.simulation.skin_fraction, k.skin_fraction) << preset_name(p);
    EXPECT_STRNE(k.measured, "") << preset_name(p);
  }
  // The presets trade in one direction: each step cheaper than the one before.
  const PresetKnobs &a = preset_knobs(Preset::accurate), &b = preset_knobs(Preset::balanced),
                    &i = preset_knobs(Preset::interactive);
  EXPECT_LE(a.fraction_of_critical, b.fraction_of_critical);
  EXPECT_LE(b.fraction_of_critical, i.fraction_of_critical);
  EXPECT_LE(a.softening, b.softening);
  EXPECT_LE(b.softening, i.softening);
  EXPECT_LE(a.coarse_graining, b.coarse_graining);
  EXPECT_LE(b.coarse_graining, i.coarse_graining);
}

TEST(ModelReduction, ExplicitKeysWinOverThePreset) {
  const Text t;
  const SceneConfig c = parse(t, {"simulation.preset=interactive", "simulation.time_step.fraction_of_critical=0.3",
                                  "simulation.softening=2", "simulation.coarse_graining=1"});
  EXPECT_DOUBLE_EQ(*c.simulation.time_step.fraction_of_critical, 0.3);
  EXPECT_DOUBLE_EQ(c.simulation.softening, 2);
  EXPECT_DOUBLE_EQ(c.simulation.coarse_graining, 1);
  EXPECT_EQ(random_source(c).count, 1000);
  const SceneConfig dt = parse(t, {"simulation.preset=interactive", "simulation.time_step.dt=1e-6"});
  EXPECT_DOUBLE_EQ(*dt.simulation.time_step.dt, 1e-6);
  EXPECT_FALSE(dt.simulation.time_step.fraction_of_critical);
}

TEST(ModelReduction, SofteningDividesEveryContactStiffness) {
  Text t;
  const SceneConfig base = parse(t);
  const SceneConfig soft = parse(t, {"simulation.softening=10"});
  for (std::size_t k = 0; k < base.interactions.size(); ++k) {
    EXPECT_DOUBLE_EQ(soft.interactions[k].normal_stiffness, base.interactions[k].normal_stiffness / 10);
    EXPECT_DOUBLE_EQ(soft.interactions[k].tangential_stiffness, base.interactions[k].tangential_stiffness / 10);
  }
  for (std::size_t m = 0; m < base.materials.size(); ++m)
    EXPECT_DOUBLE_EQ(soft.materials[m].youngs_modulus, base.materials[m].youngs_modulus / 10);
  // The grains are untouched.
  EXPECT_EQ(random_source(soft).count, 1000);
  EXPECT_DOUBLE_EQ(std::get<UniformGrading>(random_source(soft).grading).max_diameter, 0.006);
  // Luding's three stiffnesses together (the same loads then give the same forces).
  t.interactions =
      "interactions:\n"
      "  - {materials: [sand, sand], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5,"
      " cohesion: {model: luding, unloading_stiffness: 8.0e4, cohesive_stiffness: 1.0e4,"
      " plastic_overlap_fraction: 0.5}}\n"
      "  - {materials: [sand, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5}\n";
  const SceneConfig luding = parse(t, {"simulation.softening=4"});
  EXPECT_DOUBLE_EQ(luding.interactions[0].normal_stiffness, 1e4);
  EXPECT_DOUBLE_EQ(luding.interactions[0].cohesion.unloading_stiffness, 2e4);
  EXPECT_DOUBLE_EQ(luding.interactions[0].cohesion.cohesive_stiffness, 2.5e3);
  EXPECT_DOUBLE_EQ(luding.interactions[0].cohesion.plastic_overlap_fraction, 0.5);
}

TEST(ModelReduction, CoarseGrainingKeepsTheSolidVolumeAndTheStiffnessNumber) {
  Text t;
  const SceneConfig c = parse(t, {"simulation.coarse_graining=2"});
  const auto& g = std::get<UniformGrading>(random_source(c).grading);
  EXPECT_DOUBLE_EQ(g.min_diameter, 0.008);
  EXPECT_DOUBLE_EQ(g.max_diameter, 0.012);
  EXPECT_EQ(random_source(c).count, 125);  // 1000 / 2^3
  // k_n / (p d) held: k_n x 2 with d x 2.
  EXPECT_DOUBLE_EQ(c.interactions[0].normal_stiffness, 8e4);
  EXPECT_DOUBLE_EQ(c.interactions[0].tangential_stiffness, 2e4);
  EXPECT_DOUBLE_EQ(c.materials[0].youngs_modulus, 5e7);  // E-based laws are size-free
  EXPECT_DOUBLE_EQ(c.deposition.kinetic_energy_per_particle, 8e-7);
  // Both knobs: k_n x f / s.
  const SceneConfig both = parse(t, {"simulation.coarse_graining=2", "simulation.softening=10"});
  EXPECT_DOUBLE_EQ(both.interactions[0].normal_stiffness, 8e3);
  // A sieve grading scales point by point; a target solid fraction needs no count.
  t.particles =
      "particles:\n"
      "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.2]}},\n"
      "             grading: {sieve: [[0.004, 0], [0.005, 50], [0.006, 100]]}, solid_fraction: 0.2}\n";
  const SceneConfig sieve = parse(t, {"simulation.coarse_graining=1.5"});
  const auto& pts = std::get<SieveGrading>(random_source(sieve).grading).points;
  EXPECT_DOUBLE_EQ(pts.front().diameter, 0.006);
  EXPECT_DOUBLE_EQ(pts.back().diameter, 0.009);
  EXPECT_DOUBLE_EQ(*random_source(sieve).solid_fraction, 0.2);
}

TEST(ModelReduction, PlaneStrainCountsFallAsTheSquare) {
  Text t;
  t.particles =
      "particles:\n"
      "  - random: {material: sand, region: {box: {min: [0, -0.01, 0], max: [0.1, 0.01, 0.2]}},\n"
      "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 400}\n";
  t.simulation = "simulation: {duration: 0.1, threads: 1, plane_strain: true}\n";
  EXPECT_EQ(random_source(parse(t, {"simulation.coarse_graining=2"})).count, 100);
}

TEST(ModelReduction, WhatHasNoScaleLawIsRefusedNamingTheKey) {
  Text t;
  EXPECT_THAT(error_of(t, {"simulation.preset=fast"}), HasSubstr("reduction.yaml: simulation.preset"));
  EXPECT_THAT(error_of(t, {"simulation.softening=0.5"}),
              HasSubstr("reduction.yaml: simulation.softening: value 0.5 is out of range [1, 10000]"));
  EXPECT_THAT(error_of(t, {"simulation.coarse_graining=6"}),
              HasSubstr("reduction.yaml: simulation.coarse_graining: value 6 is out of range [1, 5]"));
  Text cohesive = t;
  cohesive.interactions =
      "interactions:\n"
      "  - {materials: [sand, sand], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5,"
      " cohesion: {model: capillary, max_force: 0.01, rupture_distance: 0.0005}}\n"
      "  - {materials: [sand, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5}\n";
  EXPECT_THAT(error_of(cohesive, {"simulation.coarse_graining=2"}),
              HasSubstr("reduction.yaml: interactions.0.cohesion: simulation.coarse_graining 2 has no scale law"));
  EXPECT_EQ(error_of(cohesive, {"simulation.softening=2"}), "(no error)");
  Text bonded = t;
  bonded.interactions =
      "interactions:\n"
      "  - {materials: [sand, sand], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5,"
      " bond: {gap: 0.0001, normal_stiffness: 1e9, shear_stiffness: 1e9, tensile_strength: 1e5,"
      " shear_strength: 1e5}}\n"
      "  - {materials: [sand, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.4, friction: 0.5}\n";
  EXPECT_THAT(error_of(bonded, {"simulation.softening=2"}), HasSubstr("reduction.yaml: interactions.0.bond:"));
  EXPECT_EQ(error_of(bonded), "(no error)");
  Text explicit_spheres = t;
  explicit_spheres.particles =
      "particles:\n"
      "  - explicit: {material: sand, spheres: [{position: [0.05, 0.05, 0.05], radius: 0.005}]}\n";
  EXPECT_THAT(error_of(explicit_spheres, {"simulation.coarse_graining=2"}),
              HasSubstr("reduction.yaml: particles.0: coarse graining (simulation.coarse_graining 2) applies to"
                        " generated grains"));
  Text lattice = t;
  lattice.particles =
      "particles:\n"
      "  - lattice: {material: sand, region: {min: [0.01, 0.01, 0.01], max: [0.09, 0.09, 0.09]},"
      " radius: 0.004, spacing: 0.01, counts: [8, 8, 8]}\n";
  EXPECT_THAT(error_of(lattice, {"simulation.coarse_graining=2"}), HasSubstr("particles.0.lattice.counts"));
}

// A grain budget (interactive's, or simulation.grain_budget) coarse-grains the generated bed to
// at most that many grains: about 5 budgets' worth by about cbrt(5), a scene within it not at
// all; an explicit coarse_graining wins; where the scene cannot be coarse-grained the preset's
// budget is dropped with a note while an explicit one is refused naming the key.
TEST(ModelReduction, AGrainBudgetCoarseGrainsTheBedToIt) {
  Text t;
  t.particles =
      "particles:\n"
      "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.2]}},\n"
      "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 20000}\n";
  const long budget = preset_knobs(Preset::interactive).grain_budget;
  ASSERT_GT(budget, 0);
  const SceneConfig c = parse(t, {"simulation.grain_budget=4000"});
  EXPECT_NEAR(c.simulation.coarse_graining, std::cbrt(5.0), 1e-3);
  EXPECT_LE(*random_source(c).count, 4000);
  EXPECT_GE(*random_source(c).count, 3990);
  EXPECT_NEAR(std::get<UniformGrading>(random_source(c).grading).max_diameter, 0.006 * c.simulation.coarse_graining,
              1e-12);
  const SceneConfig fits = parse(t, {"simulation.grain_budget=20000"});
  EXPECT_DOUBLE_EQ(fits.simulation.coarse_graining, 1);
  EXPECT_EQ(*random_source(fits).count, 20000);
  EXPECT_THAT(describe_model_reduction(fits), HasSubstr("the scene fits"));

  const SceneConfig preset = parse(t, {"simulation.preset=interactive"});
  EXPECT_NEAR(std::pow(preset.simulation.coarse_graining, 3), 20000.0 / static_cast<double>(budget), 0.01);
  EXPECT_LE(*random_source(preset).count, budget);
  EXPECT_THAT(describe_model_reduction(preset), HasSubstr("grain budget     " + std::to_string(budget)));
  const SceneConfig own = parse(t, {"simulation.preset=interactive", "simulation.coarse_graining=1"});
  EXPECT_DOUBLE_EQ(own.simulation.coarse_graining, 1);
  EXPECT_EQ(*random_source(own).count, 20000);
  EXPECT_THAT(error_of(t, {"simulation.coarse_graining=2", "simulation.grain_budget=10"}),
              HasSubstr("reduction.yaml: simulation"));

  Text lattice = t;
  lattice.particles =
      "particles:\n"
      "  - lattice: {material: sand, region: {min: [0.01, 0.01, 0.01], max: [0.09, 0.09, 0.09]},"
      " radius: 0.001, spacing: 0.0025, counts: [30, 30, 30]}\n";
  EXPECT_THAT(error_of(lattice, {"simulation.grain_budget=100"}),
              HasSubstr("reduction.yaml: simulation.grain_budget: a grain budget of 100 grains (coarse graining 5)"));
  const SceneConfig dropped = parse(lattice, {"simulation.preset=interactive"});
  EXPECT_DOUBLE_EQ(dropped.simulation.coarse_graining, 1);
  EXPECT_THAT(dropped.simulation.preset_note, HasSubstr("not applied: particles.0.lattice.counts"));
  EXPECT_THAT(describe_model_reduction(dropped), HasSubstr("not applied: particles.0.lattice.counts"));
}

// The count a budget divides is generate_particles' own: exact for counted sources and lattices,
// within a few per cent for a solid fraction.
TEST(ModelReduction, TheExpectedCountIsTheGeneratedOne) {
  Text t;
  t.particles =
      "particles:\n"
      "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.2]}},\n"
      "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, solid_fraction: 0.25}\n"
      "  - lattice: {material: sand, region: {min: [0.0, 0.0, 0.22], max: [0.1, 0.1, 0.28]}, radius: 0.004,"
      " spacing: 0.01}\n"
      "  - random: {material: sand, region: {box: {min: [0, 0, 0.3], max: [0.1, 0.1, 0.4]}},\n"
      "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 300}\n";
  const SceneConfig c = parse(t);
  ParticleState state;
  generate_particles(c, state);
  const double expected = expected_particle_count(c);
  EXPECT_NEAR(expected, static_cast<double>(state.size()), 0.03 * static_cast<double>(state.size()));
  EXPECT_GT(state.size(), 3000u);
}

// balanced and interactive put grains to sleep in digs (scenes with tools), with the sleeping
// defaults; an explicit sleep map wins; scenes without tools (a lab test, a settle) do not sleep.
TEST(ModelReduction, PresetsSleepInDigsOnly) {
  const std::string dig = std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/small_dig.yaml";
  const std::string triaxial = std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/triaxial_sand.yaml";
  EXPECT_FALSE(load_scene_file(dig).simulation.sleep.enabled);  // accurate
  for (const char* p : {"balanced", "interactive"}) {
    const SceneConfig c = load_scene_file(dig, {std::string("simulation.preset=") + p});
    EXPECT_TRUE(c.simulation.sleep.enabled) << p;
    EXPECT_TRUE(c.simulation.sleep_from_preset) << p;
    EXPECT_DOUBLE_EQ(c.simulation.sleep.speed, SleepConfig{}.speed) << p;
    EXPECT_DOUBLE_EQ(c.simulation.sleep.wake_speed, 4 * SleepConfig{}.speed) << p;  // read_sleep's default
    EXPECT_FALSE(load_scene_file(dig, {std::string("simulation.preset=") + p, "simulation.sleep.enabled=false"})
                     .simulation.sleep.enabled)
        << p;
    const SceneConfig lab = load_scene_file(triaxial, {std::string("simulation.preset=") + p});
    EXPECT_FALSE(lab.simulation.sleep.enabled) << p;
  }
  // interactive's grain budget applies to the small dig as to any generated bed.
  EXPECT_DOUBLE_EQ(load_scene_file(dig, {"simulation.preset=interactive"}).simulation.coarse_graining,
                   coarse_graining_for_budget(load_scene_file(dig), preset_knobs(Preset::interactive).grain_budget));
}

TEST(ModelReduction, SofteningLengthensTheCriticalStepAsItsSquareRoot) {
  const Text t;
  RunOptions opt;
  opt.threads = 1;
  const Simulation stiff(parse(t), opt);
  const Simulation soft(parse(t, {"simulation.softening=100"}), opt);
  // The linear law's critical step is sqrt(m / k): k / 100 gives ten times the step.
  EXPECT_NEAR(soft.time_step().critical / stiff.time_step().critical, 10.0, 1e-9);
  EXPECT_NEAR(soft.dt() / stiff.dt(), 10.0, 1e-9);
  const std::string described = describe_model_reduction(parse(t, {"simulation.preset=balanced"}));
  EXPECT_THAT(described, HasSubstr("preset           balanced"));
  EXPECT_THAT(described, HasSubstr("softening        contact stiffnesses divided by"));
  EXPECT_EQ(describe_model_reduction(parse(t)), "");
}

}  // namespace
}  // namespace soil_dem::scene
