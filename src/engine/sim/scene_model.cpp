// The compiled contact law of a scene, and phases: the model seen through overrides.
#include "soil_dem/sim/scene_model.h"

#include <algorithm>

#include "soil_dem/sim/phase.h"
#include "compiled_law.h"

namespace soil_dem {

namespace detail {

namespace {

using namespace contact;

template <class N, class C = NoCohesion>
LawVariant pick_tangential(bool friction, bool rolling) {
  if (rolling) return ContactLaw<N, CoulombTangential, SpringRolling, C>{};
  if (friction) return ContactLaw<N, CoulombTangential, NoRolling, C>{};
  return ContactLaw<N, NoTangential, NoRolling, C>{};
}

}  // namespace

LawVariant select_law(const PairTable& pairs) {
  const bool hertz = pairs.any_uses<HertzNormal>();
  const bool linear = pairs.any_uses<LinearNormal>() || pairs.any_uses<LudingNormal>();
  const bool friction = pairs.any_uses<CoulombTangential>();
  const bool rolling = pairs.any_uses<SpringRolling>();
  const bool luding = pairs.any_uses<LudingNormal>();
  const bool capillary = pairs.any_uses<LinearCapillary>();
  if (capillary && luding) return pick_tangential<CohesiveNormal, LinearCapillary>(friction, rolling);
  if (capillary) return pick_tangential<MixedNormal, LinearCapillary>(friction, rolling);
  if (luding) return pick_tangential<CohesiveNormal>(friction, rolling);
  if (hertz && linear) return pick_tangential<MixedNormal>(friction, rolling);
  if (linear) return pick_tangential<LinearNormal>(friction, rolling);
  return pick_tangential<HertzNormal>(friction, rolling);
}

}  // namespace detail

std::string SceneModel::law_name() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::name(); }, law->law);
}

int SceneModel::history_stride() const {
  return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kHistory; }, law->law);
}

Phase::Phase(const SceneModel& model, PhaseOverrides overrides)
    : overrides_(std::move(overrides)),
      model_pairs_(&model.pairs),
      gravity_(overrides_.gravity.value_or(model.gravity)),
      global_damping_(overrides_.global_damping.value_or(model.scene.simulation.global_damping)) {
  if (!overrides_.friction && !overrides_.friction_cap) return;
  own_pairs_ = model.pairs;
  PairTable& t = *own_pairs_;
  for (MaterialId a = 0; a < t.materials(); ++a)
    for (MaterialId b = 0; b < t.materials(); ++b) {
      double& mu = t.at(a, b).get<contact::CoulombTangential>().friction;
      if (overrides_.friction) mu = *overrides_.friction;
      if (overrides_.friction_cap) mu = std::min(mu, *overrides_.friction_cap);
    }
}

}  // namespace soil_dem
