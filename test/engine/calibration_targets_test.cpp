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
  EXPECT_EQ(c.test, "biaxial");
  ASSERT_EQ(c.parameters.size(), 1u);
  EXPECT_EQ(c.parameters[0].key, "interactions.0.friction");
  EXPECT_EQ(c.parameters[0].scale, calibration::ParameterScale::linear);
  EXPECT_FALSE(c.parameters[0].initial);
  ASSERT_EQ(c.targets.size(), 1u);
  EXPECT_EQ(c.targets[0].property, calibration::Property::phi_peak_deg);
  EXPECT_FALSE(c.targets[0].confining_pressure);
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
              HasSubstr("t.yaml: test: unknown value 'shear' (allowed: triaxial, biaxial)"));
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

}  // namespace
}  // namespace soil_dem
