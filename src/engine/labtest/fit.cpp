#include "soil_dem/labtest/fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "soil_dem/core/types.h"

namespace soil_dem::labtest {

namespace {

// Least squares y = a + b x; false when x has no spread.
bool line_fit(const double* x, const double* y, std::size_t n, double& a, double& b) {
  if (n < 2) return false;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (!(sxx > 1e-30 * (mx * mx + 1e-300))) return false;
  b = sxy / sxx;
  a = my - b * mx;
  return true;
}

}  // namespace

double friction_angle(double s1, double s3) {
  const double r = (s1 - s3) / (s1 + s3);
  return std::asin(std::clamp(r, -1.0, 1.0));
}

double dilatancy_angle(double slope) { return std::asin(std::clamp(slope / (slope - 2.0), -1.0, 1.0)); }

double friction_angle_from_M(double m) { return std::asin(std::clamp(3.0 * m / (6.0 + m), -1.0, 1.0)); }

CurveProperties fit_curve(const Curve& c, double residual_fraction, double window) {
  const std::size_t n = c.e1.size();
  if (n < 3 || c.ev.size() != n || c.s1.size() != n || c.s3.size() != n || c.p.size() != n)
    throw Error("labtest fit: a curve needs at least 3 rows of e1, ev, s1, s3, p (got " + std::to_string(n) + ")");
  for (std::size_t i = 1; i < n; ++i)
    if (!(c.e1[i] > c.e1[i - 1])) throw Error("labtest fit: the axial strain must increase row by row");
  CurveProperties r;
  std::size_t ipk = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (c.s1[i] - c.s3[i] > c.s1[ipk] - c.s3[ipk]) ipk = i;
  r.q_peak = c.s1[ipk] - c.s3[ipk];
  if (!(r.q_peak > 0)) throw Error("labtest fit: the deviatoric stress never rises above zero");
  r.e1_peak = c.e1[ipk];
  r.s1_peak = c.s1[ipk];
  r.s3_peak = c.s3[ipk];
  r.phi_peak = friction_angle(r.s1_peak, r.s3_peak);

  const double e_end = c.e1.back();
  const double e_res = e_end - residual_fraction * (e_end - c.e1.front());
  double s1 = 0, s3 = 0, p = 0;
  long k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (c.e1[i] < e_res) continue;
    s1 += c.s1[i];
    s3 += c.s3[i];
    p += c.p[i];
    ++k;
  }
  r.s1_residual = s1 / k;
  r.s3_residual = s3 / k;
  r.q_residual = r.s1_residual - r.s3_residual;
  r.p_residual = p / k;
  r.phi_residual = friction_angle(r.s1_residual, r.s3_residual);

  // E50: the first crossing of q_peak / 2, interpolated between its rows.
  const double half = 0.5 * r.q_peak;
  for (std::size_t i = 1; i <= ipk; ++i) {
    const double qa = c.s1[i - 1] - c.s3[i - 1], qb = c.s1[i] - c.s3[i];
    if (qb < half) continue;
    const double t = qb > qa ? (half - qa) / (qb - qa) : 1.0;
    const double e = c.e1[i - 1] + std::clamp(t, 0.0, 1.0) * (c.e1[i] - c.e1[i - 1]) - c.e1.front();
    r.e50 = e > 0 ? half / e : std::numeric_limits<double>::infinity();
    break;
  }

  // The steepest dilation: least-squares slopes of ev over every window of `window` in e1.
  r.dilation_slope = std::numeric_limits<double>::infinity();
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (j < n && c.e1[j] - c.e1[i] <= window * (1 + 1e-9)) ++j;
    if (j - i < 3) continue;
    double a = 0, b = 0;
    if (!line_fit(&c.e1[i], &c.ev[i], j - i, a, b)) continue;
    if (b < r.dilation_slope) {
      r.dilation_slope = b;
      r.e1_dilation = 0.5 * (c.e1[i] + c.e1[j - 1]);
    }
    if (j == n) break;
  }
  if (!std::isfinite(r.dilation_slope))
    throw Error("labtest fit: fewer than 3 rows in every dilatancy window; raise labtest.dilatancy_window");
  r.psi = dilatancy_angle(r.dilation_slope);
  return r;
}

MohrCoulomb fit_mohr_coulomb(const std::vector<double>& s1, const std::vector<double>& s3) {
  if (s1.size() != s3.size() || s1.size() < 2)
    throw Error("labtest fit: a Mohr-Coulomb envelope needs at least two tests");
  std::vector<double> s(s1.size()), t(s1.size());
  for (std::size_t i = 0; i < s1.size(); ++i) {
    s[i] = 0.5 * (s1[i] + s3[i]);
    t[i] = 0.5 * (s1[i] - s3[i]);
  }
  double a = 0, b = 0;
  if (!line_fit(s.data(), t.data(), s.size(), a, b))
    throw Error("labtest fit: a Mohr-Coulomb envelope needs tests at different stresses");
  MohrCoulomb mc;
  mc.phi = std::asin(std::clamp(b, -1.0, 1.0));
  mc.cohesion = a / std::cos(mc.phi);
  return mc;
}

CriticalStateLine fit_critical_state(const std::vector<double>& p, const std::vector<double>& q,
                                     const std::vector<double>& void_ratio) {
  if (p.empty() || p.size() != q.size()) throw Error("labtest fit: the critical-state line needs p and q per test");
  double pq = 0, pp = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    pq += p[i] * q[i];
    pp += p[i] * p[i];
  }
  CriticalStateLine l;
  l.m = pq / pp;
  l.phi = friction_angle_from_M(l.m);
  if (void_ratio.size() == p.size() && p.size() >= 2) {
    std::vector<double> lnp(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) lnp[i] = std::log(p[i] / 1e3);
    double a = 0, b = 0;
    if (line_fit(lnp.data(), void_ratio.data(), p.size(), a, b)) {
      l.has_void_line = true;
      l.gamma = a;
      l.lambda = -b;
    }
  }
  return l;
}

}  // namespace soil_dem::labtest
