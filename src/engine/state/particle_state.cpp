#include "soil_dem/state/particle_state.h"

#include <cmath>

namespace soil_dem {

void ParticleState::reserve(std::size_t n) {
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  force.reserve(n);
  torque.reserve(n);
  radius.reserve(n);
  mass.reserve(n);
  inv_mass.reserve(n);
  inv_inertia.reserve(n);
  material.reserve(n);
  flags.reserve(n);
  id.reserve(n);
}

void ParticleState::add(const Vec3& x, double r, double density, MaterialId mat,
                        std::int64_t particle_id, const Vec3& v, const Vec3& w,
                        std::uint8_t flag) {
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(w);
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(density * 4.0 / 3.0 * M_PI * r * r * r);
  inv_mass.push_back(0.0);
  inv_inertia.push_back(0.0);
  material.push_back(mat);
  flags.push_back(flag);
  id.push_back(particle_id);
  refresh_inverse(size() - 1);
}

void ParticleState::refresh_inverse(std::size_t i) {
  const bool fixed = (flags[i] & (kFixed | kRemoved)) != 0;
  inv_mass[i] = fixed ? 0.0 : 1.0 / mass[i];
  const double inertia = 0.4 * mass[i] * radius[i] * radius[i];
  inv_inertia[i] = (fixed || (flags[i] & kNoRotation)) ? 0.0 : 1.0 / inertia;
}

namespace {
template <class T>
void permute_field(std::vector<T>& field, const std::vector<std::size_t>& order) {
  std::vector<T> out;
  out.reserve(field.size());
  for (std::size_t k : order) out.push_back(field[k]);
  field.swap(out);
}
}  // namespace

void ParticleState::permute(const std::vector<std::size_t>& order) {
  permute_field(position, order);
  permute_field(velocity, order);
  permute_field(angular_velocity, order);
  permute_field(force, order);
  permute_field(torque, order);
  permute_field(radius, order);
  permute_field(mass, order);
  permute_field(inv_mass, order);
  permute_field(inv_inertia, order);
  permute_field(material, order);
  permute_field(flags, order);
  permute_field(id, order);
}

}  // namespace soil_dem
