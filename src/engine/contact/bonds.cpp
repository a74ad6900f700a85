#include "soil_dem/contact/bonds.h"

#include <algorithm>
#include <limits>

#include "soil_dem/contact/contact_law.h"
#include "soil_dem/neighbor/neighbor_list.h"

namespace soil_dem {

double Bond::energy() const {
  const double a = area();
  return 0.5 * normal_force * normal_force / (kn * a) + 0.5 * shear_force.squaredNorm() / (ks * a) +
         0.5 * twist_moment * twist_moment / (ks * polar_moment()) +
         0.5 * bending_moment.squaredNorm() / (kn * second_moment());
}

double BondSet::energy() const {
  double e = 0;
  for (const Bond& b : bonds) e += b.energy();
  return e;
}

BondSet create_bonds(const ParticleState& state, const PairTable& pairs, int threads) {
  BondSet set;
  double max_gap = -1;
  for (const PairParams& p : pairs.all()) max_gap = std::max(max_gap, p.bond_gap);
  if (max_gap < 0) return set;
  // The candidates are the Verlet pairs of a list whose skin is the largest bond gap.
  NeighborList nl;
  double r_max = 0;
  for (double r : state.radius) r_max = std::max(r_max, r);
  nl.skin = max_gap + 1e-9 * r_max;  // the list keeps gap < skin; bonds take gap <= bond_gap
  nl.threads = threads;
  nl.build(state, {});
  for (std::size_t i = 0; i < state.size(); ++i) {
    for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) {
      const ParticleIndex j = nl.j[k];
      const PairParams& p = pairs(state.material[i], state.material[j]);
      if (p.bond_gap < 0) continue;
      const double dist = (state.position[j] - state.position[i]).norm();
      if (dist - state.radius[i] - state.radius[j] > p.bond_gap) continue;
      Bond b;
      b.i = static_cast<ParticleIndex>(i);
      b.j = j;
      b.radius = p.bond_radius_multiplier * std::min(state.radius[i], state.radius[j]);
      b.rest_distance = dist;
      b.kn = p.bond_kn;
      b.ks = p.bond_ks;
      b.tensile_strength = p.bond_tensile_strength;
      b.shear_strength = p.bond_shear_strength;
      b.normal = dist > 0 ? Vec3((state.position[j] - state.position[i]) / dist) : Vec3::UnitX();
      set.bonds.push_back(b);
    }
  }
  set.created = static_cast<long>(set.bonds.size());
  return set;
}

long bond_pass(ParticleState& s, BondSet& set, double dt, std::vector<BrokenBondLoad>* broken_loads) {
  long broken = 0;
  std::size_t keep = 0;
  for (std::size_t k = 0; k < set.bonds.size(); ++k) {
    Bond& b = set.bonds[k];
    const ParticleIndex i = b.i, j = b.j;
    if (!s.active(i) || !s.active(j)) continue;  // a particle left the domain: the bond goes
    const Vec3 d = s.position[j] - s.position[i];
    const double dist = d.norm();
    const Vec3 n = dist > 0 ? Vec3(d / dist) : b.normal;
    // Bond centre midway between the two surfaces; lever arms from each centre.
    const double gap = dist - s.radius[i] - s.radius[j];
    const double arm_i = s.radius[i] + 0.5 * gap, arm_j = s.radius[j] + 0.5 * gap;
    const double area = b.area();
    b.normal_force = b.kn * area * (dist - b.rest_distance);
    if (dt > 0) {
      contact::rotate_into_plane(b.shear_force, n);
      contact::rotate_into_plane(b.bending_moment, n);
      // Velocity of j's material point at the bond centre relative to i's.
      const Vec3 v_rel = (s.velocity[j] - arm_j * s.angular_velocity[j].cross(n)) -
                         (s.velocity[i] + arm_i * s.angular_velocity[i].cross(n));
      const Vec3 dus = (v_rel - v_rel.dot(n) * n) * dt;
      const Vec3 dtheta = (s.angular_velocity[j] - s.angular_velocity[i]) * dt;
      const double dtheta_n = dtheta.dot(n);
      b.shear_force += b.ks * area * dus;
      b.twist_moment += b.ks * b.polar_moment() * dtheta_n;
      b.bending_moment += b.kn * b.second_moment() * (dtheta - dtheta_n * n);
    }
    b.normal = n;
    const Vec3 f_i = b.normal_force * n + b.shear_force;
    const Vec3 m_i = b.twist_moment * n + b.bending_moment;
    const Vec3 t_i = arm_i * n.cross(b.shear_force) + m_i;
    const Vec3 t_j = arm_j * n.cross(b.shear_force) - m_i;
    s.force[i] += f_i;
    s.force[j] -= f_i;
    s.torque[i] += t_i;
    s.torque[j] += t_j;
    if (dt > 0 && (b.tensile_stress() >= b.tensile_strength || b.shear_stress() >= b.shear_strength)) {
      if (broken_loads) broken_loads->push_back({i, j, f_i, t_i, t_j});
      set.released_energy += b.energy();
      ++set.broken;
      ++broken;
      continue;
    }
    if (keep != k) set.bonds[keep] = b;
    ++keep;
  }
  set.bonds.resize(keep);
  return broken;
}

double bond_critical_step(const ParticleState& s, const BondSet& set) {
  double omega2 = 0;
  for (const Bond& b : set.bonds) {
    const double a = b.area();
    const double k_lin = std::max(b.kn, b.ks) * a;  // N/m
    const double arm = std::max(s.radius[b.i], s.radius[b.j]);
    // The shear spring also turns the particles through its lever arm.
    const double k_rot = std::max(b.kn * b.second_moment(), b.ks * b.polar_moment()) + k_lin * arm * arm;
    omega2 = std::max(omega2, k_lin * (s.inv_mass[b.i] + s.inv_mass[b.j]));
    omega2 = std::max(omega2, k_rot * (s.inv_inertia[b.i] + s.inv_inertia[b.j]));
  }
  return omega2 > 0 ? 2.0 / std::sqrt(omega2) : std::numeric_limits<double>::infinity();
}

}  // namespace soil_dem
