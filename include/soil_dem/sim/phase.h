// Per-phase overrides of the model: what preparation stages change for a while (deposition with
// its own friction and held tools, radius expansion without gravity and with strong damping).
// The model stays as built; a phase is the model seen through its overrides, and every step and
// diagnostic is asked with one.
#pragma once

#include <optional>

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/core/types.h"

namespace soil_dem {

struct SceneModel;

struct PhaseOverrides {
  std::optional<double> friction;        // every pair's sliding friction (deposition.friction)
  std::optional<double> friction_cap;    // every pair's friction at most this (radius expansion)
  std::optional<Vec3> gravity;           // m/s^2
  std::optional<double> global_damping;  // Cundall's fraction, [0, 1)
  bool hold_tools = false;               // tools keep their pose (zero twist); drivers not asked
};

class Phase {
 public:
  Phase(const SceneModel& model, PhaseOverrides overrides = {});
  const PairTable& pairs() const { return own_pairs_ ? *own_pairs_ : *model_pairs_; }
  const Vec3& gravity() const { return gravity_; }
  double global_damping() const { return global_damping_; }
  bool hold_tools() const { return overrides_.hold_tools; }
  const PhaseOverrides& overrides() const { return overrides_; }

 private:
  PhaseOverrides overrides_;
  const PairTable* model_pairs_;
  std::optional<PairTable> own_pairs_;  // with a friction override
  Vec3 gravity_;
  double global_damping_;
};

}  // namespace soil_dem
