// The tangential and rolling springs turn with the pair's mean spin about the normal (Yade's
// ScGeom twist, LIGGGHTS' history rotation): a pair spinning together about its line of centres is
// at rest in the co-rotating frame, so its stretched spring must turn with it, keep its length,
// and give the force and torque of the still pair turned by the same angle.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "soil_dem/contact/contact_law.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/tool/tool_body.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;
using contact::ContactInput;

// The angle the kernel turns by in one step: the Cayley rotation by 2 atan(angle / 2).
double step_angle(double w_n, double dt) { return 2.0 * std::atan(0.5 * w_n * dt); }

Vec3 turned_about_x(const Vec3& v, double phi) {
  return Vec3(v.x(), std::cos(phi) * v.y() - std::sin(phi) * v.z(), std::sin(phi) * v.y() + std::cos(phi) * v.z());
}

template <class Law>
void kernel_turns_spring(const PairParams& p, double overlap) {
  ContactInput c{};
  c.n = Vec3::UnitX();
  c.overlap = overlap;
  c.r_eff = c.r_scale = 0.005;
  c.m_eff = 1e-3;
  c.inertia_eff = 1e-8;
  c.v_rel = Vec3::Zero();  // pure spin about n: the contact points move together
  c.w_rel = Vec3::Zero();
  const double w = 40.0, dt = 1e-5;
  c.w_mean = Vec3(w, 0, 0);
  c.dt = dt;
  std::vector<double> h(Law::kHistory, 0.0);
  const double xi0 = 1e-7;  // m, well inside the Coulomb cone
  h[Law::kTangentialOffset + 1] = xi0;
  if constexpr (Law::kHasRolling) h[Law::kRollingOffset + 2] = 0.5 * xi0;
  // The still pair's force and torque, once, without advancing anything.
  std::vector<double> h_still = h;
  ContactInput still = c;
  still.dt = 0;
  const auto out0 = Law::template evaluate<false>(p, still, h_still.data());
  ASSERT_GT(out0.tangential.norm(), 0.0);
  double phi = 0;
  for (int k = 1; k <= 2000; ++k) {
    const auto out = Law::template evaluate<true>(p, c, h.data());
    phi += step_angle(w, dt);
    const Vec3 xi(h[Law::kTangentialOffset], h[Law::kTangentialOffset + 1], h[Law::kTangentialOffset + 2]);
    ASSERT_NEAR(xi.norm(), xi0, 1e-12 * xi0) << "step " << k;
    ASSERT_LT((xi - turned_about_x(Vec3(0, xi0, 0), phi)).norm(), 1e-12 * xi0) << "step " << k;
    ASSERT_LT((out.tangential - turned_about_x(out0.tangential, phi)).norm(), 1e-12 * out0.tangential.norm());
    ASSERT_LT((out.force_i - turned_about_x(out0.force_i, phi)).norm(), 1e-12 * out0.force_i.norm());
    if constexpr (Law::kHasRolling) {
      ASSERT_LT((out.rolling_torque_i - turned_about_x(out0.rolling_torque_i, phi)).norm(),
                1e-12 * out0.rolling_torque_i.norm());
    }
    // Nothing slides, no dashpot works, nothing is lost (the overlap is constant).
    ASSERT_EQ(out.friction_work, 0.0);
    ASSERT_EQ(out.tangential_damping_work, 0.0);
  }
  EXPECT_GT(phi, 0.7);  // 0.8 rad in all: a clear turn, the spring did not stay put
}

TEST(ContactTwist, KernelTurnsHertzSpringsWithThePair) {
  PairParams p;
  p.law = scene::NormalLaw::hertz;
  p.get<contact::HertzNormal>().e_star = 1e8;
  p.get<contact::HertzNormal>().g_star = 4e7;
  p.get<contact::CoulombTangential>().friction = 0.5;
  p.get<contact::SpringRolling>().rolling_friction = 0.2;
  kernel_turns_spring<contact::ContactLaw<contact::HertzNormal, contact::CoulombTangential, contact::SpringRolling>>(
      p, 1e-5);
}

TEST(ContactTwist, KernelTurnsLinearSpringWithThePair) {
  PairParams p;
  p.law = scene::NormalLaw::linear;
  p.get<contact::LinearNormal>().kn_const = 1e5;
  p.get<contact::LinearNormal>().kt_const = 3e4;
  p.get<contact::CoulombTangential>().friction = 0.5;
  kernel_turns_spring<contact::ContactLaw<contact::LinearNormal, contact::CoulombTangential, contact::NoRolling>>(
      p, 1e-5);
}

// In the engine: bodies held in place (inverse mass and inertia 1e-12, so their velocities and
// spins stay as prescribed to 1e-14; zero would make the particle pass skip their wall contacts)
// whose springs are first stretched by a spin about a tangent axis and then
// turned by spins about the normal. Each pass (pair, wall, tool) must turn its spring by
// 0.5 (w_i + w_j) . n per unit time.
struct Held {
  Simulation sim;
  explicit Held(const scene::SceneConfig& sc) : sim(sc, one()) {}
  static RunOptions one() {
    RunOptions o;
    o.threads = 1;
    return o;
  }
  void hold_all() {
    ParticleState& s = sim.mutable_particles();
    for (std::size_t i = 0; i < s.size(); ++i) {
      s.inv_mass[i] = 1e-12;
      s.inv_inertia[i] = 1e-12;
      s.velocity[i].setZero();
    }
  }
  void spin(std::size_t i, const Vec3& w) { sim.mutable_particles().angular_velocity[i] = w; }
};

scene::SceneConfig held_scene(bool wall) {
  const scene::MaterialConfig grain = ts::material("grain", 2600, 1e8, 0.3);
  scene::SceneConfig sc = ts::base_scene("twist", Vec3(-1, -1, -1), Vec3(1, 1, 1));
  sc.materials = {grain, ts::material("steel", 7800, 2e11, 0.3)};
  // No dashpots: with the held bodies' huge masses they would take the whole Coulomb limit.
  sc.interactions = {ts::hertz("grain", "grain", 1.0, 0.5), ts::hertz("grain", "steel", 1.0, 0.5)};
  scene::ExplicitParticles ex;
  ex.material = "grain";
  const double r = 0.01;
  if (wall) {
    ex.spheres = {ts::sphere(Vec3(0, 0, r - 2e-5), r)};  // on the plane z = 0, normal -z from the sphere
    sc.walls = {ts::plane_wall("floor", "steel", Vec3::Zero(), Vec3::UnitZ())};
  } else {
    ex.spheres = {ts::sphere(Vec3(0, 0, 0), r), ts::sphere(Vec3(2 * r - 4e-5, 0, 0), r)};
  }
  sc.particles = {ex};
  ts::set_dt(sc, 1e-6);
  // The held bodies' kinetic energy (1e12 kg) is not the scene's energy: keep the guard out.
  sc.simulation.blowup_factor = 1e300;
  sc.simulation.energy_growth_factor = 1e300;
  return sc;
}

Vec3 spring(const double* h) { return Vec3(h[0], h[1], h[2]); }

// Stretches the spring for 200 steps, then turns it for `steps` steps; returns the spring before
// and after the turn.
template <class Read>
std::pair<Vec3, Vec3> stretch_then_turn(Held& h, const Vec3& stretch_spin, const std::vector<Vec3>& turn_spins,
                                         long steps, Read read) {
  h.hold_all();
  h.spin(0, stretch_spin);
  for (int k = 0; k < 200; ++k) h.sim.step();
  const Vec3 before = read();
  for (std::size_t i = 0; i < turn_spins.size(); ++i) h.spin(i, turn_spins[i]);
  for (long k = 0; k < steps; ++k) h.sim.step();
  return {before, read()};
}

void expect_turned(const Vec3& before, const Vec3& after, const Vec3& n, double angle) {
  ASSERT_GT(before.norm(), 0.0) << "the spring was not stretched";
  EXPECT_NEAR(after.norm(), before.norm(), 1e-10 * before.norm());  // round-off of 20000 turns
  const Vec3 expected = std::cos(angle) * before + std::sin(angle) * n.cross(before);
  EXPECT_LT((after - expected).norm(), 1e-9 * before.norm())
      << "spring " << after.transpose() << ", expected " << expected.transpose();
}

TEST(ContactTwist, PairSpringTurnsWithTheMeanSpin) {
  const long steps = 20000;
  const double dt = 1e-6, w = 20.0;
  for (const auto& spins : {std::vector<Vec3>{Vec3(w, 0, 0), Vec3(w, 0, 0)},     // together
                            std::vector<Vec3>{Vec3(w, 0, 0), Vec3::Zero()}}) {    // one of them
    Held h(held_scene(false));
    const NeighborList& nl = h.sim.neighbors();
    ASSERT_EQ(nl.j.size(), 1u);
    const auto [before, after] =
        stretch_then_turn(h, Vec3(0, 0, 5.0), spins, steps, [&] { return spring(nl.history.data()); });
    const double w_n = 0.5 * (spins[0] + spins[1]).x();
    expect_turned(before, after, Vec3::UnitX(), steps * step_angle(w_n, dt));
    // The force on the held sphere turned with the spring, its length unchanged.
    const Vec3 f = h.sim.particles().force[0];
    EXPECT_NEAR(std::abs(f.dot(after.normalized())), Vec3(f.y(), f.z(), 0).norm(), 1e-9 * f.norm());
  }
}

TEST(ContactTwist, WallSpringTurnsWithHalfTheParticleSpin) {
  Held h(held_scene(true));
  const NeighborList& nl = h.sim.neighbors();
  ASSERT_EQ(nl.wall.size(), 1u);
  const long steps = 20000;
  const double w = 20.0;
  // The sphere's normal toward the wall is -z: the spin about it is -w_z.
  const auto [before, after] = stretch_then_turn(h, Vec3(5.0, 0, 0), {Vec3(0, 0, w)}, steps,
                                                 [&] { return spring(nl.wall_history.data()); });
  expect_turned(before, after, -Vec3::UnitZ(), steps * step_angle(-0.5 * w, 1e-6));
}

// A square plate at z = 0 whose diagonal edge passes 0.04 m from the body origin, so a sphere above
// the origin touches one triangle's face.
tool::TriangleMesh plate(double L) {
  tool::TriangleMesh m;
  const Vec3 o(0.02, -0.02, 0);
  m.vertices = {o + Vec3(-L, -L, 0), o + Vec3(L, -L, 0), o + Vec3(L, L, 0), o + Vec3(-L, L, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(ContactTwist, ToolSpringTurnsWithTheMeanOfParticleAndToolSpin) {
  scene::SceneConfig sc = held_scene(true);
  sc.walls.clear();
  const double rs = 0.002, r = 0.01;
  // The sphere sits on the plate's dilated surface z = rs, 20 um deep, straight above the tool
  // origin: the tool's spin about z moves no surface point under the contact.
  std::get<scene::ExplicitParticles>(sc.particles[0]).spheres = {ts::sphere(Vec3(0, 0, rs + r - 2e-5), r)};
  Held h(sc);
  const double w_tool = 30.0, w = 20.0;
  bool spinning = false;
  h.sim.add_tool(ToolBody("plate", plate(0.05), rs, 1), [&spinning, w_tool](double) {
    ToolState st;
    if (spinning) st.w_world = Vec3(0, 0, w_tool);
    return st;
  });
  const ToolBody& tool = h.sim.tools()[0];
  const long steps = 20000;
  h.hold_all();
  h.spin(0, Vec3(5.0, 0, 0));
  for (int k = 0; k < 200; ++k) h.sim.step();
  ASSERT_EQ(tool.contacts.size(), 1u);
  const Vec3 before = spring(tool.contact_history.data());
  spinning = true;
  h.spin(0, Vec3(0, 0, w));
  for (long k = 0; k < steps; ++k) h.sim.step();
  ASSERT_EQ(tool.contacts.size(), 1u);
  const Vec3 after = spring(tool.contact_history.data());
  // The driver is asked for the state of the step's end, so the first turning step already sees
  // the tool's spin.
  expect_turned(before, after, -Vec3::UnitZ(), steps * step_angle(-0.5 * (w + w_tool), 1e-6));
}

}  // namespace
}  // namespace soil_dem
