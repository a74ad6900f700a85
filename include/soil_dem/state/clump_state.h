// Rigid clumps of spheres (Orosz et al. n.d.; docs/references.md): each body owns member spheres
// that stay ordinary particles in ParticleState (so contacts, walls and tools see only spheres).
// Per step the members' forces and torques are gathered to the body, the body is integrated, and
// the members' positions and velocities are set from it. Structure of arrays over bodies; members
// in CSR order.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem {

struct ClumpState {
  std::vector<Vec3> position;          // m, centre of mass, world frame
  std::vector<Vec3> velocity;          // m/s
  std::vector<Vec3> angular_momentum;  // kg m^2/s, world frame, about the centre of mass
  std::vector<Eigen::Quaterniond> orientation;  // body (principal) frame to world
  std::vector<double> mass;            // kg
  std::vector<Vec3> inertia;           // kg m^2, principal moments (body frame diagonal)
  std::vector<Vec3> force;             // N, total of the last evaluation (contacts + gravity)
  std::vector<Vec3> torque;            // N m, about the centre of mass
  std::vector<std::uint32_t> member_start{0};  // size bodies + 1
  std::vector<ParticleIndex> member;           // particle index of each member sphere
  std::vector<Vec3> member_offset;             // m, member centre in the body frame

  std::size_t size() const { return position.size(); }
  Vec3 angular_velocity(std::size_t b) const {
    const Eigen::Matrix3d R = orientation[b].toRotationMatrix();
    const Vec3 l_body = R.transpose() * angular_momentum[b];
    return R * Vec3(l_body.cwiseQuotient(inertia[b]));
  }
};

}  // namespace soil_dem
