// Rigid-body integration of clumps, around the particle passes of a step. Internal to the engine:
// included by simulation.cpp only, and called only when the scene has clumps.
//
// Scheme: velocity Verlet for the centre of mass; for the rotation, half kicks of the world-frame
// angular momentum by the torque and, between them, the free rotation of the asymmetric body
// split into exact rotations about its principal axes, 1(h/2) 2(h/2) 3(h) 2(h/2) 1(h/2)
// (Dullweber, Leimkuhler & McLachlan, J. Chem. Phys. 107, 5840, 1997). Each sub-rotation leaves
// the world-frame angular momentum unchanged, so with no torque it is conserved to round-off; the
// splitting is symplectic and time-reversible, so the kinetic energy error stays bounded.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "soil_dem/state/clump_state.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem::detail {

// Free rotation over h: q maps body (principal) to world, l_world is the angular momentum.
inline void rotate_free(Eigen::Quaterniond& q, const Vec3& l_world, const Vec3& inertia, double h) {
  Vec3 l_body = q.conjugate() * l_world;
  auto about = [&](int k, double t) {
    const double angle = t * l_body[k] / inertia[k];
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(angle, Vec3::Unit(k)));
    q = q * dq;
    l_body = dq.conjugate() * l_body;
  };
  about(0, 0.5 * h);
  about(1, 0.5 * h);
  about(2, h);
  about(1, 0.5 * h);
  about(0, 0.5 * h);
  q.normalize();
}

inline Vec3 body_angular_velocity(const Eigen::Quaterniond& q, const Vec3& l_world, const Vec3& inertia) {
  const Vec3 l_body = q.conjugate() * l_world;
  return q * Vec3(l_body.cwiseQuotient(inertia));
}

// A body is removed with all its members (remove_bodies_outside), so its first member says.
inline bool body_removed(const ClumpState& c, const ParticleState& s, std::size_t b) {
  return !s.active(c.member[c.member_start[b]]);
}

// Sets the members' positions (optionally) and velocities from their bodies.
inline void place_members(const ClumpState& c, ParticleState& s, bool positions) {
  for (std::size_t b = 0; b < c.size(); ++b) {
    if (body_removed(c, s, b)) continue;
    const Vec3 w = body_angular_velocity(c.orientation[b], c.angular_momentum[b], c.inertia[b]);
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
      const ParticleIndex i = c.member[k];
      const Vec3 arm = c.orientation[b] * c.member_offset[k];
      if (positions) s.position[i] = c.position[b] + arm;
      s.velocity[i] = c.velocity[b] + w.cross(arm);
      s.angular_velocity[i] = w;
    }
  }
}

// First half kick and drift of every body; members follow. Returns the largest squared member
// displacement since the last neighbour build (the generic drift moved them meaninglessly).
// Plane strain: the body turns about y alone (its y axis is a principal axis, set up by the
// generator), by the exact angle dt L_y / I_y; products of turns about y keep the quaternion's x
// and z parts exactly zero, so the members stay exactly on y = 0.
inline double clump_kick_drift(ClumpState& c, ParticleState& s, const std::vector<Vec3>& at_build, double dt,
                               bool plane) {
  const double h = 0.5 * dt;
  for (std::size_t b = 0; b < c.size(); ++b) {
    if (body_removed(c, s, b)) continue;
    c.velocity[b] += h / c.mass[b] * c.force[b];
    c.angular_momentum[b] += h * c.torque[b];
    c.position[b] += dt * c.velocity[b];
    if (plane) {
      const double angle = dt * c.angular_momentum[b].y() / c.inertia[b].y();
      c.orientation[b] = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vec3::UnitY())) * c.orientation[b];
      c.orientation[b].normalize();
    } else {
      rotate_free(c.orientation[b], c.angular_momentum[b], c.inertia[b], dt);
    }
  }
  place_members(c, s, true);
  double max_disp2 = 0;
  for (ParticleIndex i : c.member)
    if (s.active(i)) max_disp2 = std::max(max_disp2, (s.position[i] - at_build[i]).squaredNorm());
  return max_disp2;
}

// A clump leaves the domain whole, when the first of its members' centres is outside: every
// active particle then stays inside the domain (what the neighbour grid and the outputs assume,
// as for free spheres), and the body's mass, momentum and energy go with all of its members at
// once instead of a body that keeps its mass while its members vanish one by one. Returns the
// members removed; `bodies` counts the bodies.
inline long remove_bodies_outside(const ClumpState& c, ParticleState& s, const Vec3& lo, const Vec3& hi,
                                  long& bodies) {
  long members = 0;
  for (std::size_t b = 0; b < c.size(); ++b) {
    if (body_removed(c, s, b)) continue;
    bool out = false;
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1] && !out; ++k) {
      const Vec3& x = s.position[c.member[k]];
      out = (x.array() < lo.array()).any() || (x.array() > hi.array()).any();
    }
    if (!out) continue;
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
      const ParticleIndex i = c.member[k];
      s.flags[i] |= kRemoved;
      s.refresh_inverse(i);
      ++members;
    }
    ++bodies;
  }
  return members;
}

struct ClumpStepSums {
  double kinetic = 0;         // J after the step
  double contact_work = 0;    // J, contact forces and torques on the bodies, with v(n+1)
  double global_damping = 0;  // J, dissipated by Cundall damping of the bodies this step
  long bad_body = -1;         // first body with a non-finite state, -1 if none
};

inline double sign_of(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

// Gathers the members' contact forces to their bodies (plus gravity), then the second half kick.
// Global damping acts on the body as on a sphere (step_kernels.h particle_pass): each component
// of the total force and torque is reduced by lambda |F| against the sign of the velocity and
// angular velocity estimated at the end of the step. The members get none of their own: the
// body is what moves.
inline ClumpStepSums clump_gather_kick(ClumpState& c, ParticleState& s, const Vec3& gravity, double dt,
                                       bool kick, double global_damping, bool plane) {
  ClumpStepSums sums;
  const double h = 0.5 * dt;
  for (std::size_t b = 0; b < c.size(); ++b) {
    if (body_removed(c, s, b)) continue;
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k) {
      const ParticleIndex i = c.member[k];
      if (!s.active(i)) continue;
      f += s.force[i];
      t += (s.position[i] - c.position[b]).cross(s.force[i]) + s.torque[i];
    }
    if (plane) {  // as the sphere pass does (step_kernels.h, kPlane)
      f.y() = 0.0;
      t.x() = 0.0;
      t.z() = 0.0;
    }
    Vec3 total = f + c.mass[b] * gravity;
    if (plane) total.y() = 0.0;
    Vec3 fd = Vec3::Zero(), td = Vec3::Zero();
    if (global_damping > 0) {
      const Vec3 v_est = c.velocity[b] + h / c.mass[b] * total;
      const Vec3 w_est = body_angular_velocity(c.orientation[b], c.angular_momentum[b] + h * t, c.inertia[b]);
      for (int a = 0; a < 3; ++a) {
        fd[a] = -global_damping * std::abs(total[a]) * sign_of(v_est[a]);
        td[a] = -global_damping * std::abs(t[a]) * sign_of(w_est[a]);
      }
    }
    c.force[b] = total + fd;
    c.torque[b] = t + td;
    const double check = c.force[b].sum() + c.torque[b].sum() + c.velocity[b].sum() +
                         c.angular_momentum[b].sum() + c.position[b].sum();
    if (!std::isfinite(check) && sums.bad_body < 0) sums.bad_body = static_cast<long>(b);
    if (!kick) continue;
    c.velocity[b] += h / c.mass[b] * c.force[b];
    c.angular_momentum[b] += h * c.torque[b];
    const Vec3 w = body_angular_velocity(c.orientation[b], c.angular_momentum[b], c.inertia[b]);
    sums.contact_work += (f.dot(c.velocity[b]) + t.dot(w)) * dt;
    sums.global_damping -= (fd.dot(c.velocity[b]) + td.dot(w)) * dt;
    sums.kinetic += 0.5 * c.mass[b] * c.velocity[b].squaredNorm() + 0.5 * c.angular_momentum[b].dot(w);
  }
  if (kick) place_members(c, s, false);
  return sums;
}

}  // namespace soil_dem::detail
