// The damping role's parameters: zeta from the restitution the scene asks for.
#include "soil_dem/contact/roles/viscous_damping.h"

#include <cmath>
#include <map>

namespace soil_dem::contact {

double linear_damping_ratio(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

double hertz_restitution(double zeta) {
  // x'' = f(x, v) with x the overlap scaled so that the approach speed is 1. RK4 with a step that
  // is small against the dimensionless contact time (~3.2); the crossing is interpolated.
  const double c = 2.0 * std::sqrt(1.5) * zeta;
  auto accel = [c](double x, double v) {
    const double xp = x > 0 ? x : 0.0;
    const double f = xp * std::sqrt(xp) + c * std::sqrt(std::sqrt(xp)) * v;
    return f > 0 ? -f : 0.0;
  };
  double x = 0, v = 1;
  const double h = 2e-4;
  for (int i = 0; i < 10'000'000; ++i) {
    const double k1x = v, k1v = accel(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (i > 0 && xn <= 0.0) {
      const double s = x / (x - xn);  // linear interpolation to x = 0
      return -(v + s * (vn - v));
    }
    x = xn;
    v = vn;
  }
  return 0.0;
}

double hertz_damping_ratio(double e) {
  if (e >= 1.0) return 0.0;
  // e(zeta) decreases monotonically; bracket then bisect.
  double lo = 0.0, hi = 0.5;
  while (hertz_restitution(hi) > e && hi < 1e3) hi *= 2.0;
  for (int it = 0; it < 60 && hi - lo > 1e-10 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (hertz_restitution(mid) > e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {

// The map is an integration; scenes ask for few distinct restitutions.
double cached_hertz_ratio(double e) {
  static std::map<double, double> cache;
  auto it = cache.find(e);
  if (it != cache.end()) return it->second;
  const double z = hertz_damping_ratio(e);
  cache.emplace(e, z);
  return z;
}

}  // namespace

bool ViscousDamping::resolve(const PairInputs& in, Params& p) {
  const auto& ic = in.interaction;
  p.restitution = ic.restitution;
  switch (ic.normal) {
    case scene::NormalLaw::linear:
      p.damping_ratio = linear_damping_ratio(ic.restitution);
      p.tangential_damping_scale = std::sqrt(ic.tangential_stiffness / ic.normal_stiffness);
      break;
    case scene::NormalLaw::scaled_linear:
      p.damping_ratio = linear_damping_ratio(ic.restitution);
      p.tangential_damping_scale = std::sqrt(ic.tangential_stiffness_ratio);
      break;
    case scene::NormalLaw::hertz:
      p.damping_ratio = cached_hertz_ratio(ic.restitution);
      p.no_tension = true;
      p.tangential_damping_scale = std::sqrt(4.0 * in.g_star() / in.e_star());  // 8 G* a / 2 E* a
      break;
  }
  return p.damping_ratio > 0;
}

}  // namespace soil_dem::contact
