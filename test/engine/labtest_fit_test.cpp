// The properties fitted to element-test curves (labtest/fit.h) against synthetic curves whose
// answers are known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "soil_dem/core/types.h"
#include "soil_dem/labtest/fit.h"

namespace soil_dem {
namespace {

constexpr double kDeg = M_PI / 180.0;

// s3 = 100 kPa. q rises as a parabola to its peak 200 kPa at e1 = 0.02 (so sin phi_peak =
// 200 / 400), falls linearly to 150 kPa at 0.04 and stays there; ev contracts at slope 0.3 up to
// e1 = 0.01, then dilates at slope -0.5.
labtest::Curve synthetic_curve() {
  labtest::Curve c;
  const double s3 = 100e3, qp = 200e3, qr = 150e3, ep = 0.02;
  for (int i = 0; i <= 150; ++i) {
    const double e = 0.001 * i;
    const double x = e / ep;
    const double q = e <= ep ? qp * x * (2 - x) : (e <= 2 * ep ? qp + (qr - qp) * (x - 1) : qr);
    const double ev = e <= 0.01 ? 0.3 * e : 0.003 - 0.5 * (e - 0.01);
    c.e1.push_back(e);
    c.ev.push_back(ev);
    c.s1.push_back(s3 + q);
    c.s3.push_back(s3);
    c.p.push_back(s3 + q / 3);
  }
  return c;
}

TEST(LabtestFit, FrictionAndDilatancyAnglesOfSimpleStates) {
  EXPECT_NEAR(labtest::friction_angle(300e3, 100e3), 30 * kDeg, 1e-12);
  EXPECT_NEAR(labtest::friction_angle(100e3, 100e3), 0, 1e-12);
  // r = -0.5: sin psi = -0.5 / -2.5 = 0.2; no volume change: psi = 0; contraction: negative.
  EXPECT_NEAR(labtest::dilatancy_angle(-0.5), std::asin(0.2), 1e-12);
  EXPECT_NEAR(labtest::dilatancy_angle(0.0), 0, 1e-12);
  EXPECT_LT(labtest::dilatancy_angle(0.3), 0);
  // M = 6 sin phi / (3 - sin phi) is the triaxial-compression critical state: 1.2 for 30 deg.
  EXPECT_NEAR(labtest::friction_angle_from_M(1.2), 30 * kDeg, 1e-12);
}

TEST(LabtestFit, CurvePropertiesOfASyntheticCurve) {
  const labtest::CurveProperties p = labtest::fit_curve(synthetic_curve(), 0.2, 0.01);
  EXPECT_NEAR(p.q_peak, 200e3, 1e-6);
  EXPECT_NEAR(p.e1_peak, 0.02, 1e-12);
  EXPECT_NEAR(p.phi_peak, 30 * kDeg, 1e-9);
  // Residual: q = 150 kPa on s3 = 100 kPa: sin phi = 150 / 350.
  EXPECT_NEAR(p.q_residual, 150e3, 1e-6);
  EXPECT_NEAR(p.phi_residual, std::asin(150.0 / 350.0), 1e-9);
  EXPECT_NEAR(p.p_residual, 150e3, 1e-6);
  // q = qp/2 where x (2 - x) = 1/2: x = 1 - sqrt(1/2); the rows are 1e-3 apart, and the secant
  // through the parabola between two rows is within a fraction of a percent.
  const double e50 = 0.5 * 200e3 / ((1 - std::sqrt(0.5)) * 0.02);
  EXPECT_NEAR(p.e50 / e50, 1.0, 0.005);
  EXPECT_NEAR(p.dilation_slope, -0.5, 1e-9);
  EXPECT_NEAR(p.psi, std::asin(0.2), 1e-9);
  EXPECT_GT(p.e1_dilation, 0.01);
}

TEST(LabtestFit, CurvesThatCannotBeFittedAreRefused) {
  labtest::Curve c = synthetic_curve();
  std::swap(c.e1[3], c.e1[4]);
  EXPECT_THROW(labtest::fit_curve(c, 0.2, 0.01), Error);
  labtest::Curve flat = synthetic_curve();
  flat.s1 = flat.s3;
  EXPECT_THROW(labtest::fit_curve(flat, 0.2, 0.01), Error);
}

TEST(LabtestFit, MohrCoulombEnvelopeRecoversCohesionAndFriction) {
  // Failure states of c = 20 kPa, phi = 30 deg: s1 = s3 Kp + 2 c sqrt(Kp).
  const double c = 20e3, phi = 30 * kDeg;
  const double kp = (1 + std::sin(phi)) / (1 - std::sin(phi));
  std::vector<double> s1, s3;
  for (double p : {50e3, 100e3, 200e3}) {
    s3.push_back(p);
    s1.push_back(p * kp + 2 * c * std::sqrt(kp));
  }
  const labtest::MohrCoulomb mc = labtest::fit_mohr_coulomb(s1, s3);
  EXPECT_NEAR(mc.phi, phi, 1e-9);
  EXPECT_NEAR(mc.cohesion, c, 1e-6);
  EXPECT_THROW(labtest::fit_mohr_coulomb({300e3}, {100e3}), Error);
  EXPECT_THROW(labtest::fit_mohr_coulomb({300e3, 300e3}, {100e3, 100e3}), Error);
}

TEST(LabtestFit, CriticalStateLineThroughTheResidualStates) {
  std::vector<double> p = {80e3, 160e3, 320e3}, q, e;
  for (double pk : p) {
    q.push_back(1.2 * pk);
    e.push_back(0.8 - 0.05 * std::log(pk / 1e3));
  }
  const labtest::CriticalStateLine l = labtest::fit_critical_state(p, q, e);
  EXPECT_NEAR(l.m, 1.2, 1e-12);
  EXPECT_NEAR(l.phi, 30 * kDeg, 1e-9);
  ASSERT_TRUE(l.has_void_line);
  EXPECT_NEAR(l.gamma, 0.8, 1e-9);
  EXPECT_NEAR(l.lambda, 0.05, 1e-9);
  EXPECT_FALSE(labtest::fit_critical_state({100e3}, {120e3}, {0.7}).has_void_line);
}

}  // namespace
}  // namespace soil_dem
