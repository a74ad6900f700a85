// Stability at the extremes, geometry (issue 15 section 4; docs/stability.md): a single particle,
// a particle exactly on a cell boundary, on a wall and in a corner, particles leaving the domain
// (also in mid-contact), a size ratio of 1:20 in one packing and a tool moving at 10 m/s into a
// bed. Each stays physical (finite, energy bounded by the energy put in, overlap below the stated
// fraction of the radius, no contact missed by the neighbour list) or stops with an error. The
// printed figures are the ones docs/stability.md quotes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/tool/tool_body.h"
#include "stability_helpers.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;
using namespace stability;
using scene::MaterialConfig;
using scene::SceneConfig;
using ::testing::HasSubstr;

const MaterialConfig kSand = ts::material("sand", 2600, 1e7, 0.3);

// ------------------------------------------------------------------------------------------
// A single particle
// ------------------------------------------------------------------------------------------

TEST(StabilityGeometry, SingleParticleFallsExactlyLeavesAndTheRunGoesOnEmpty) {
  // Velocity Verlet is exact for a constant force: z_n = z0 - g t_n^2 / 2 to round-off, and the
  // energy is conserved to round-off. It leaves through the floor of the domain (no walls), is
  // counted, and the empty scene keeps stepping.
  SceneConfig sc = ts::base_scene("single", Vec3(-0.1, -0.1, 0.0), Vec3(0.1, 0.1, 0.2), Vec3(0, 0, -9.81));
  sc.materials = {kSand};
  sc.interactions = {ts::hertz("sand", "sand", 0.5)};
  scene::ExplicitParticles ex;
  ex.material = "sand";
  ex.spheres = {ts::sphere(Vec3(0, 0, 0.1), 0.005)};
  sc.particles = {ex};
  Simulation sim(sc, one_thread());
  const double e0 = sim.energies().total();
  double worst_z = 0, worst_e = 0;
  long steps_inside = 0;
  while (sim.removed_particles() == 0 && sim.step_count() < 100000) {
    sim.step();
    if (sim.removed_particles() > 0) break;
    ++steps_inside;
    const double t = sim.time();
    worst_z = std::max(worst_z, std::abs(sim.particles().position[0].z() - (0.1 - 0.5 * 9.81 * t * t)));
    worst_e = std::max(worst_e, std::abs(sim.energies().total() / e0 - 1.0));
  }
  const double t_out = std::sqrt(2 * 0.1 / 9.81);
  std::printf("[stability single] dt %.3g s (%s): %ld steps inside, |z - exact| <= %.2g m, |E/E0 - 1| <= %.2g, "
              "left at t = %.6f s (exact %.6f s)\n",
              sim.dt(), sim.time_step().critical_source.c_str(), steps_inside, worst_z, worst_e, sim.time(), t_out);
  ASSERT_EQ(sim.removed_particles(), 1);
  EXPECT_LT(worst_z, 1e-12);
  EXPECT_LT(worst_e, 1e-12);
  EXPECT_NEAR(sim.time(), t_out, sim.dt());
  for (int s = 0; s < 100; ++s) sim.step();
  EXPECT_EQ(sim.removed_particles(), 1);
  EXPECT_FALSE(sim.particles().active(0));
  EXPECT_EQ(sim.energies().total(), 0.0);
  EXPECT_EQ(sim.contact_stats().contacts + sim.contact_stats().wall_contacts, 0);
}

// ------------------------------------------------------------------------------------------
// Exactly on a cell boundary
// ------------------------------------------------------------------------------------------

// The neighbour grid starts at the lowest particle and its cells are 2 r_max + skin wide
// (neighbor_list.cpp): an anchor sphere at the origin (lowest in x, y and z) makes every multiple
// of that width a cell boundary; the scene is one row of cells in y so that the grid is not
// coarsened (it holds at most max(64, 4 n) cells). Pair 0: sphere A (at rest) exactly on x = 4
// cells, B coming at it along +x across the boundary; pair 1: A on x = 7 cells, B coming along -y,
// along the boundary; pair 2: head-on along x with the contact point on x = 10 cells.
SceneConfig boundary_pairs(double skin, double speed) {
  const double r = 0.005, cell = 2.0 * r + skin;
  SceneConfig sc = ts::base_scene("cell_boundary", Vec3(-0.05, -0.05, -0.01), Vec3(0.2, 0.05, 0.01));
  sc.materials = {kSand};
  sc.interactions = {ts::hertz("sand", "sand", 0.5)};
  sc.simulation.skin = skin;
  scene::ExplicitParticles ex;
  ex.material = "sand";
  ex.spheres.push_back(ts::sphere(Vec3(0, 0, 0), r));  // the anchor: the grid's origin
  const double gap = 0.2 * r;
  ex.spheres.push_back(ts::sphere(Vec3(4 * cell, 0, 0), r));
  ex.spheres.push_back(ts::sphere(Vec3(4 * cell - 2 * r - gap, 0, 0), r, Vec3(speed, 0, 0)));
  ex.spheres.push_back(ts::sphere(Vec3(7 * cell, 0, 0), r));
  ex.spheres.push_back(ts::sphere(Vec3(7 * cell, 2 * r + gap, 0), r, Vec3(0, -speed, 0)));
  ex.spheres.push_back(ts::sphere(Vec3(10 * cell - r - 0.5 * gap, 0, 0), r, Vec3(0.5 * speed, 0, 0)));
  ex.spheres.push_back(ts::sphere(Vec3(10 * cell + r + 0.5 * gap, 0, 0), r, Vec3(-0.5 * speed, 0, 0)));
  sc.particles = {ex};
  return sc;
}

TEST(StabilityGeometry, ContactsExactlyOnCellBoundariesAreFoundAndMatchAFreePair) {
  const double speed = 1.0;
  for (double skin : {1e-3, 1e-12}) {
    SCOPED_TRACE("skin " + std::to_string(skin));
    Simulation sim(boundary_pairs(skin, speed), one_thread());
    // The boundaries are where the test put them: x / cell lands on an integer.
    const double cell = 2.0 * 0.005 + skin;
    EXPECT_DOUBLE_EQ(sim.particles().position[1].x() / cell, 4.0);
    const CheckedRun rec = run_checked(sim, 300, true);
    ASSERT_TRUE(rec.finite) << rec.error;
    const ParticleState& p = sim.particles();
    // Each pair rebounds as the same pair alone does (Hertz, e = 0.5, 1 m/s relative).
    SceneConfig lone = ts::two_sphere_head_on(kSand, ts::hertz("sand", "sand", 0.5), 0.005, 0.5 * speed, 0.001);
    lone.simulation.skin = skin;
    ts::set_dt(lone, sim.dt());
    Simulation ref(lone, one_thread());
    const Impact m = measure(ref, pair_probe(), 100000);
    ASSERT_TRUE(m.separated);
    const double e0 = (p.velocity[1] - p.velocity[2]).dot(Vec3::UnitX()) / speed;
    const double e1 = (p.velocity[4] - p.velocity[3]).dot(Vec3::UnitY()) / speed;
    const double e2 = (p.velocity[6] - p.velocity[5]).dot(Vec3::UnitX()) / speed;
    std::printf("[stability cell boundary] skin %.0e m: %ld builds in %ld steps, missed %ld, e across %.6f, along %.6f, "
                "contact on the boundary %.6f; the pair alone %.6f\n",
                skin, sim.neighbors().builds, rec.steps, rec.missed, e0, e1, e2, m.restitution);
    EXPECT_EQ(rec.missed, 0);
    for (double e : {e0, e1, e2}) EXPECT_NEAR(e, m.restitution, 1e-3);
    EXPECT_NEAR(m.restitution, 0.5, 0.02);
    EXPECT_EQ(p.velocity[0].norm(), 0.0);  // the anchor was never touched
    EXPECT_LT(rec.max_energy_excess, 1e-9);
  }
}

// ------------------------------------------------------------------------------------------
// On a wall, in a corner
// ------------------------------------------------------------------------------------------

TEST(StabilityGeometry, SphereStartingExactlyOnAWallSettlesToTheHertzStaticOverlap) {
  // Surface exactly on the plane (gap 0): no force at first, gravity brings it in. With e = 0.1
  // it settles to delta = (3 m g / (4 E* sqrt(R)))^(2/3) with the wall carrying m g.
  const double r = 0.005, g = 9.81;
  const MaterialConfig wall = ts::rigid_wall_material();
  SceneConfig sc = ts::sphere_on_plane(kSand, wall, ts::hertz("sand", wall.name, 0.1), r, Vec3::Zero(), 0.0,
                                       Vec3(0, 0, -g));
  Simulation sim(sc, one_thread());
  ASSERT_EQ(sim.particles().position[0].z(), r);
  const double m = sim.particles().mass[0];
  const double es = ts::e_star(kSand, wall);
  const double delta = std::pow(3 * m * g / (4 * es * std::sqrt(r)), 2.0 / 3.0);
  const CheckedRun rec = run_checked(sim, 4000, true);
  ASSERT_TRUE(rec.finite) << rec.error;
  const double overlap = r - sim.particles().position[0].z();
  std::printf("[stability wall] overlap %.6g m (Hertz static %.6g m, %.3g R), wall load %.6g N (m g %.6g N), "
              "max overlap %.3g R, energy excess %.2g\n",
              overlap, delta, delta / r, sim.walls()[0].normal_load(), m * g, rec.max_overlap, rec.max_energy_excess);
  EXPECT_NEAR(overlap / delta, 1.0, 0.01);
  EXPECT_NEAR(sim.walls()[0].normal_load() / (m * g), 1.0, 0.01);
  EXPECT_LT(rec.max_overlap, 2.5 * delta / r);  // the first fall overshoots to at most ~2 delta
  EXPECT_LT(rec.max_energy_excess, 1e-9);
}

SceneConfig corner_scene(const Vec3& x, const Vec3& v, const Vec3& gravity, double e) {
  const double side = 0.1;
  SceneConfig sc = ts::base_scene("corner", Vec3::Constant(-0.01), Vec3::Constant(side + 0.01), gravity);
  const MaterialConfig wall = ts::rigid_wall_material();
  sc.materials = {kSand, wall};
  sc.interactions = {ts::hertz("sand", "sand", e), ts::hertz("sand", wall.name, e)};
  scene::ExplicitParticles ex;
  ex.material = "sand";
  ex.spheres = {ts::sphere(x, 0.005, v)};
  sc.particles = {ex};
  scene::WallConfig box;
  box.name = "box";
  box.material = wall.name;
  box.geometry = scene::BoxWall{{0, 0, 0}, {side, side, side}, {}};
  sc.walls = {box};
  return sc;
}

TEST(StabilityGeometry, SphereInACornerTouchesAllThreeFacesAlike) {
  const double r = 0.005, g = 9.81, e = 0.5;
  // (a) Resting exactly in the corner, gravity along the diagonal: the three faces share the
  // weight equally, their overlaps agree, and their forces add up to m g.
  {
    const Vec3 gv = Vec3(-1, -1, -1).normalized() * g;
    Simulation sim(corner_scene(Vec3::Constant(r), Vec3::Zero(), gv, 0.1), one_thread());
    ASSERT_EQ(sim.neighbors().wall_start[1] - sim.neighbors().wall_start[0], 3u) << "faces listed for the sphere";
    const CheckedRun rec = run_checked(sim, 4000, false);
    ASSERT_TRUE(rec.finite) << rec.error;
    const Vec3 x = sim.particles().position[0];
    Vec3 sum = Vec3::Zero();
    for (const Wall& w : sim.walls()) sum += w.force;
    const double m = sim.particles().mass[0];
    std::printf("[stability corner] resting: overlaps %.6g %.6g %.6g m, wall force sum %.6g N (m g %.6g N), energy "
                "excess %.2g\n",
                r - x.x(), r - x.y(), r - x.z(), sum.norm(), m * g, rec.max_energy_excess);
    EXPECT_NEAR((r - x.x()) / (r - x.z()), 1.0, 1e-9);
    EXPECT_NEAR((r - x.y()) / (r - x.z()), 1.0, 1e-9);
    EXPECT_NEAR(sum.norm() / (m * g), 1.0, 0.01);
    EXPECT_NEAR(sum.normalized().dot(gv.normalized()), 1.0, 1e-9);
    EXPECT_LT(rec.max_energy_excess, 1e-9);
  }
  // (b) Thrown into the corner along the diagonal at 1 m/s: it meets the three faces in the same
  // step and leaves along the diagonal with the input restitution on each axis.
  {
    const Vec3 v0 = Vec3(-1, -1, -1).normalized();
    Simulation sim(corner_scene(Vec3::Constant(2 * r), v0, Vec3::Zero(), e), one_thread());
    const CheckedRun rec = run_checked(sim, 100000, true, [&](const Simulation& s) {
      return s.particles().velocity[0].dot(v0) < 0 && s.contact_stats().wall_contacts == 0;
    });
    ASSERT_TRUE(rec.finite) << rec.error;
    const Vec3 v = sim.particles().velocity[0];
    std::printf("[stability corner] thrown in: v after (%.6f, %.6f, %.6f) m/s, e %.5f, max overlap %.3g R\n", v.x(),
                v.y(), v.z(), -v.dot(v0), rec.max_overlap);
    EXPECT_NEAR(-v.dot(v0) / e, 1.0, 0.02);
    EXPECT_NEAR(v.normalized().dot(-v0), 1.0, 1e-12);
    EXPECT_EQ(rec.missed, 0);
    EXPECT_LT(rec.max_overlap, 0.1);
    EXPECT_LT(rec.max_energy_excess, 1e-9);
  }
}

// ------------------------------------------------------------------------------------------
// Leaving the domain
// ------------------------------------------------------------------------------------------

TEST(StabilityGeometry, ParticleLeavingInMidContactTakesItsContactAlong) {
  // A sphere at 1.5 m/s has just hit one at 0.5 m/s whose centre is 0.1 mm inside the +x face:
  // the leader is removed while the pair is in contact (about a fifth into a 1 ms impact). From
  // that step on the other feels nothing (no ghost force from a removed partner): its velocity
  // is constant until it leaves too. A third sphere crosses a corner of the domain at 50 m/s (two
  // faces in one step) and is counted once. Then the empty run goes on.
  const double r = 0.005;
  SceneConfig sc = ts::base_scene("leaving", Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.1));
  sc.materials = {kSand};
  sc.interactions = {ts::hertz("sand", "sand", 0.5, 0.5)};
  scene::ExplicitParticles ex;
  ex.material = "sand";
  ex.spheres = {ts::sphere(Vec3(0.1 - 0.02 * r, 0.05, 0.05), r, Vec3(0.5, 0, 0)),
                ts::sphere(Vec3(0.1 - 2.02 * r, 0.05, 0.05), r, Vec3(1.5, 0, 0)),
                ts::sphere(Vec3(0.07, 0.07, 0.02), r, Vec3(50, 50, 0))};
  sc.particles = {ex};
  Simulation sim(sc, one_thread());
  long removed_at = -1;
  bool in_contact_when_removed = false;
  Vec3 v_after = Vec3::Zero();
  bool constant = true;
  long corner_count = -1;  // removals counted in the step the corner sphere left
  while (sim.removed_particles() < 3 && sim.step_count() < 200000) {
    const bool in[3] = {sim.particles().active(0), sim.particles().active(1), sim.particles().active(2)};
    const long removed_before = sim.removed_particles();
    const bool touching = sim.contact_stats().contacts == 1;
    sim.step();
    if (in[2] && !sim.particles().active(2)) {
      corner_count = sim.removed_particles() - removed_before;
      EXPECT_EQ(sim.particles().active(0), in[0]);
      EXPECT_EQ(sim.particles().active(1), in[1]);
    }
    if (in[0] && !sim.particles().active(0)) {
      removed_at = sim.step_count();
      in_contact_when_removed = touching;
      v_after = sim.particles().velocity[1];
      continue;
    }
    if (removed_at > 0 && sim.particles().active(1) && sim.particles().velocity[1] != v_after) constant = false;
  }
  std::printf("[stability leaving] leader removed at step %ld (in contact: %d); partner's velocity after %.6f m/s, "
              "constant %d; corner crossing counted %ld; removed %ld\n",
              removed_at, in_contact_when_removed ? 1 : 0, v_after.x(), constant ? 1 : 0, corner_count,
              sim.removed_particles());
  ASSERT_GT(removed_at, 0);
  EXPECT_TRUE(in_contact_when_removed);
  EXPECT_TRUE(constant) << "a removed particle kept pushing its partner";
  EXPECT_EQ(corner_count, 1);
  EXPECT_EQ(sim.removed_particles(), 3);
  for (int s = 0; s < 50; ++s) sim.step();
  EXPECT_EQ(sim.removed_particles(), 3);
  EXPECT_EQ(sim.energies().total(), 0.0);
  // The partner was slowed by the part of the impact that happened, not stopped or reversed.
  EXPECT_GT(v_after.x(), 0.5);
  EXPECT_LT(v_after.x(), 1.5);
}

// ------------------------------------------------------------------------------------------
// Size ratio 1:20 in one packing
// ------------------------------------------------------------------------------------------

TEST(StabilityGeometry, SizeRatioOneToTwentyInOnePacking) {
  // A 20 mm sphere resting on the floor and 48 spheres of 1 mm rained onto it and around it: the
  // time step follows the small ones, every contact (small-big, small-small, small-floor) is
  // found, no small sphere sinks into the big one, and no energy is made.
  const double big = 0.02, small = 0.001, g = 9.81;
  const MaterialConfig wall = ts::rigid_wall_material();
  SceneConfig sc = ts::sphere_on_plane(kSand, wall, ts::hertz("sand", wall.name, 0.3, 0.5), big, Vec3::Zero(), 0.0,
                                       Vec3(0, 0, -g), Vec3(-0.04, -0.04, 0), Vec3(0.04, 0.04, 0.1));
  sc.interactions[1] = ts::hertz("sand", "sand", 0.3, 0.5);
  auto& ex = std::get<scene::ExplicitParticles>(sc.particles[0]);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 3; ++k)
        ex.spheres.push_back(ts::sphere(Vec3(-0.006 + 0.004 * i + 0.0003 * k, -0.006 + 0.004 * j, 2 * big + 0.002 + 0.0025 * k),
                                        small));
  Simulation sim(sc, one_thread());
  ASSERT_EQ(sim.particles().size(), 49u);
  EXPECT_THAT(sim.time_step().critical_source, HasSubstr("0.001 m"));
  long on_big = 0;  // most small spheres touching the big one at once
  const CheckedRun rec = run_checked(sim, 6000, true, [&](const Simulation& s) {
    const ParticleState& q = s.particles();
    long now = 0;
    for (std::size_t i = 1; i < q.size(); ++i)
      if (q.active(i) && (q.position[i] - q.position[0]).norm() < big + small) ++now;
    on_big = std::max(on_big, now);
    return false;
  });
  ASSERT_TRUE(rec.finite) << rec.error;
  const ParticleState& p = sim.particles();
  std::printf("[stability size ratio] 1:20, %ld steps of %.3g s: max overlap %.3g of the smaller radius, missed %ld, "
              "energy excess %.2g, up to %ld small spheres on the big one, big sphere overlap with the floor %.3g R\n",
              rec.steps, sim.dt(), rec.max_overlap, rec.missed, rec.max_energy_excess, on_big,
              (big - p.position[0].z()) / big);
  EXPECT_EQ(rec.missed, 0);
  EXPECT_LT(rec.max_overlap, 0.05);
  EXPECT_LT(rec.max_energy_excess, 1e-9);
  EXPECT_GT(on_big, 0) << "the small spheres should have reached the big one";
  EXPECT_LT(big - p.position[0].z(), 0.01 * big);
}

// ------------------------------------------------------------------------------------------
// A tool at 10 m/s into a bed
// ------------------------------------------------------------------------------------------

tool::TriangleMesh square_plate(double half) {  // x = 0, normal +x
  tool::TriangleMesh m;
  m.vertices = {Vec3(0, -half, -half), Vec3(0, half, -half), Vec3(0, half, half), Vec3(0, -half, half)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

struct ToolRun {
  CheckedRun rec;
  double plate_x = 0;
  long behind = 0;  // particles that crossed the plate
  double work = 0;  // J, of the tool on the bed
  std::string warnings;  // what the engine printed when it was set up
};

// A 5 x 5 x 3 lattice of 5 mm grains on a floor and a vertical plate pushed into it along +x at
// `speed` for 4 cm. `bound`: the tool speed the time step is told about (RunOptions).
ToolRun tool_into_bed(double youngs, double speed, double bound) {
  const double r = 0.005, spacing = 2.02 * r;
  MaterialConfig grain = ts::material("grain", 2600, youngs, 0.3);
  MaterialConfig steel = ts::material("steel", 7800, 2e11, 0.3);
  SceneConfig sc = ts::base_scene("tool_bed", Vec3(-0.1, -0.1, -0.01), Vec3(0.2, 0.2, 0.1), Vec3(0, 0, -9.81));
  sc.materials = {grain, steel};
  sc.interactions = {ts::hertz("grain", "grain", 0.5, 0.5), ts::hertz("grain", "steel", 0.5, 0.5)};
  scene::LatticeParticles lat;
  lat.material = "grain";
  lat.radius = r;
  lat.spacing = spacing;
  lat.counts = std::array<int, 3>{5, 5, 3};
  lat.region = {{0, 0, 0}, {5 * spacing, 5 * spacing, 3 * spacing}};
  sc.particles = {lat};
  sc.walls = {ts::plane_wall("floor", "steel", Vec3::Zero(), Vec3::UnitZ())};
  RunOptions o = one_thread();
  o.tool_speed_bound = bound;
  ::testing::internal::CaptureStderr();
  Simulation sim(sc, o);
  const std::string warnings = ::testing::internal::GetCapturedStderr();
  const double rs = 0.002, x0 = -r - rs - 0.001;
  const Vec3 centre(0, 2.5 * spacing, 0.04);
  sim.add_tool(ToolBody("plate", square_plate(0.04), rs, 1), [=](double t) {
    ToolState st;
    st.T_world_body.translation() = centre + Vec3(x0 + speed * t, 0, 0);
    st.v_world = Vec3(speed, 0, 0);
    return st;
  });
  ToolRun out;
  out.warnings = warnings;
  const double travel = 0.04;
  const long steps = static_cast<long>(std::ceil(travel / speed / sim.dt()));
  out.rec = run_checked(sim, steps, false);
  out.plate_x = sim.tools()[0].state().T_world_body.translation().x();
  const ParticleState& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.active(i) && p.position[i].x() < out.plate_x && std::abs(p.position[i].z() - centre.z()) < 0.04 &&
        std::abs(p.position[i].y() - centre.y()) < 0.04)
      ++out.behind;
  out.work = sim.energies().wall_work;
  std::printf("[stability tool] E %.0e Pa, %.0f m/s (bound told %.0f m/s): dt %.3g s, %ld steps, plate at %.4f m, "
              "tool work %.4g J, max overlap %.3g R, energy excess %.2g, behind the plate %ld%s%s\n",
              youngs, speed, bound, sim.dt(), out.rec.steps, out.plate_x, out.work, out.rec.max_overlap,
              out.rec.max_energy_excess, out.behind, out.rec.error.empty() ? "" : "; stopped: ", out.rec.error.c_str());
  return out;
}

TEST(StabilityTool, TenMetresPerSecondIntoABed) {
  // Stiff grains (1e9 Pa): physical, with the tool's speed known to the time step.
  const ToolRun stiff = tool_into_bed(1e9, 10.0, 10.0);
  ASSERT_TRUE(stiff.rec.finite);
  EXPECT_EQ(stiff.warnings, "");
  EXPECT_EQ(stiff.rec.error, "");
  EXPECT_GT(stiff.work, 0.0);
  EXPECT_LT(stiff.rec.max_energy_excess, 1e-6);
  EXPECT_LT(stiff.rec.max_overlap, 0.1);
  EXPECT_EQ(stiff.behind, 0);
  // The same with a live tool the time step was not told about (no bound): the step is set for
  // the grains at rest and the fall, and must still give a physical push or an error.
  const ToolRun live = tool_into_bed(1e9, 10.0, 0.0);
  ASSERT_TRUE(live.rec.finite);
  if (live.rec.error.empty()) {
    EXPECT_LT(live.rec.max_energy_excess, 1e-6);
    EXPECT_LT(live.rec.max_overlap, 0.1);
    EXPECT_EQ(live.behind, 0);
  }
  // Sand-like grains (1e7 Pa): a 10 m/s tool drives overlaps of half the radius (0.55 R measured),
  // beyond any contact law's range. Before the run the engine says so (the impact overlap at the
  // velocity scale), and the run either stays below the overlap guard and conserves energy, or
  // stops with it.
  const ToolRun soft = tool_into_bed(1e7, 10.0, 10.0);
  ASSERT_TRUE(soft.rec.finite);
  EXPECT_THAT(soft.warnings, HasSubstr("too soft for these speeds"));
  if (soft.rec.error.empty()) {
    EXPECT_LT(soft.rec.max_energy_excess, 1e-6);
    EXPECT_LT(soft.rec.max_overlap, 1.0);
    EXPECT_EQ(soft.behind, 0);
  } else {
    EXPECT_THAT(soft.rec.error, HasSubstr("runaway overlap"));
  }
}

}  // namespace
}  // namespace soil_dem
