#include "soil_dem/contact/bonds.h"

#include <Eigen/Dense>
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

BondSet create_bonds(const ParticleState& state, const PairTable& pairs, int threads,
                     const std::vector<std::int32_t>* body_of) {
  BondSet set;
  double max_gap = -1;
  for (const PairParams& p : pairs.all()) max_gap = std::max(max_gap, p.get<contact::ParallelBond>().gap);
  if (max_gap < 0) return set;
  // The candidates are the Verlet pairs of a list whose skin is the largest bond gap.
  NeighborList nl;
  double r_max = 0;
  for (double r : state.radius) r_max = std::max(r_max, r);
  nl.skin = max_gap + 1e-9 * r_max;  // the list keeps gap < skin; bonds take gap <= the role's gap
  nl.threads = threads;
  nl.build(state, {});
  for (std::size_t i = 0; i < state.size(); ++i) {
    for (std::uint32_t k = nl.start[i]; k < nl.start[i + 1]; ++k) {
      const ParticleIndex j = nl.j[k];
      const PairParams& pair = pairs(state.material[i], state.material[j]);
      if (!pair.uses<contact::ParallelBond>()) continue;
      const contact::ParallelBond::Params& p = pair.get<contact::ParallelBond>();
      if (body_of && (*body_of)[i] >= 0 && (*body_of)[i] == (*body_of)[j]) continue;
      const double dist = (state.position[j] - state.position[i]).norm();
      if (dist - state.radius[i] - state.radius[j] > p.gap) continue;
      Bond b;
      b.i = static_cast<ParticleIndex>(i);
      b.j = j;
      b.radius = p.radius_multiplier * std::min(state.radius[i], state.radius[j]);
      b.rest_distance = dist;
      b.kn = p.kn;
      b.ks = p.ks;
      b.tensile_strength = p.tensile_strength;
      b.shear_strength = p.shear_strength;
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

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

Eigen::Matrix3d cross_matrix(const Vec3& a) {  // cross_matrix(a) x = a x x
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

// Square root of the inverse mass (mobility) of one end, in (translation of the centre, rotation).
// A sphere: diag(1/m, 1/I). A clump member at d from its body's centre of mass, the body of mass M
// and world inverse inertia A: a force F and torque t there give the body F and t + d x F, so the
// centre accelerates by F/M - [d] A ([d] F + t) and the body turns by A ([d] F + t).
Mat6 mobility_sqrt(const ParticleState& s, ParticleIndex i, const ClumpState* clumps, const std::vector<std::int32_t>& body) {
  Mat6 w = Mat6::Zero();
  const std::int32_t b = body.empty() ? -1 : body[i];
  if (b < 0 || !s.active(i)) {
    w.diagonal() << Vec3::Constant(std::sqrt(s.inv_mass[i])), Vec3::Constant(std::sqrt(s.inv_inertia[i]));
    return w;
  }
  const Eigen::Matrix3d r = clumps->orientation[b].toRotationMatrix();
  const Eigen::Matrix3d a = r * clumps->inertia[b].cwiseInverse().asDiagonal() * r.transpose();
  const Eigen::Matrix3d d = cross_matrix(s.position[i] - clumps->position[b]);
  w.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / clumps->mass[b] - d * a * d;
  w.topRightCorner<3, 3>() = -d * a;
  w.bottomLeftCorner<3, 3>() = a * d;
  w.bottomRightCorner<3, 3>() = a;
  return Eigen::SelfAdjointEigenSolver<Mat6>(w).operatorSqrt();
}

}  // namespace

double bond_critical_step(const ParticleState& s, const BondSet& set, const PairTable& pairs, double velocity_scale,
                          const ClumpState* clumps) {
  std::vector<std::int32_t> body;
  if (clumps && clumps->size() > 0) {
    body.assign(s.size(), -1);
    for (std::size_t b = 0; b < clumps->size(); ++b)
      for (std::uint32_t k = clumps->member_start[b]; k < clumps->member_start[b + 1]; ++k)
        body[clumps->member[k]] = static_cast<std::int32_t>(b);
  }
  double limit = std::numeric_limits<double>::infinity();
  for (const Bond& b : set.bonds) {
    const ParticleIndex i = b.i, j = b.j;
    const Vec3 d = s.position[j] - s.position[i];
    const double dist = d.norm();
    const Vec3 n = dist > 0 ? Vec3(d / dist) : b.normal;
    const double gap = dist - s.radius[i] - s.radius[j];
    const double arm_i = s.radius[i] + 0.5 * gap, arm_j = s.radius[j] + 0.5 * gap;
    // Contact springs of the pair law, as if the pair touched.
    const PairParams& p = pairs(s.material[i], s.material[j]);
    const double mi = s.inv_mass[i] > 0 ? 1.0 / s.inv_mass[i] : 0.0, mj = s.inv_mass[j] > 0 ? 1.0 / s.inv_mass[j] : 0.0;
    const double me = mi > 0 && mj > 0 ? mi * mj / (mi + mj) : std::max(mi, mj);
    const double r_eff = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
    const ContactSprings c = contact_springs(p, me, r_eff, 2.0 * r_eff, velocity_scale);
    const double k_normal = b.kn * b.area() + c.kn;
    const double k_shear = b.ks * b.area() + (c.tangential ? c.kt : 0.0);
    // K = k_normal S^T P S + k_shear G^T T G + k_s J D^T P D + k_n I D^T T D over
    // q = (u_i, theta_i, u_j, theta_j): S q = u_j - u_i (stretch), D q = theta_j - theta_i, and
    // G q the relative displacement of the two material points at the bond centre (bonds.h).
    const Eigen::Matrix3d P = n * n.transpose(), T = Eigen::Matrix3d::Identity() - P, N = cross_matrix(n);
    Eigen::Matrix<double, 3, 12> S = Eigen::Matrix<double, 3, 12>::Zero(), D = S, G = S;
    S.block<3, 3>(0, 0) = -Eigen::Matrix3d::Identity();
    S.block<3, 3>(0, 6) = Eigen::Matrix3d::Identity();
    D.block<3, 3>(0, 3) = -Eigen::Matrix3d::Identity();
    D.block<3, 3>(0, 9) = Eigen::Matrix3d::Identity();
    G.block<3, 3>(0, 0) = -Eigen::Matrix3d::Identity();
    G.block<3, 3>(0, 3) = arm_i * N;
    G.block<3, 3>(0, 6) = Eigen::Matrix3d::Identity();
    G.block<3, 3>(0, 9) = arm_j * N;
    const Mat12 k = k_normal * S.transpose() * P * S + k_shear * G.transpose() * T * G +
                    b.ks * b.polar_moment() * D.transpose() * P * D +
                    b.kn * b.second_moment() * D.transpose() * T * D;
    Mat12 l = Mat12::Zero();
    l.topLeftCorner<6, 6>() = mobility_sqrt(s, i, clumps, body);
    l.bottomRightCorner<6, 6>() = mobility_sqrt(s, j, clumps, body);
    const Mat12 a = l * k * l;
    const double omega2 = Eigen::SelfAdjointEigenSolver<Mat12>(a, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    if (!(omega2 > 0)) continue;
    // The contact's dashpot damps the mode; its damping ratio there is about zeta sqrt(k_c / k),
    // the dashpot's coefficient over the mode's stiffness (an estimate: the mode's mass is taken
    // as the contact's). Verlet's limit with damping: 2/omega (sqrt(1 + zeta^2) - zeta).
    const double z = p.get<contact::ViscousDamping>().damping_ratio * std::sqrt(c.kn / k_normal);
    limit = std::min(limit, 2.0 / std::sqrt(omega2) * (std::sqrt(1.0 + z * z) - z));
  }
  return limit;
}

}  // namespace soil_dem
