// Sphere state as a structure of arrays: one contiguous vector per quantity, so each loop streams
// only what it touches. Index order is the engine's storage order; `id` is the user-facing identity
// that survives removal and reordering.
#pragma once

#include <cstdint>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem {

enum ParticleFlags : std::uint8_t {
  kFixed = 1u << 0,     // never integrated; still exerts contact forces (a rigid obstacle)
  kRemoved = 1u << 1,   // left the domain; ignored everywhere
  kNoRotation = 1u << 2, // translational only (rotations locked)
  kClumpMember = 1u << 3, // moved by its clump (state/clump_state.h), not integrated on its own
  kAsleep = 1u << 4       // at rest and frozen (simulation.sleep); woken by what disturbs it
};

struct ParticleState {
  std::vector<Vec3> position;          // m, world frame
  std::vector<Vec3> velocity;          // m/s
  std::vector<Vec3> angular_velocity;  // rad/s
  std::vector<Vec3> force;             // N, total of the last force evaluation
  std::vector<Vec3> torque;            // N m
  std::vector<double> radius;          // m
  std::vector<double> mass;            // kg
  std::vector<double> inv_mass;        // 1/kg, 0 for fixed particles
  std::vector<double> inv_inertia;     // 1/(kg m^2), 0 for fixed or rotation-locked
  std::vector<MaterialId> material;
  std::vector<std::uint8_t> flags;
  std::vector<std::int64_t> id;

  std::size_t size() const { return position.size(); }

  // Appends one sphere; mass and inertia follow from radius and density (solid sphere).
  void add(const Vec3& x, double r, double density, MaterialId mat, std::int64_t particle_id,
           const Vec3& v = Vec3::Zero(), const Vec3& w = Vec3::Zero(), std::uint8_t flag = 0);

  void reserve(std::size_t n);

  // Re-derive inv_mass / inv_inertia after changing flags.
  void refresh_inverse(std::size_t i);

  // Reorders every field: the new particle k is the old order[k] (a permutation of 0..size-1).
  void permute(const std::vector<std::size_t>& order);

  bool active(std::size_t i) const { return (flags[i] & kRemoved) == 0; }
  bool moving(std::size_t i) const { return (flags[i] & (kRemoved | kFixed)) == 0; }
};

}  // namespace soil_dem
