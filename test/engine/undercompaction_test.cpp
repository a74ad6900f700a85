// Undercompaction in layers (the sample generation of "Shallow foundation" n.d.;
// docs/references.md): a graded plane-strain sample reaches the target porosity, its layers end
// equally dense, and bad settings are named by their key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/sample_preparation.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

// "Shallow foundation" n.d., Table 2 settings (damping 0, piston 5 m/s) on a small sample: 400
// disks of 4-6 mm in a 60 mm wide box, generated loose (area fraction about 0.33) over 0.4 m.
std::string layered_box(const std::string& preparation, const std::string& extra = "") {
  return "name: layers\n"
         "materials: [{name: grain, density: 2700, youngs_modulus: 8e7, poisson_ratio: 0.3},\n"
         "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
         "interactions:\n"
         "  - {materials: [grain, grain], normal: hertz, restitution: 0.3, friction: 0.5}\n"
         "  - {materials: [grain, steel], normal: hertz, restitution: 0.3, friction: 0.5}\n"
         "domain: {min: [-0.01, -0.05, -0.01], max: [0.07, 0.05, 0.5]}\n"
         "particles:\n"
         "  - random: {material: grain, region: {box: {min: [0, -0.01, 0], max: [0.06, 0.01, 0.4]}},\n"
         "             grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}, count: 400}\n"
         "walls:\n"
         "  - {name: box, material: steel, box: {min: [0, -1, 0], max: [0.06, 1, 0.45],"
         " faces: [xmin, xmax, zmin, zmax]}}\n" +
         extra +
         "simulation: {duration: 0.01, threads: 1, plane_strain: true, seed: 3, global_damping: 0}\n"
         "deposition: {kinetic_energy_per_particle: 1e-8, max_time: 1, check_interval: 0.01}\n"
         "preparation:\n" +
         preparation;
}

std::string undercompaction(const std::string& keys) { return "  undercompaction: {" + keys + "}\n"; }

TEST(Undercompaction, GradedSampleReachesTheTargetPorosityInUniformLayers) {
  const double target = 0.18;
  const auto cfg = scene::parse_scene_text(
      layered_box(undercompaction("target_porosity: 0.18, layers: 4, piston_speed: 5")), "layers.yaml");
  Simulation sim(cfg);
  const UndercompactionReport rep = prepare_undercompaction(sim, *cfg.preparation.undercompaction, cfg.deposition);
  RecordProperty("final_porosity", std::to_string(rep.final_porosity));
  RecordProperty("layer_spread", std::to_string(rep.layer_spread));
  ASSERT_EQ(rep.layers.size(), 4u);
  long count = 0;
  for (std::size_t k = 0; k < rep.layers.size(); ++k) {
    const UndercompactionLayer& L = rep.layers[k];
    count += L.particles;
    RecordProperty("layer" + std::to_string(k + 1), std::to_string(L.placed_porosity) + " " +
                                                       std::to_string(L.final_porosity));
    // Every layer began looser than its stroke and the piston came down to it.
    EXPECT_GT(L.loose_top, L.target_top);
    EXPECT_GT(L.compression_time, 0);
    EXPECT_GT(L.decompression_time, 0);
  }
  EXPECT_EQ(count, 400);
  // The stroke heights hold the target porosity: floor + (all solid area) / ((1 - n) width).
  double solid = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) solid += M_PI * std::pow(sim.particles().radius[i], 2);
  EXPECT_NEAR(rep.layers.back().target_top, solid / ((1 - target) * 0.06), 1e-12);
  // The porosity in the default measurement box (two largest diameters inside the grains'
  // extent); seeds 1-8 of this scene gave 0.177-0.188 (docs/particle-models.md).
  EXPECT_NEAR(rep.final_porosity, target, 0.01);
  // Lower layers are not compacted further by the layers above: the layers' bands (about 50
  // grains each) differ by at most 0.032 over seeds 1-8 (median 0.014), the band-to-band scatter.
  EXPECT_LT(rep.layer_spread, 0.04);
  for (const UndercompactionLayer& L : rep.layers) EXPECT_NEAR(L.final_porosity, target, 0.025);
  // Settled, with the piston back at the top of the box and no longer driven.
  EXPECT_LT(sim.energies().kinetic() / sim.particles().size(), 1e-8);
  EXPECT_DOUBLE_EQ(sim.walls()[3].point.z(), 0.45);
  EXPECT_EQ(sim.walls()[3].velocity.z(), 0.0);
}

void expect_error(const std::string& text, const std::string& needle) {
  try {
    scene::parse_scene_text(text, "layers.yaml");
    FAIL() << "expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Undercompaction, BadSettingsAreNamedByTheirKey) {
  expect_error(layered_box(undercompaction("target_porosity: 0.2, layers: 0")),
               "layers.yaml: preparation.undercompaction.layers: value 0 is out of range [1, 1e+06]");
  expect_error(layered_box(undercompaction("target_porosity: 0.2, layers: 3, piston_speed: 0")),
               "preparation.undercompaction.piston_speed: value 0 is out of range (0, inf)");
  expect_error(layered_box(undercompaction("target_porosity: 0.2, layers: 3, decompression_speed: -1")),
               "preparation.undercompaction.decompression_speed: value -1 is out of range (0, inf)");
  // Plane strain holds [0.14, 0.25] (generate/sample_preparation.h, reachable_porosity).
  expect_error(layered_box(undercompaction("target_porosity: 0.1, layers: 3")),
               "preparation.undercompaction.target_porosity: value 0.1 cannot be reached: it is below");
  expect_error(layered_box(undercompaction("target_porosity: 0.3, layers: 3")),
               "preparation.undercompaction.target_porosity: value 0.3 cannot be reached: it is above");
  expect_error(layered_box(undercompaction("layers: 3")), "preparation.undercompaction.target_porosity: missing");
  expect_error(layered_box(undercompaction("target_porosity: 0.2, layers: 3, speed: 1")),
               "preparation.undercompaction.speed: unknown key");
  expect_error(layered_box(undercompaction("target_porosity: 0.2, layers: 3") +
                           "  radius_expansion: {target_porosity: 0.2}\n"),
               "preparation: exactly one of 'radius_expansion', 'undercompaction' is required");
  expect_error(layered_box("  {}\n"), "preparation: exactly one of");
}

TEST(Undercompaction, PistonAndLayersAreCheckedWhenPreparing) {
  auto error_of = [](const std::string& text) {
    const auto cfg = scene::parse_scene_text(text, "layers.yaml");
    Simulation sim(cfg);
    try {
      prepare_undercompaction(sim, *cfg.preparation.undercompaction, cfg.deposition);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(layered_box(undercompaction("target_porosity: 0.2, layers: 2, piston: lid")))
                .find("preparation.undercompaction.piston: no plane wall named 'lid'"),
            std::string::npos);
  // A second downward plane makes the default piston ambiguous.
  EXPECT_NE(error_of(layered_box(undercompaction("target_porosity: 0.2, layers: 2"),
                                 "  - {name: lid, material: steel, plane: {point: [0, 0, 0.48], normal: [0, 0, -1]}}\n"))
                .find("preparation.undercompaction.piston: 2 plane walls face down"),
            std::string::npos);
  EXPECT_NE(error_of(layered_box(undercompaction("target_porosity: 0.2, layers: 401")))
                .find("preparation.undercompaction.layers: 401 layers for 400 particles leave layer"),
            std::string::npos);
}

}  // namespace
}  // namespace soil_dem

namespace soil_dem {
namespace {

// A target looser than the disks deposit under gravity (about 0.18 here) is not held: the run
// stops with an error naming the key, the porosity reached and why, instead of a bed that
// silently misses its target.
TEST(Undercompaction, MissedTargetIsAnErrorNamingThePorosityReached) {
  const auto cfg = scene::parse_scene_text(
      layered_box(undercompaction("target_porosity: 0.24, layers: 2, piston_speed: 5")), "layers.yaml");
  Simulation sim(cfg);
  try {
    prepare_undercompaction(sim, *cfg.preparation.undercompaction, cfg.deposition);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("layers.yaml: preparation.undercompaction.target_porosity: the prepared sample holds "
                        "porosity 0.1"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("from the target 0.2400 (tolerance 0.0100)"), std::string::npos) << what;
    EXPECT_NE(what.find("packed denser than their strokes"), std::string::npos) << what;
  }
  EXPECT_THROW(scene::parse_scene_text(
                   layered_box(undercompaction("target_porosity: 0.2, layers: 2, tolerance: 0")), "layers.yaml"),
               Error);
}

}  // namespace
}  // namespace soil_dem
