// The particle-tool pass beyond the contact geometry: evaluations that advance no time leave the
// tool's springs alone; the tool's work includes the power of its rolling-resistance couple; the
// sliding flag (hence wear) uses the Coulomb cap the law applied, with cohesion included.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/tool/tool_body.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

// Two coplanar triangles forming the square [-L, L]^2 at z = 0.
tool::TriangleMesh plate(double L) {
  tool::TriangleMesh m;
  m.vertices = {Vec3(-L, -L, 0), Vec3(L, -L, 0), Vec3(L, L, 0), Vec3(-L, L, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  return o;
}

scene::SceneConfig one_sphere(const scene::InteractionConfig& pair, Vec3 x, double r, Vec3 v, Vec3 g) {
  scene::SceneConfig s;
  s.source = "tool_pass_test";
  s.materials.push_back(test_scenes::material("sand", 2600.0, 1e8, 0.3));
  s.materials.push_back(test_scenes::material("steel", 7800.0, 2e11, 0.3));
  for (const char* other : {"sand", "steel"}) {
    scene::InteractionConfig ic = pair;
    ic.material_a = "sand";
    ic.material_b = other;
    s.interactions.push_back(ic);
  }
  s.domain.min = {-2, -2, -2};
  s.domain.max = {2, 2, 2};
  s.simulation.gravity = {g.x(), g.y(), g.z()};
  s.simulation.time_step.fraction_of_critical = 0.1;
  s.simulation.duration = 10;
  scene::ExplicitParticles ex;
  ex.material = "sand";
  scene::ExplicitSphere sp;
  sp.position = {x.x(), x.y(), x.z()};
  sp.radius = r;
  sp.velocity = {v.x(), v.y(), v.z()};
  ex.spheres.push_back(sp);
  s.particles.push_back(ex);
  return s;
}

ToolDriver still() {
  return [](double) { return ToolState{}; };
}

TEST(ToolPass, EvaluationsThatAdvanceNoTimeLeaveTheToolSpringsAsTheyAre) {
  // A sphere slides fast over a plate with a strong dashpot: its spring sits at the Coulomb cap,
  // where a dt = 0 evaluation used to reset it from the dashpot term.
  const double r = 0.005, rs = 0.002;
  const scene::InteractionConfig pair = test_scenes::hertz("sand", "steel", 0.2, 0.3);
  Simulation sim(one_sphere(pair, Vec3(0, 0, rs + r - 1e-8), r, Vec3(0.5, 0.2, 0), Vec3(0, 0, -9.81)),
                 one_thread());
  sim.add_tool(ToolBody("plate", plate(0.5), rs, 1), still());
  while (sim.time() < 0.01) sim.step();
  ASSERT_EQ(sim.tools()[0].contacts.size(), 1u);
  ASSERT_TRUE(sim.tools()[0].contacts[0].sliding);
  const std::vector<double> before = sim.tools()[0].contact_history;
  ASSERT_GT(std::abs(before[0]) + std::abs(before[1]) + std::abs(before[2]), 0.0);
  // Two evaluations that advance no time: a bed edit, and another tool added far away.
  sim.particles_edited();
  sim.add_tool(ToolBody("far", plate(0.01), rs, 1), [](double) {
    ToolState st;
    st.T_world_body.translation() = Vec3(1.5, 1.5, 1.5);
    return st;
  });
  const std::vector<double> after = sim.tools()[0].contact_history;
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(after[k], before[k]) << "history slot " << k;
}

TEST(ToolPass, ToolWorkIncludesThePowerOfTheRollingCouple) {
  // A plate turning about the x axis through the sphere's contact line tilts under a sphere held
  // by rolling resistance: the plate's couple on the sphere does work that must enter the tool's
  // work for the energy balance to close.
  const double r = 0.01, rs = 0.002;
  // The linear law: Mindlin's overlap-dependent k_t would move energy in and out of the spring
  // on its own and blur what this test looks at.
  scene::InteractionConfig pair = test_scenes::linear("sand", "steel", 1e5, 0.5, 0.8);
  pair.rolling_friction = 0.3;
  pair.rolling_damping = 0.3;
  Simulation sim(one_sphere(pair, Vec3(0, 0, rs + r - 1e-6), r, Vec3::Zero(), Vec3(0, 0, -9.81)),
                 one_thread());
  const double w = 2.0;  // rad/s
  sim.add_tool(ToolBody("plate", plate(0.2), rs, 1), [w](double t) {
    ToolState st;
    st.T_world_body.linear() = Eigen::AngleAxisd(w * t, Vec3::UnitX()).toRotationMatrix();
    st.w_world = Vec3(w, 0, 0);
    return st;
  });
  const EnergyReport e0 = sim.energies();
  double prev_friction = e0.friction_dissipation, min_step = 0, max_dev = 0;
  const double scale = sim.particles().mass[0] * 9.81 * r;  // J, the energies at stake
  while (sim.time() < 0.15) {
    sim.step();
    const EnergyReport e = sim.energies();
    min_step = std::min(min_step, e.friction_dissipation - prev_friction);
    prev_friction = e.friction_dissipation;
    max_dev = std::max(max_dev, std::abs(e.balance() - e0.balance()));
  }
  const EnergyReport e1 = sim.energies();
  ASSERT_EQ(sim.tools()[0].contacts.size(), 1u);
  // The sphere was carried round: the rolling couple did a share of the tool's work.
  EXPECT_GT(std::abs(e1.wall_work), 0.02 * scale);
  EXPECT_GT(sim.particles().angular_velocity[0].x(), 0.5 * w);
  // Slip work is booked per step with the spring's mean force (trapezoid), which can dip below
  // zero by round-off-sized amounts while the spring turns; a missing couple would show here as a
  // balance error of about 4e-2 of the scale (the couple did ~4e-5 J of the ~4.6e-5 J of work).
  EXPECT_GT(min_step, -1e-5 * scale) << "slip dissipation must not run backwards";
  EXPECT_LT(max_dev, 1e-3 * scale);
}

TEST(ToolPass, CohesiveContactsBelowTheirCapAreNotSliding) {
  // A Luding-cohesive sphere rolls down a plate tilted so that the rolling spring force 2/7 m g
  // sin(a) exceeds mu f_n but not the cap mu (f_n + k_c delta) that the law uses: it sticks at the
  // contact, so no time at the limit and no wear may be booked.
  const double r = 0.01, rs = 0.002, mu = 0.1;
  scene::InteractionConfig pair = test_scenes::linear("sand", "steel", 1e5, 0.3, mu);
  pair.cohesion.model = scene::CohesionModel::luding;
  pair.cohesion.unloading_stiffness = 5e5;
  pair.cohesion.cohesive_stiffness = 2e5;
  pair.cohesion.plastic_overlap_fraction = 0.05;
  const double tan_a = 5 * mu, g = 9.81;
  const Vec3 gravity = g * Vec3(tan_a, 0, -1).normalized();
  Simulation sim(one_sphere(pair, Vec3(-1.0, 0, rs + r - 1e-6), r, Vec3::Zero(), gravity), one_thread());
  sim.add_tool(ToolBody("plate", plate(1.5), rs, 1), still());
  sim.run_until(0.1);  // landing transient
  ASSERT_EQ(sim.tools()[0].contacts.size(), 1u);
  const double limit_time0 = sim.tools()[0].surface_load.time_at_limit[0] + sim.tools()[0].surface_load.time_at_limit[1];
  const double work0 = sim.tools()[0].surface_load.friction_work[0] + sim.tools()[0].surface_load.friction_work[1];
  const Vec3 x0 = sim.particles().position[0];
  int sticking_with_ft_above_mu_fn = 0;
  while (sim.time() < 0.4) {
    sim.step();
    const auto& tool = sim.tools()[0];
    ASSERT_EQ(tool.contacts.size(), 1u);
    const ToolContact& c = tool.contacts[0];
    EXPECT_FALSE(c.sliding) << "t = " << sim.time();
    const Vec3 f = c.force_world;  // the plate's normal is +z
    const double fn = f.z(), ft = std::hypot(f.x(), f.y());
    if (ft > 1.2 * mu * fn) ++sticking_with_ft_above_mu_fn;
  }
  const auto& load = sim.tools()[0].surface_load;
  EXPECT_GT((sim.particles().position[0] - x0).norm(), 0.05);  // it rolled
  EXPECT_GT(sticking_with_ft_above_mu_fn, 100);                // the case the old flag got wrong
  EXPECT_EQ(load.time_at_limit[0] + load.time_at_limit[1], limit_time0);
  EXPECT_EQ(load.friction_work[0] + load.friction_work[1], work0);
}

}  // namespace
}  // namespace soil_dem
