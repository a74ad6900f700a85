// The contact-role registry: every role resolves its own parameters and says whether a pair uses
// it; the pair's description, its time-step springs and the compiled law are composed from the
// used roles alone; and the registry machinery composes a role it has never seen.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "soil_dem/contact/contact_law.h"
#include "soil_dem/contact/pair_params.h"
#include "soil_dem/contact/role_registry.h"
#include "soil_dem/sim/simulation.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

using namespace contact;

scene::SceneConfig two_materials() {
  scene::SceneConfig c;
  c.source = "role_registry_test";
  c.materials.push_back(test_scenes::material("sand", 2650.0, 1e8, 0.25));
  c.materials.push_back(test_scenes::material("steel", 7800.0, 2e11, 0.3));
  return c;
}

TEST(RoleRegistry, RowsAreUniqueAndCoverEveryKind) {
  const auto rows = role_rows();
  ASSERT_EQ(rows.size(), Registry::size);
  std::set<std::string> names;
  std::set<RoleKind> kinds;
  for (const RoleRow& r : rows) {
    EXPECT_TRUE(names.insert(r.name).second) << r.name;
    kinds.insert(r.kind);
    EXPECT_GE(r.history, 0);
  }
  for (RoleKind k : {RoleKind::normal, RoleKind::damping, RoleKind::tangential, RoleKind::rolling,
                     RoleKind::cohesion, RoleKind::bond})
    EXPECT_EQ(kinds.count(k), 1u) << role_kind_name(k);
  // The normal roles come first: the others' bounds read their springs.
  EXPECT_EQ(rows.front().kind, RoleKind::normal);
  EXPECT_EQ(Registry::index_of<LinearNormal>(), 0u);
  EXPECT_LT(Registry::index_of<LudingNormal>(), Registry::index_of<CoulombTangential>());
}

TEST(RoleRegistry, CompositionHistoryIsTheSumOfItsRoles) {
  using L = ContactLaw<LudingNormal, CoulombTangential, SpringRolling, LinearCapillary>;
  EXPECT_EQ(L::kHistory, LudingNormal::kHistory + CoulombTangential::kHistory + SpringRolling::kHistory +
                             LinearCapillary::kHistory);
  EXPECT_EQ(L::kRollingOffset, LudingNormal::kHistory + CoulombTangential::kHistory);
  EXPECT_EQ(L::name(), "LudingNormal + CoulombTangential + SpringRolling + LinearCapillary");
}

TEST(RoleRegistry, EachPairUsesTheRolesItsInteractionAsksFor) {
  scene::SceneConfig c = two_materials();
  c.interactions.push_back(test_scenes::hertz("sand", "sand", 0.5, 0.6, 0.1));
  scene::InteractionConfig tool = test_scenes::linear("sand", "steel", 1e6, 1.0, 0.0);
  tool.bond = scene::BondConfig{};
  tool.bond->gap = 1e-4;
  tool.bond->normal_stiffness = 1e9;
  tool.bond->shear_stiffness = 5e8;
  tool.bond->tensile_strength = 1e5;
  tool.bond->shear_strength = 2e5;
  c.interactions.push_back(tool);
  const PairTable t = build_pair_table(c);

  const PairParams& sand = t(0, 0);
  EXPECT_TRUE(sand.uses<HertzNormal>());
  EXPECT_TRUE(sand.uses<ViscousDamping>());
  EXPECT_TRUE(sand.uses<CoulombTangential>());
  EXPECT_TRUE(sand.uses<SpringRolling>());
  EXPECT_FALSE(sand.uses<LinearNormal>());
  EXPECT_FALSE(sand.uses<LudingNormal>());
  EXPECT_FALSE(sand.uses<LinearCapillary>());
  EXPECT_FALSE(sand.uses<ParallelBond>());
  EXPECT_NEAR(sand.get<HertzNormal>().e_star, test_scenes::e_star(c.materials[0], c.materials[0]),
              1e-9 * sand.get<HertzNormal>().e_star);
  EXPECT_DOUBLE_EQ(sand.get<CoulombTangential>().friction, 0.6);
  EXPECT_DOUBLE_EQ(sand.get<SpringRolling>().rolling_friction, 0.1);
  EXPECT_TRUE(sand.get<ViscousDamping>().no_tension);

  // Symmetric, elastic (e = 1: no damping role), frictionless, bonded.
  const PairParams& wall = t(1, 0);
  EXPECT_TRUE(wall.uses<LinearNormal>());
  EXPECT_FALSE(wall.uses<ViscousDamping>());
  EXPECT_FALSE(wall.uses<CoulombTangential>());
  EXPECT_TRUE(wall.uses<ParallelBond>());
  EXPECT_DOUBLE_EQ(wall.get<LinearNormal>().kn_const, 1e6);
  EXPECT_DOUBLE_EQ(wall.get<ParallelBond>().gap, 1e-4);
  EXPECT_TRUE(t.any_uses<ParallelBond>());
  EXPECT_FALSE(t.any_uses<LinearCapillary>());

  EXPECT_EQ(describe_pair(sand),
            "HertzNormal(E*=" + format_parameter(sand.get<HertzNormal>().e_star) + " Pa) + ViscousDamping(e=0.5, zeta=" +
                format_parameter(hertz_damping_ratio(0.5)) + ") + CoulombTangential(mu=0.6) + SpringRolling(mu_r=0.1)");
  EXPECT_EQ(describe_pair(wall),
            "LinearNormal(kn=1e+06 N/m) + ParallelBond(gap=0.0001 m, kn=1e+09 Pa/m, ks=5e+08 Pa/m, "
            "sigma_c=1e+05 Pa, tau_c=2e+05 Pa)");
}

TEST(RoleRegistry, LudingReplacesTheLinearSpringItIsDeclaredWith) {
  scene::SceneConfig c = two_materials();
  scene::InteractionConfig ic = test_scenes::linear("sand", "sand", 1e5, 0.5, 0.3);
  ic.cohesion.model = scene::CohesionModel::luding;
  ic.cohesion.unloading_stiffness = 4e5;
  ic.cohesion.cohesive_stiffness = 1e4;
  ic.cohesion.plastic_overlap_fraction = 0.05;
  c.interactions.push_back(ic);
  const PairParams& p = build_pair_table(c)(0, 0);
  EXPECT_TRUE(p.uses<LudingNormal>());
  EXPECT_FALSE(p.uses<LinearNormal>());
  EXPECT_DOUBLE_EQ(p.get<LudingNormal>().k1, 1e5);
  EXPECT_DOUBLE_EQ(p.get<LudingNormal>().kt, 2.0 / 7.0 * 1e5);

  // The time step sees the unloading branch, the stiffest mode, while the impact's duration is
  // that of the loading spring k1.
  const double m = 1e-3, v = 1.0;
  const ContactSprings s = contact_springs(p, m, 0.005, 0.01, v);
  EXPECT_DOUBLE_EQ(s.kn, 4e5);
  const double z = linear_damping_ratio(0.5);
  EXPECT_NEAR(s.contact_time, M_PI / (std::sqrt(1e5 / m) * std::sqrt(1 - z * z)), 1e-12 * s.contact_time);
  EXPECT_NEAR(s.impact_overlap, v * std::sqrt(m / 4e5), 1e-15);
  EXPECT_TRUE(s.tangential);
  EXPECT_NEAR(s.omega_tangential, std::sqrt(3.5 * 2.0 / 7.0 * 1e5 / m), 1e-9 * s.omega_tangential);
  EXPECT_FALSE(s.from_modulus);
}

TEST(RoleRegistry, TimeStepSpringsComeFromTheNormalRole) {
  scene::SceneConfig c = two_materials();
  c.interactions.push_back(test_scenes::hertz("sand", "sand", 0.8, 0.0));
  c.interactions.push_back(test_scenes::scaled_linear("sand", "steel", 0.8, 0.4));
  const PairTable t = build_pair_table(c);
  const double m = 2e-3, r_eff = 0.004, v = 3.0;

  // Hertz: the tangent stiffness at the head-on impact's peak overlap, and no tangential mode.
  const PairParams& h = t(0, 0);
  const double es = h.get<HertzNormal>().e_star;
  const double delta = std::pow(15.0 * m * v * v / (16.0 * es * std::sqrt(r_eff)), 0.4);
  const ContactSprings sh = contact_springs(h, m, r_eff, 2 * r_eff, v);
  EXPECT_NEAR(sh.kn, 2.0 * es * std::sqrt(r_eff * delta), 1e-12 * sh.kn);
  EXPECT_NEAR(sh.impact_overlap, delta, 1e-12 * delta);
  EXPECT_NEAR(sh.contact_time, 2.94 * delta / v, 1e-12 * sh.contact_time);
  EXPECT_FALSE(sh.tangential);
  EXPECT_TRUE(sh.speed_dependent);
  EXPECT_TRUE(sh.from_modulus);

  // Size-scaled linear: k = pi/2 E_pair r_scale, from the modulus but not from the speed.
  const PairParams& l = t(0, 1);
  const double e_pair = 2.0 / (1.0 / 1e8 + 1.0 / 2e11);
  const ContactSprings sl = contact_springs(l, m, r_eff, 0.01, v);
  EXPECT_NEAR(sl.kn, 0.5 * M_PI * e_pair * 0.01, 1e-12 * sl.kn);
  EXPECT_NEAR(sl.kt, 2.0 / 7.0 * sl.kn, 1e-12 * sl.kn);
  EXPECT_TRUE(sl.tangential);
  EXPECT_FALSE(sl.speed_dependent);
  EXPECT_TRUE(sl.from_modulus);
}

TEST(RoleRegistry, TheCompiledLawHasExactlyTheRolesTheScenesPairsUse) {
  scene::SceneConfig c = test_scenes::two_sphere_head_on(test_scenes::material("glass", 2500.0, 1e8, 0.3),
                                                         test_scenes::hertz("glass", "glass", 0.7, 0.0), 0.005,
                                                         1.0, 0.001);
  EXPECT_EQ(Simulation(c).contact_law_name(), "HertzNormal");
  c.interactions = {test_scenes::hertz("glass", "glass", 0.7, 0.5)};
  EXPECT_EQ(Simulation(c).contact_law_name(), "HertzNormal + CoulombTangential");
  c.interactions = {test_scenes::hertz("glass", "glass", 0.7, 0.5, 0.1)};
  EXPECT_EQ(Simulation(c).contact_law_name(), "HertzNormal + CoulombTangential + SpringRolling");
  // A capillary bridge without Luding's law carries no Luding history slot.
  scene::InteractionConfig wet = test_scenes::hertz("glass", "glass", 0.7, 0.5);
  wet.cohesion.model = scene::CohesionModel::capillary;
  wet.cohesion.max_force = 1e-3;
  wet.cohesion.rupture_distance = 1e-4;
  c.interactions = {wet};
  const Simulation capillary(c);
  EXPECT_EQ(capillary.contact_law_name(), "MixedNormal(Hertz|Linear) + CoulombTangential + LinearCapillary");
  EXPECT_EQ(capillary.neighbors().history_stride, CoulombTangential::kHistory);
}

// A role the engine does not have, registered in a list of its own: the machinery gives it its
// parameters, its index and its place in the walk, with nothing else to edit.
struct ConstantAdhesion {
  static constexpr RoleKind kKind = RoleKind::cohesion;
  static constexpr const char* kName = "ConstantAdhesion";
  static constexpr int kHistory = 0;
  struct Params {
    double force = 0;  // N
  };
  static bool resolve(const PairInputs& in, Params& p) {
    p.force = in.interaction.friction;  // any scene number will do for the test
    return p.force > 0;
  }
  static std::string describe(const Params& p) { return std::string(kName) + "(" + format_parameter(p.force) + " N)"; }
};

TEST(RoleRegistry, ANewRoleIsOneStructAndOneRow) {
  using Mine = RoleList<HertzNormal, ConstantAdhesion>;
  static_assert(Mine::size == 2);
  static_assert(Mine::contains<ConstantAdhesion> && !Mine::contains<LinearNormal>);
  static_assert(Mine::index_of<ConstantAdhesion>() == 1);
  Mine::ParamsTuple params;
  scene::SceneConfig c = two_materials();
  const scene::InteractionConfig ic = test_scenes::hertz("sand", "sand", 0.5, 0.25);
  const PairInputs in{ic, c.materials[0], c.materials[0]};
  std::string walk;
  Mine::for_each([&](auto tag) {
    using Role = typename decltype(tag)::type;
    auto& p = std::get<typename Role::Params>(params);
    if (Role::resolve(in, p)) walk += (walk.empty() ? "" : " + ") + Role::describe(p);
  });
  EXPECT_EQ(walk, HertzNormal::describe(std::get<HertzNormal::Params>(params)) + " + ConstantAdhesion(0.25 N)");
}

}  // namespace
}  // namespace soil_dem
