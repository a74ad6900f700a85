#include "soil_dem/contact/pair_params.h"

#include "soil_dem/contact/contact_law.h"

#include <map>

namespace soil_dem {

PairTable build_pair_table(const scene::SceneConfig& scene) {
  const std::size_t n = scene.materials.size();
  PairTable table(n);
  std::map<std::string, MaterialId> ids;
  for (std::size_t i = 0; i < n; ++i) ids[scene.materials[i].name] = static_cast<MaterialId>(i);
  for (const auto& ic : scene.interactions) {
    const MaterialId a = ids.at(ic.material_a), b = ids.at(ic.material_b);
    const contact::PairInputs in{ic, scene.materials[a], scene.materials[b]};
    PairParams p;
    p.law = ic.normal;
    p.cohesion = ic.cohesion.model;
    contact::Registry::for_each([&](auto tag) {
      using Role = typename decltype(tag)::type;
      p.set_uses<Role>(Role::resolve(in, p.get<Role>()));
    });
    table.at(a, b) = p;
    table.at(b, a) = p;
  }
  return table;
}

ContactSprings contact_springs(const PairParams& p, double me, double r_eff, double r_scale, double v) {
  contact::SpringQuery q;
  q.m_eff = me;
  q.r_eff = r_eff;
  q.r_scale = r_scale;
  q.velocity_scale = v;
  q.damping_ratio = p.get<contact::ViscousDamping>().damping_ratio;
  ContactSprings s;
  contact::Registry::for_each([&](auto tag) {
    using Role = typename decltype(tag)::type;
    if (p.uses<Role>()) Role::bound(p.get<Role>(), q, s);
  });
  return s;
}

double normal_stiffness(const PairParams& p, double r_eff, double r_scale, double overlap) {
  contact::ContactInput c{};
  c.overlap = overlap;
  c.r_eff = r_eff;
  c.r_scale = r_scale;
  c.dt = 0;
  if (p.uses<contact::LudingNormal>()) {
    const double delta_max = overlap;  // at its largest yet: the loading branch
    return contact::LudingNormal::respond_const(p.get<contact::LudingNormal>(), c, &delta_max).stiffness;
  }
  return contact::MixedNormal::respond(p, c).stiffness;
}

std::string describe_pair(const PairParams& p) {
  std::string s;
  contact::Registry::for_each([&](auto tag) {
    using Role = typename decltype(tag)::type;
    if (!p.uses<Role>()) return;
    if (!s.empty()) s += " + ";
    s += Role::describe(p.get<Role>());
  });
  return s;
}

}  // namespace soil_dem
