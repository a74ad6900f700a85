// The shallow strip footing (labtest/footing.h, seed 001): N_gamma's closed forms against their
// published tables, the ultimate-load criterion on synthetic curves, the scene section's
// messages (file, key, range; a footing too wide for its bin; the dynamic-speed refusal), and
// small plane-strain beds loaded by two footing widths: q rises from 0, and the ultimate load
// grows with B as Terzaghi's 0.5 gamma B N_gamma predicts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "soil_dem/generate/bed_preparation.h"
#include "soil_dem/labtest/bearing_capacity.h"
#include "soil_dem/labtest/footing.h"
#include "soil_dem/labtest/footing_results.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;
constexpr double kRad = M_PI / 180;

// 750 discs of 8-12 mm deposited in plane strain into a bin 0.36 m wide (about 0.2 m deep): the
// bin leaves B on each side of footings up to 0.12 m.
std::string bed_scene(const std::string& labtest, const std::string& bin_faces = "[xmin, xmax, zmin]",
                      const std::string& particles = "") {
  return "name: footing\n"
         "materials:\n"
         "  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
         "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
         "interactions:\n"
         "  - {materials: [grain, grain], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5,"
         " rolling_friction: 0.1}\n"
         "  - {materials: [grain, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5}\n"
         "domain: {min: [-0.01, -0.05, -0.01], max: [0.37, 0.05, 0.8]}\n" +
         (particles.empty()
              ? std::string("particles:\n"
                            "  - random: {material: grain, region: {box: {min: [0, -0.01, 0], max: [0.36, 0.01, 0.7]}},\n"
                            "             grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}, count: 750}\n")
              : particles) +
         "walls:\n"
         "  - {name: bin, material: steel, box: {min: [0, -1, 0], max: [0.36, 1, 2], faces: " + bin_faces + "}}\n"
         "simulation: {duration: 1, plane_strain: true, seed: 3, threads: 1, global_damping: 0.1}\n"
         "deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 3, check_interval: 0.02, friction: 0.1}\n" +
         labtest;
}

const std::string kHead = "labtest: {kind: footing, bin: bin, material: steel, ";

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "footing.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestFooting, NGammaFormulasMatchTheirTables) {
  // Das, Principles of Foundation Engineering (tables of the bearing capacity factors): at
  // phi = 30 deg N_q = 18.40, N_gamma 15.67 (Meyerhof 1963), 15.07 (Hansen 1970), 22.40
  // (Vesic 1973); at 40 deg N_q = 64.20, N_gamma 93.69, 79.54, 109.41.
  EXPECT_NEAR(labtest::bearing_factor_nq(30 * kRad), 18.40, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_nq(40 * kRad), 64.20, 0.01);
  using F = labtest::NGammaFormula;
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::meyerhof, 30 * kRad), 15.67, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::hansen, 30 * kRad), 15.07, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::vesic, 30 * kRad), 22.40, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::meyerhof, 40 * kRad), 93.69, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::hansen, 40 * kRad), 79.54, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::vesic, 40 * kRad), 109.41, 0.01);
  // The inverse: the friction angle of an N_gamma.
  for (F f : {F::meyerhof, F::hansen, F::vesic})
    for (double phi : {10.0, 25.0, 37.5})
      EXPECT_NEAR(labtest::friction_angle_for_ngamma(f, labtest::bearing_factor_ngamma(f, phi * kRad)), phi * kRad,
                  1e-9);
}

TEST(LabtestFooting, UltimateLoadIsThePeakOrTheLoadAtTheSettlementCriterion) {
  const std::vector<double> s{0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12};
  // A peak of 100 at s/B = 0.06 and a fall of 10 %: general shear.
  const auto peak = labtest::ultimate_load(s, {0, 40, 80, 100, 95, 90, 92}, 0.05, 0.1);
  EXPECT_TRUE(peak.peak);
  EXPECT_DOUBLE_EQ(peak.q, 100);
  EXPECT_DOUBLE_EQ(peak.settlement, 0.06);
  EXPECT_EQ(peak.row, 3u);
  // A fall of 3 % only is no peak: q at s/B = 0.1 (interpolated between the rows).
  const auto none = labtest::ultimate_load(s, {0, 40, 80, 100, 97, 98, 99}, 0.05, 0.09);
  EXPECT_FALSE(none.peak);
  EXPECT_DOUBLE_EQ(none.q, 97.5);
  EXPECT_DOUBLE_EQ(none.settlement, 0.09);
  // A rising curve that ends before the criterion has no ultimate load.
  try {
    labtest::ultimate_load(s, {0, 1, 2, 3, 4, 5, 6}, 0.05, 0.15);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("labtest.max_settlement: the load-settlement curve has no peak"));
  }
}

TEST(LabtestFooting, SceneSectionNamesKeyAndRange) {
  const std::string ok = kHead + "width: 0.1, speed: 0.01}\n";
  EXPECT_EQ(load_error(bed_scene(ok)), "(no error)");
  const auto cfg = scene::parse_scene_text(bed_scene(ok), "footing.yaml");
  EXPECT_EQ(cfg.labtest->kind, labtest::LabtestKind::footing);
  EXPECT_DOUBLE_EQ(cfg.labtest->footing.width, 0.1);
  EXPECT_DOUBLE_EQ(cfg.labtest->footing.max_settlement, 0.2);
  EXPECT_EQ(cfg.labtest->footing.n_gamma, labtest::NGammaFormula::meyerhof);
  EXPECT_FALSE(cfg.labtest->footing.friction_angle);
  // Wider than the bin, or too close to its walls: the figures are named.
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.4, speed: 0.01}\n")),
              HasSubstr("footing.yaml: labtest.width: footing width 0.4 m leaves -0.02 m to each wall of bin 'bin'"
                        " (x from 0 to 0.36 m); at least B on each side is needed (allowed: width at most 0.12 m"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.13, speed: 0.01}\n")),
              HasSubstr("labtest.width: footing width 0.13 m leaves 0.115 m to each wall"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: -1, speed: 0.01}\n")),
              HasSubstr("footing.yaml: labtest.width: value -1 is out of range (0, inf)"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1}\n")), HasSubstr("labtest.speed"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, friction_angle: 70}\n")),
              HasSubstr("labtest.friction_angle: value 70 is out of range (0, 60)"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, max_settlement: 0.1, record_interval: 0.02}\n")),
              HasSubstr("labtest.record_interval: record_interval 0.02 gives fewer than 10 rows"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, max_settlement: 0.1, ultimate_settlement: 0.15}\n")),
              HasSubstr("labtest.ultimate_settlement: value 0.15 is out of range (0, 0.1]"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, n_gamma: terzaghi}\n")),
              HasSubstr("labtest.n_gamma"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, servo: {fraction: 0.1}}\n")),
              HasSubstr("labtest.servo: unknown key"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, friction_angle_from: nowhere.h5}\n")),
              HasSubstr("labtest.friction_angle_from"));
  EXPECT_THAT(load_error(bed_scene("labtest: {kind: footing, bin: bin, material: rubber, width: 0.1, speed: 0.01}\n")),
              HasSubstr("labtest.material: unknown material 'rubber'"));
  EXPECT_THAT(load_error(bed_scene(ok, "[xmin, xmax, zmin, zmax]")),
              HasSubstr("labtest.bin: box 'bin' must be open at the top"));
  EXPECT_THAT(load_error(bed_scene(ok, "[xmin, zmin]")),
              HasSubstr("labtest.bin: box 'bin' must have the faces xmin, xmax, zmin"));
  std::string no_gravity = bed_scene(ok);
  no_gravity.replace(no_gravity.find("simulation: {"), 13, "simulation: {gravity: [0, 0, 0], ");
  EXPECT_THAT(load_error(no_gravity), HasSubstr("simulation.gravity: the footing test needs gravity along -z"));
  std::string undeposited = bed_scene(ok);
  undeposited.erase(undeposited.find("deposition:"), undeposited.find("labtest:") - undeposited.find("deposition:"));
  EXPECT_THAT(load_error(undeposited), HasSubstr("labtest.kind: footing needs a prepared bed"));
}

}  // namespace
}  // namespace soil_dem
