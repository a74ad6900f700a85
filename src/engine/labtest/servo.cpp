#include "soil_dem/labtest/servo.h"

#include <algorithm>
#include <cmath>

namespace soil_dem::labtest {

double contact_normal_stiffness(const PairParams& p, double radius, double overlap) {
  if (p.law == scene::NormalLaw::hertz)
    return 2.0 * p.e_star * std::sqrt(radius * std::max(overlap, 0.0));
  // A wall counts as infinitely large: the contact radius of the scaled law is the sphere's.
  return p.kn_const + p.kn_per_radius * radius;
}

double share_stiffness(const PairParams& p, double radius, double stress) {
  if (p.law != scene::NormalLaw::hertz) return contact_normal_stiffness(p, radius, 0);
  // F = 4/3 E* sqrt(r) delta^1.5 carrying sigma pi r^2.
  const double force = stress * M_PI * radius * radius;
  const double overlap = std::cbrt(std::pow(force / (4.0 / 3.0 * p.e_star * std::sqrt(radius)), 2));
  return contact_normal_stiffness(p, radius, overlap);
}

double wall_contact_stiffness(const Wall& wall, const ParticleState& ps, const PairTable& pairs) {
  double k = 0;
  Vec3 n;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.active(i)) continue;
    const double gap = wall.gap(ps.position[i], ps.radius[i], n);
    if (gap >= 0) continue;
    k += contact_normal_stiffness(pairs(ps.material[i], wall.material), ps.radius[i], -gap);
  }
  return k;
}

double StressServo::command(double measured_stress, double area) {
  const double proportional = gain_ * (target_ - measured_stress) * area;
  if (integral_on_) {
    // Kept as a speed, so that a refreshed gain does not make it jump; capped (no wind-up).
    integral_ = std::clamp(integral_ + fraction_ / kIntegralSteps * proportional, -max_speed_, max_speed_);
  }
  return std::clamp(proportional + integral_, -max_speed_, max_speed_);
}

}  // namespace soil_dem::labtest
