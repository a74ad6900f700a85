#include "soil_dem/labtest/contact_stress.h"

#include <unordered_map>

namespace soil_dem::labtest {

Eigen::Matrix3d contact_stress(const Simulation& sim, double volume) {
  const ParticleState& ps = sim.particles();
  std::unordered_map<std::int64_t, std::size_t> index;
  index.reserve(ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) index.emplace(ps.id[i], i);
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (const ContactRecord& c : sim.contacts()) {
    const Vec3& xi = ps.position[index.at(c.id_i)];
    // Each pair is listed once, from i: l_ij (x) f_i sums both particles' terms.
    const Vec3 branch = c.id_j < 0 ? Vec3(c.point - xi) : Vec3(ps.position[index.at(c.id_j)] - xi);
    s -= branch * c.force_i.transpose();
  }
  // Only the symmetric part is a stress (the antisymmetric one is the unbalanced moment).
  return 0.5 * (s + s.transpose()) / volume;
}

}  // namespace soil_dem::labtest
