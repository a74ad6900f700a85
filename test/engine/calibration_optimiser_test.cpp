// The calibration loop on closed-form models (no simulation): NLopt recovers the parameters of
// a known linear "friction angle" and of a two-parameter model, a target beyond the bounds'
// figures is reported as out of reach with the closest figure and its bound, repeated points
// come from the cache, and the budget is kept.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "soil_dem/calibration/optimiser.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;
namespace cal = calibration;

const cal::PropertySpec* phi_peak() { return cal::find_property("biaxial", "phi_peak_deg"); }
const cal::PropertySpec* e50_property() { return cal::find_property("biaxial", "e50_Pa"); }

cal::TargetsConfig one_parameter(double target) {
  cal::TargetsConfig c;
  c.source = "t.yaml";
  c.tests.push_back({"biaxial", "biaxial", "s.yaml", {}});
  c.parameters.push_back({"mu", "interactions.0.friction", 0.1, 0.8, cal::ParameterScale::linear, {}});
  c.targets.push_back({phi_peak(), target, 0.05, {}});
  c.optimiser.max_evaluations = 15;
  return c;
}

// A concave phi(mu) like the biaxial sample's (22.7 deg at 0.1, 42.8 at 0.8): 20 + 40 sqrt(mu) - ...
double phi_model(double mu) { return 10.0 + 45.0 * std::sqrt(mu) - 10.0 * mu; }

cal::BatchEvaluator model(int* calls, int* points) {
  return [calls, points](const std::vector<std::vector<double>>& pts) {
    ++*calls;
    std::vector<cal::EvalResult> out;
    for (const auto& x : pts) {
      ++*points;
      cal::EvalResult r;
      r.ok = true;
      r.figures = {phi_model(x[0])};
      out.push_back(r);
    }
    return out;
  };
}

TEST(CalibrationOptimiser, RecoversTheParameterOfAKnownCurve) {
  const double mu_true = 0.3;
  int calls = 0, points = 0;
  const auto c = one_parameter(phi_model(mu_true));
  const cal::CalibrationResult r = cal::calibrate(c, model(&calls, &points));
  ASSERT_EQ(r.status, cal::Status::reached) << r.report;
  // |d phi / d mu| >= 20 deg per unit over the range: a 0.05 deg tolerance pins mu to 0.0025.
  EXPECT_NEAR(r.history[r.best].x[0], mu_true, 0.003);
  EXPECT_EQ(r.history[0].phase, "bracket");
  EXPECT_EQ(r.history[0].x[0], 0.1);
  EXPECT_EQ(r.history[1].x[0], 0.8);
  EXPECT_EQ(calls - 1, points - 2);  // the two bounds in one batch, then one point per call
  EXPECT_LE(static_cast<int>(r.history.size()), c.optimiser.max_evaluations);
  EXPECT_THAT(r.report, HasSubstr("reached after"));
}

TEST(CalibrationOptimiser, TargetBeyondTheBoundsIsOutOfReach) {
  int calls = 0, points = 0;
  const cal::CalibrationResult r = cal::calibrate(one_parameter(60.0), model(&calls, &points));
  EXPECT_EQ(r.status, cal::Status::unreachable);
  EXPECT_EQ(points, 2);  // the search is skipped: no run can change the answer
  EXPECT_THAT(r.report, HasSubstr("targets.0 (phi_peak_deg 60 +- 0.05): out of the model's reach"));
  // The closest figure is the upper bound's, phi_model(0.8) = 42.25 deg.
  EXPECT_THAT(r.report, HasSubstr("the closest, 42.249, is at the bound mu = 0.8"));
  EXPECT_EQ(r.best, -1);
}

TEST(CalibrationOptimiser, BudgetSpentIsNotReached) {
  int calls = 0, points = 0;
  auto c = one_parameter(phi_model(0.3));
  c.targets[0].tolerance = 1e-9;  // cannot be met in three evaluations
  c.optimiser.max_evaluations = 3;
  const cal::CalibrationResult r = cal::calibrate(c, model(&calls, &points));
  EXPECT_EQ(r.status, cal::Status::not_reached);
  EXPECT_EQ(r.history.size(), 3u);
  EXPECT_THAT(r.report, HasSubstr("not reached within 3 evaluations"));
}

TEST(CalibrationOptimiser, TwoParametersOnALogScale) {
  // A friction angle that grows with mu and mu_r, and a modulus proportional to E (seed 000's
  // scale invariance: E50 / p depends on E / p alone).
  cal::TargetsConfig c;
  c.source = "t.yaml";
  c.parameters.push_back({"mu", "a", 0.1, 0.8, cal::ParameterScale::linear, {}});
  c.parameters.push_back({"E", "b", 1e7, 1e9, cal::ParameterScale::log, {}});
  auto f = [](const std::vector<double>& x) {
    return std::vector<double>{phi_model(x[0]), 0.3 * x[1]};
  };
  const std::vector<double> truth = {0.45, 2e8};
  c.targets.push_back({phi_peak(), f(truth)[0], 0.05, {}});
  c.targets.push_back({e50_property(), f(truth)[1], 0.3e6, {}});
  c.optimiser.max_evaluations = 60;
  int seen = 0;
  const cal::CalibrationResult r = cal::calibrate(c, [&](const std::vector<std::vector<double>>& pts) {
    std::vector<cal::EvalResult> out;
    for (const auto& x : pts) out.push_back({true, "", f(x), 0});
    return out;
  }, [&](const cal::Evaluation&) { ++seen; });
  ASSERT_EQ(r.status, cal::Status::reached) << r.report;
  EXPECT_EQ(seen, static_cast<int>(r.history.size()));
  EXPECT_EQ(r.history.size() >= 5, true);  // four corners, then the search
  EXPECT_NEAR(r.history[r.best].x[0], truth[0], 0.01);
  EXPECT_NEAR(r.history[r.best].x[1] / truth[1], 1.0, 0.01);
}

TEST(CalibrationOptimiser, PowerLawModulusIsHitByTheFirstGuess) {
  // E50 = 0.8 p (E / p)^0.6: scale invariant (a function of E / p), a power of E. The log-log
  // first guess between the bounds lands on the target: bracket, then one search run.
  cal::TargetsConfig c;
  c.source = "t.yaml";
  c.parameters.push_back({"E", "materials.0.youngs_modulus", 1e7, 1e9, cal::ParameterScale::log, {}});
  const double p = 1e5;
  auto e50 = [p](double e) { return 0.8 * p * std::pow(e / p, 0.6); };
  c.targets.push_back({e50_property(), e50(7.3e7), 1e-4 * e50(7.3e7), {}});
  const cal::CalibrationResult r = cal::calibrate(c, [&](const std::vector<std::vector<double>>& pts) {
    std::vector<cal::EvalResult> out;
    for (const auto& x : pts) out.push_back({true, "", {e50(x[0])}, 0});
    return out;
  });
  ASSERT_EQ(r.status, cal::Status::reached) << r.report;
  EXPECT_EQ(r.history.size(), 3u);
  EXPECT_NEAR(r.history[2].x[0] / 7.3e7, 1.0, 1e-6);
}

TEST(CalibrationOptimiser, RepeatedPointsComeFromTheCache) {
  auto c = one_parameter(phi_model(0.3));
  c.parameters[0].initial = 0.1;  // the first search point is the lower bound, already run
  int calls = 0, points = 0;
  const cal::CalibrationResult r = cal::calibrate(c, model(&calls, &points));
  ASSERT_GE(r.history.size(), 3u);
  EXPECT_TRUE(r.history[2].cached);
  EXPECT_EQ(r.history[2].x[0], 0.1);
  EXPECT_EQ(r.history[2].result.figures, r.history[0].result.figures);
  int cached = 0;
  for (const auto& e : r.history) cached += e.cached;
  EXPECT_EQ(points, static_cast<int>(r.history.size()) - cached);
}

TEST(CalibrationOptimiser, FailedBracketRunStops) {
  auto c = one_parameter(33);
  const cal::CalibrationResult r = cal::calibrate(c, [](const std::vector<std::vector<double>>& pts) {
    std::vector<cal::EvalResult> out(pts.size());
    out[0] = {true, "", {20.0}, 0};
    out[1] = {false, "labtest exit code 3: stopped", {}, 0};
    return out;
  });
  EXPECT_EQ(r.status, cal::Status::failed);
  EXPECT_THAT(r.report, HasSubstr("the bracket run at mu = 0.8 failed: labtest exit code 3: stopped"));
}

}  // namespace
}  // namespace soil_dem
