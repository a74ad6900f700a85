#include "soil_dem/labtest/servo.h"

#include <algorithm>
#include <cmath>

namespace soil_dem::labtest {

double contact_normal_stiffness(const PairParams& p, double radius, double overlap) {
  // A wall counts as infinitely large: R* and the scaled law's radius are the sphere's.
  return normal_stiffness(p, radius, radius, std::max(overlap, 0.0));
}

double share_stiffness(const PairParams& p, double radius, double stress) {
  if (!p.uses<contact::HertzNormal>()) return contact_normal_stiffness(p, radius, 0);
  // F = 4/3 E* sqrt(r) delta^1.5 carrying sigma pi r^2.
  const double force = stress * M_PI * radius * radius;
  const double e_star = p.get<contact::HertzNormal>().e_star;
  const double overlap = std::cbrt(std::pow(force / (4.0 / 3.0 * e_star * std::sqrt(radius)), 2));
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
