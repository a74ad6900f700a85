// The calibration targets file: defaults, and the messages for bad values and unknown keys
// (file, key path, allowed range).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "soil_dem/calibration/targets.h"
#include "soil_dem/core/types.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

const std::string kParams = "parameters: [{name: mu, key: interactions.0.friction, min: 0.1, max: 0.8}]\n";
const std::string kTargets = "targets: [{property: phi_peak_deg, value: 33, tolerance: 0.3}]\n";

std::string targets_error(const std::string& text) {
  try {
    calibration::parse_targets_text(text, "t.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CalibrationTargets, Defaults) {
  const auto c = calibration::parse_targets_text("scene: s.yaml\ntest: biaxial\n" + kParams + kTargets, "t.yaml");
  ASSERT_EQ(c.tests.size(), 1u);
  EXPECT_EQ(c.tests[0].kind, "biaxial");
  EXPECT_EQ(c.tests[0].scene, "s.yaml");
  EXPECT_FALSE(c.test_list);
  ASSERT_EQ(c.parameters.size(), 1u);
  EXPECT_EQ(c.parameters[0].key, "interactions.0.friction");
  EXPECT_EQ(c.parameters[0].scale, calibration::ParameterScale::linear);
  EXPECT_FALSE(c.parameters[0].initial);
  ASSERT_EQ(c.targets.size(), 1u);
  EXPECT_EQ(c.targets[0].property, calibration::find_property("biaxial", "phi_peak_deg"));
  EXPECT_FALSE(c.targets[0].condition);
  EXPECT_EQ(c.optimiser.algorithm, "LN_BOBYQA");
  EXPECT_EQ(c.optimiser.max_evaluations, 20);
  EXPECT_TRUE(c.bracket);
  EXPECT_EQ(c.threads, 1);
}

TEST(CalibrationTargets, BadValuesNameTheirKey) {
  const std::string head = "scene: s.yaml\ntest: biaxial\n";
  EXPECT_THAT(targets_error(head + kParams + kTargets + "tolerance: 1\n"),
              HasSubstr("t.yaml: tolerance: unknown key (allowed: scene, test, set, threads, parameters, targets"));
  EXPECT_THAT(targets_error("scene: s.yaml\ntest: shear\n" + kParams + kTargets),
              HasSubstr("t.yaml: test: unknown value 'shear' (allowed: triaxial, biaxial"));
  EXPECT_THAT(targets_error(head + "parameters: [{name: mu, key: interactions.0.friction, min: 0.8, max: 0.1}]\n" + kTargets),
              HasSubstr("t.yaml: parameters.0.max: value 0.1 must be above min 0.8"));
  EXPECT_THAT(targets_error(head + "parameters: [{name: E, key: materials.0.youngs_modulus, min: 0, max: 1e8, scale: log}]\n" +
                            kTargets),
              HasSubstr("parameters.0.min: value 0 must be above 0 on a log scale"));
  EXPECT_THAT(targets_error(head + "parameters: [{name: mu, key: a.b, min: 0.1, max: 0.8, initial: 0.9}]\n" + kTargets),
              HasSubstr("parameters.0.initial: value 0.9 is out of range [0.1, 0.8]"));
  EXPECT_THAT(targets_error(head + kParams + "targets: [{property: phi_peak, value: 33, tolerance: 0.3}]\n"),
              HasSubstr("targets.0.property: unknown value 'phi_peak' (allowed: phi_peak_deg, phi_residual_deg, e50_Pa"));
  EXPECT_THAT(targets_error(head + kParams + "targets: [{property: phi_peak_deg, value: 95, tolerance: 0.3}]\n"),
              HasSubstr("targets.0.value: value 95 is out of range (0, 90]"));
  EXPECT_THAT(targets_error(head + kParams + "targets: [{property: e50_Pa, value: 1e7, tolerance: 0}]\n"),
              HasSubstr("targets.0.tolerance: value 0 is out of range (0, inf)"));
  EXPECT_THAT(targets_error(head + kParams + "targets: [{property: e50_Pa, value: 1e7, tolerance: 1e6, sigma3: 1}]\n"),
              HasSubstr("targets.0.sigma3: unknown key (allowed: property, value, tolerance, confining_pressure)"));
  EXPECT_THAT(targets_error(head + kParams + kTargets + "optimiser: {algorithm: GN_DIRECT}\n"),
              HasSubstr("optimiser.algorithm: unknown value 'GN_DIRECT' (allowed: LN_BOBYQA, LN_COBYLA"));
  EXPECT_THAT(targets_error(head + kParams + kTargets + "optimiser: {max_evaluations: 2}\n"),
              HasSubstr("optimiser.max_evaluations: value 2 leaves no evaluation after the bracket's 2 runs"));
  EXPECT_THAT(targets_error(head + kTargets), HasSubstr("t.yaml: parameters: missing required key"));
  EXPECT_THAT(targets_error(head + kParams + kTargets + "set: [labtest.max_axial_strain]\n"),
              HasSubstr("set.0: expected key.path=value, got 'labtest.max_axial_strain'"));
}

// Several tests of several kinds in one file: each target names its test; the keys a target
// takes follow its property (a torsional target names its strain amplitude).
const std::string kTests =
    "tests:\n"
    "  - {name: tx, kind: triaxial, scene: tx.yaml, set: [labtest.max_axial_strain=0.05]}\n"
    "  - {kind: torsional_shear, scene: tor.yaml}\n";

TEST(CalibrationTargets, TestsOfSeveralKinds) {
  const auto c = calibration::parse_targets_text(
      kTests + kParams +
          "targets:\n"
          "  - {test: tx, property: phi_peak_deg, value: 33, tolerance: 0.5, confining_pressure: 1e5}\n"
          "  - {test: torsional_shear, property: damping_ratio, value: 0.1, tolerance: 0.01, shear_strain_amplitude: 3e-3}\n",
      "t.yaml");
  EXPECT_TRUE(c.test_list);
  ASSERT_EQ(c.tests.size(), 2u);
  EXPECT_EQ(c.tests[0].name, "tx");
  EXPECT_EQ(c.tests[0].sets, std::vector<std::string>{"labtest.max_axial_strain=0.05"});
  EXPECT_EQ(c.tests[1].name, "torsional_shear");  // the kind, when unnamed
  ASSERT_EQ(c.targets.size(), 2u);
  EXPECT_EQ(c.targets[0].test, 0u);
  EXPECT_EQ(c.targets[1].test, 1u);
  EXPECT_EQ(c.targets[1].property, calibration::find_property("torsional_shear", "damping_ratio"));
  EXPECT_EQ(*c.targets[1].condition, 3e-3);
  EXPECT_EQ(calibration::target_text(c, c.targets[1]), "torsional_shear damping_ratio 0.1 +- 0.01 at shear_strain_amplitude 0.003");
  EXPECT_EQ(calibration::target_text(c, c.targets[0]), "tx phi_peak_deg 33 +- 0.5 at 100 kPa");
}

TEST(CalibrationTargets, MixedTestsBadKeysNameTheirPath) {
  const std::string tx = "  - {test: tx, property: phi_peak_deg, value: 33, tolerance: 0.5}\n";
  auto with = [&](const std::string& second) { return kTests + kParams + "targets:\n" + tx + second; };
  EXPECT_THAT(targets_error(with("  - {property: damping_ratio, value: 0.1, tolerance: 0.01, shear_strain_amplitude: 1e-3}\n")),
              HasSubstr("t.yaml: targets.1.test: missing required key (the file has 2 tests)"));
  EXPECT_THAT(targets_error(with("  - {test: tor, property: damping_ratio, value: 0.1, tolerance: 0.01}\n")),
              HasSubstr("targets.1.test: unknown value 'tor' (allowed: the tests' names tx, torsional_shear)"));
  EXPECT_THAT(targets_error(with("  - {test: torsional_shear, property: phi_peak_deg, value: 30, tolerance: 1}\n")),
              HasSubstr("targets.1.property: unknown value 'phi_peak_deg' (allowed: shear_modulus_Pa, damping_ratio;"
                        " the properties of kind torsional_shear)"));
  EXPECT_THAT(targets_error(with("  - {test: torsional_shear, property: damping_ratio, value: 0.1, tolerance: 0.01}\n")),
              HasSubstr("targets.1.shear_strain_amplitude: missing required key"));
  EXPECT_THAT(targets_error(with("  - {test: torsional_shear, property: damping_ratio, value: 0.1, tolerance: 0.01,"
                                 " confining_pressure: 1e5}\n")),
              HasSubstr("targets.1.confining_pressure: unknown key (allowed: test, property, value, tolerance,"
                        " shear_strain_amplitude)"));
  EXPECT_THAT(targets_error(with("  - {test: torsional_shear, property: damping_ratio, value: 1.5, tolerance: 0.01,"
                                 " shear_strain_amplitude: 1e-3}\n")),
              HasSubstr("targets.1.value: value 1.5 is out of range (0, 1]"));
  EXPECT_THAT(targets_error(kTests + kParams + "targets:\n" + tx),
              HasSubstr("t.yaml: tests.1: no target names the test 'torsional_shear'"));
  EXPECT_THAT(targets_error("scene: s.yaml\n" + with("")), HasSubstr("t.yaml: scene: not with tests"));
  EXPECT_THAT(targets_error("tests: [{kind: repose, scene: a.yaml}, {kind: repose, scene: b.yaml}]\n" + kParams +
                            "targets: [{test: repose, property: repose_angle_deg, value: 30, tolerance: 1}]\n"),
              HasSubstr("tests.1.name: 'repose' is also the name of tests.0 (give each a name)"));
  EXPECT_THAT(targets_error("tests: [{kind: shear, scene: a.yaml}]\n" + kParams + kTargets),
              HasSubstr("tests.0.kind: unknown value 'shear' (allowed: triaxial, biaxial, direct_shear, oedometer,"
                        " torsional_shear, repose)"));
  EXPECT_THAT(targets_error("tests: [{kind: repose, scene: a.yaml, seed: 3}]\n" + kParams + kTargets),
              HasSubstr("tests.0.seed: unknown key (allowed: name, kind, scene, set)"));
  // With a single test its targets need not name it.
  const auto c = calibration::parse_targets_text(
      "tests: [{kind: repose, scene: a.yaml}]\n" + kParams + "targets: [{property: repose_angle_deg, value: 30, tolerance: 1}]\n",
      "t.yaml");
  EXPECT_EQ(c.targets[0].property, calibration::find_property("repose", "repose_angle_deg"));
}

}  // namespace
}  // namespace soil_dem
