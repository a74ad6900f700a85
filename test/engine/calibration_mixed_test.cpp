// Targets from several lab-test kinds in one calibration, on closed-form models (no
// simulation): a biaxial friction angle that grows with the micro friction and a torsional
// damping ratio that falls with it (seed 004; docs/lab-tests.md: D at 0.3 % 0.179, 0.086, 0.064
// for mu 0.2, 0.5, 1.0). Consistent targets recover mu; conflicting ones end at the
// tolerance-weighted least-squares compromise; a target out of reach is named with its test.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "soil_dem/calibration/optimiser.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;
namespace cal = calibration;

double phi_model(double mu) { return 10.0 + 45.0 * std::sqrt(mu) - 10.0 * mu; }
double damping_model(double mu) { return 0.04 + 0.03 / mu; }  // 0.19 at 0.2, 0.1 at 0.5, 0.07 at 1

cal::TargetsConfig mixed(double phi, double phi_tol, double d, double d_tol) {
  cal::TargetsConfig c;
  c.source = "t.yaml";
  c.test_list = true;
  c.tests.push_back({"bx", "biaxial", "b.yaml", {}});
  c.tests.push_back({"tor", "torsional_shear", "t.yaml", {}});
  c.parameters.push_back({"mu", "interactions.0.friction", 0.2, 1.0, cal::ParameterScale::linear, {}});
  c.targets.push_back({cal::find_property("biaxial", "phi_peak_deg"), phi, phi_tol, {}, 0});
  c.targets.push_back({cal::find_property("torsional_shear", "damping_ratio"), d, d_tol, 3e-3, 1});
  c.optimiser.max_evaluations = 25;
  c.optimiser.x_tolerance = 1e-5;
  return c;
}

cal::BatchEvaluator model(int* points) {
  return [points](const std::vector<std::vector<double>>& pts) {
    std::vector<cal::EvalResult> out;
    for (const auto& x : pts) {
      ++*points;
      out.push_back({true, "", {phi_model(x[0]), damping_model(x[0])}, 0});
    }
    return out;
  };
}

TEST(CalibrationMixed, ConsistentTargetsOfTwoKindsRecoverTheParameter) {
  const double mu = 0.45;
  int points = 0;
  const auto c = mixed(phi_model(mu), 0.1, damping_model(mu), 0.002);
  const cal::CalibrationResult r = cal::calibrate(c, model(&points));
  ASSERT_EQ(r.status, cal::Status::reached) << r.report;
  // Both within tolerance: |d phi / d mu| >= 20 deg, so 0.1 deg pins mu to 0.005.
  EXPECT_NEAR(r.history[r.best].x[0], mu, 0.005);
  EXPECT_THAT(r.report, HasSubstr("targets.1 tor damping_ratio 0.10667 +- 0.002 at shear_strain_amplitude 0.003"));
  EXPECT_THAT(r.report, HasSubstr("(within)"));
  // The objective weighs each target by its tolerance: mean of the two squared residuals.
  const auto& e = r.history[0];
  const double a = (e.result.figures[0] - c.targets[0].value) / 0.1, b = (e.result.figures[1] - c.targets[1].value) / 0.002;
  EXPECT_NEAR(e.objective, (a * a + b * b) / 2, 1e-9 * e.objective);
}

TEST(CalibrationMixed, ConflictingTargetsEndAtTheToleranceWeightedCompromise) {
  // phi says mu = 0.3, D says mu = 0.75: no mu meets both. With the damping ratio's tolerance
  // ten times tighter (in its own scale), the compromise sits near the damping ratio's mu.
  const auto c = mixed(phi_model(0.3), 0.2, damping_model(0.75), 0.0005);
  int points = 0;
  const cal::CalibrationResult r = cal::calibrate(c, model(&points));
  ASSERT_EQ(r.status, cal::Status::not_reached) << r.report;
  // The minimum of ((phi(mu) - phi_t) / 0.2)^2 + ((D(mu) - D_t) / 0.0005)^2 on a fine grid.
  double best = 0.2, best_obj = 1e300;
  for (int i = 0; i <= 80000; ++i) {
    const double mu = 0.2 + 0.8 * i / 80000.0;
    const double p = (phi_model(mu) - c.targets[0].value) / 0.2, d = (damping_model(mu) - c.targets[1].value) / 0.0005;
    if (p * p + d * d < best_obj) {
      best_obj = p * p + d * d;
      best = mu;
    }
  }
  EXPECT_GT(best, 0.525);  // nearer 0.75 than 0.3
  EXPECT_NEAR(r.history[r.best].x[0], best, 0.01) << r.report;
  EXPECT_THAT(r.report, HasSubstr("not reached within"));
  EXPECT_THAT(r.report, HasSubstr("targets.0 bx phi_peak_deg"));
  EXPECT_THAT(r.report, HasSubstr("(off by"));
}

TEST(CalibrationMixed, TargetOfTheSecondKindOutOfReachIsNamedWithItsTest) {
  // D = 0.3 needs mu < 0.2 (D(0.2) = 0.19): out of reach; the friction angle is reachable.
  int points = 0;
  const cal::CalibrationResult r = cal::calibrate(mixed(phi_model(0.5), 0.1, 0.3, 0.01), model(&points));
  EXPECT_EQ(r.status, cal::Status::unreachable);
  EXPECT_EQ(points, 2);
  EXPECT_THAT(r.report, HasSubstr("targets.1 (tor damping_ratio 0.3 +- 0.01 at shear_strain_amplitude 0.003): out of the"
                                  " model's reach: over the bounds the figure spans 0.07 to 0.19; the closest, 0.19, is"
                                  " at the bound mu = 0.2"));
  EXPECT_THAT(r.report, ::testing::Not(HasSubstr("targets.0")));
}

TEST(CalibrationMixed, WithoutABracketTheSearchEndsAtTheBoundItHit) {
  // phi = 50 deg needs mu > 1 (phi(1) = 45 deg): with no bracket to say so up front, the search
  // ends at mu = 1 and the report names the bound and the best figure reached there.
  auto c = mixed(50.0, 0.2, damping_model(1.0), 0.002);
  c.bracket = false;
  int points = 0;
  const cal::CalibrationResult r = cal::calibrate(c, model(&points));
  ASSERT_EQ(r.status, cal::Status::not_reached) << r.report;
  EXPECT_NEAR(r.history[r.best].x[0], 1.0, 1e-3);
  EXPECT_THAT(r.report, HasSubstr("targets.0 bx phi_peak_deg 50 +- 0.2: 45 (off by -5)"));
  EXPECT_THAT(r.report, HasSubstr("mu is at its bound max = 1: widen it, or the targets are beyond this model"));
}

}  // namespace
}  // namespace soil_dem
