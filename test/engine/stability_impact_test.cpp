// Stability at the extremes, contacts (issue 15 section 4; docs/stability.md): Young's modulus
// 1e5 to 1e12 Pa and densities 100 to 20,000 kg/m^3, impacts at 50 m/s (linear and Hertz),
// friction 0 and 10, restitution 0.01 and 1.0, the time step at 0.5 to 1.1 of the critical step,
// and a particle crossing a tiny neighbour skin in one step. Each case stays physical (finite,
// energy bounded by the input, overlap below the stated fraction of the radius, restitution within
// 2 % of the input, no contact missed), or is refused or stopped with an error naming the limit.
// The printed figures are the ones docs/stability.md quotes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/scene/scene_loader.h"
#include "stability_helpers.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;
using namespace stability;
using scene::MaterialConfig;
using scene::SceneConfig;
using ::testing::HasSubstr;

const MaterialConfig kSteel = ts::material("steel", 7800, 2e11, 0.3);

// Head-on pair, contact after 20.5 steps of the engine's own time step.
SceneConfig head_on(const MaterialConfig& mat, const scene::InteractionConfig& law, double r, double speed,
                    double fraction = 0.2) {
  SceneConfig sc = ts::two_sphere_head_on(mat, law, r, speed, 0.0);
  ts::set_fraction_of_critical(sc, fraction);
  const double dt = Simulation(sc, one_thread()).dt();
  sc = ts::two_sphere_head_on(mat, law, r, speed, 20.5 * 2 * speed * dt);
  ts::set_fraction_of_critical(sc, fraction);
  return sc;
}

SceneConfig on_floor(const MaterialConfig& mat, const scene::InteractionConfig& law, double r, const Vec3& v,
                     double fraction = 0.2) {
  const MaterialConfig wall = ts::rigid_wall_material();
  scene::InteractionConfig wl = law;
  wl.material_b = wall.name;
  SceneConfig sc = ts::sphere_on_plane(mat, wall, wl, r, v, 0.0);
  ts::set_fraction_of_critical(sc, fraction);
  const double dt = Simulation(sc, one_thread()).dt();
  sc = ts::sphere_on_plane(mat, wall, wl, r, v, 20.5 * std::abs(v.z()) * dt);
  ts::set_fraction_of_critical(sc, fraction);
  return sc;
}

// ------------------------------------------------------------------------------------------
// Material extremes
// ------------------------------------------------------------------------------------------

TEST(StabilityMaterial, ModulusAndDensityExtremesGiveTheHertzImpact) {
  // 5 mm spheres head-on at 0.05 m/s each, e = 0.5, at 0.1 of the critical step. The speed keeps
  // the softest, heaviest pair (1e5 Pa, 20,000 kg/m^3) at a peak overlap of 0.16 R, inside
  // Hertz's small-strain range; the stiffest, lightest one is at 3e-5 R. The restitution's error
  // is first order in dt (the dashpot sees the half-step velocity of velocity Verlet): at the
  // default 0.2 it reaches 2.1 % for the softest pair (14 steps per contact), at 0.1 about 1 %.
  const double r = 0.005, speed = 0.05, e = 0.5;
  for (double youngs : {1e5, 1e7, 1e9, 1e12}) {
    for (double density : {100.0, 20000.0}) {
      const MaterialConfig mat = ts::material("grain", density, youngs, 0.3);
      SCOPED_TRACE("E " + std::to_string(youngs) + " Pa, rho " + std::to_string(density) + " kg/m^3");
      Simulation sim(head_on(mat, ts::hertz("grain", "grain", e), r, speed, 0.1), one_thread());
      const Impact m = measure(sim, pair_probe(), 100000);
      ASSERT_TRUE(m.record.finite);
      ASSERT_TRUE(m.separated) << m.record.error;
      const double elastic = hertz_peak_overlap(0.5 * ts::sphere_mass(mat, r), 2 * speed, ts::e_star(mat, mat), 0.5 * r);
      std::printf("[stability material] E %.0e Pa rho %5.0f: dt %.3g s, %ld contact steps, e %.5f (input %.2f), "
                  "peak overlap %.4g R (elastic Hertz %.4g R), energy excess %.2g\n",
                  youngs, density, sim.dt(), m.contact_steps, m.restitution, e, m.peak_overlap / r, elastic / r,
                  m.record.max_energy_excess);
      EXPECT_NEAR(m.restitution / e, 1.0, 0.02);
      // Damped: below the elastic peak, and not far below it at e = 0.5.
      EXPECT_LT(m.peak_overlap, 1.001 * elastic);
      EXPECT_GT(m.peak_overlap, 0.7 * elastic);
      EXPECT_LT(m.record.max_overlap, 0.2);
      EXPECT_LT(m.record.max_energy_excess, 1e-9);
      EXPECT_EQ(m.record.missed, 0);
    }
  }
}

// ------------------------------------------------------------------------------------------
// 50 m/s impacts
// ------------------------------------------------------------------------------------------

TEST(StabilityImpact, FiftyMetresPerSecondLinearAndHertzKeepTheirRestitution) {
  // Steel 5 mm spheres at 50 m/s each (pair: 100 m/s relative) and onto a rigid plane. The linear
  // stiffness is chosen for the same 4 % overlap as Hertz gives at 50 m/s on the plane.
  const double r = 0.005, v = 50.0, e = 0.9;
  const double m = ts::sphere_mass(kSteel, r);
  const double kn = m * v * v / std::pow(0.04 * r, 2);
  for (bool hertz : {false, true}) {
    for (bool pair : {true, false}) {
      SCOPED_TRACE(std::string(hertz ? "hertz" : "linear") + (pair ? " pair" : " plane"));
      const scene::InteractionConfig law =
          hertz ? ts::hertz("steel", "steel", e) : ts::linear("steel", "steel", kn, e);
      Simulation sim(pair ? head_on(kSteel, law, r, v) : on_floor(kSteel, law, r, Vec3(0, 0, -v)), one_thread());
      const Impact im = measure(sim, pair ? pair_probe() : floor_probe(), 100000);
      ASSERT_TRUE(im.record.finite);
      ASSERT_TRUE(im.separated) << im.record.error;
      std::printf("[stability 50 m/s] %s %s: dt %.3g s, %ld contact steps, e %.5f (input %.2f), peak overlap %.4g R, "
                  "energy excess %.2g\n",
                  hertz ? "hertz " : "linear", pair ? "pair " : "plane", sim.dt(), im.contact_steps, im.restitution, e,
                  im.peak_overlap / r, im.record.max_energy_excess);
      EXPECT_NEAR(im.restitution / e, 1.0, 0.02);
      EXPECT_LT(im.record.max_overlap, 0.1);
      EXPECT_LT(im.record.max_energy_excess, 1e-9);
      EXPECT_EQ(im.record.missed, 0);
    }
  }
}

TEST(StabilityImpact, FiftyMetresPerSecondIntoSoftGrainsIsNotSilent) {
  // Sand-like grains (1e7 Pa) at 50 m/s: Hertz would need an overlap of about 2.4 R, the linear
  // spring below 4 R; the spheres would pass through each other. The run must not report
  // a rebound as if it had been a collision.
  const MaterialConfig sand = ts::material("sand", 2600, 1e7, 0.3);
  const double r = 0.005, v = 50.0, e = 0.5;
  const double kn = 1e4;
  for (bool hertz : {false, true}) {
    for (bool pair : {true, false}) {
      SCOPED_TRACE(std::string(hertz ? "hertz" : "linear") + (pair ? " pair" : " plane"));
      const scene::InteractionConfig law = hertz ? ts::hertz("sand", "sand", e) : ts::linear("sand", "sand", kn, e);
      const SceneConfig sc = pair ? head_on(sand, law, r, v) : on_floor(sand, law, r, Vec3(0, 0, -v));
      ::testing::internal::CaptureStderr();
      Simulation sim(sc, one_thread());
      const std::string warnings = ::testing::internal::GetCapturedStderr();
      EXPECT_THAT(warnings, HasSubstr("too soft for these speeds"));  // said before the run
      const Impact im = measure(sim, pair ? pair_probe() : floor_probe(), 100000, false);
      std::printf("[stability soft 50 m/s] %s %s: after %ld steps, max overlap %.3g R%s; %s\n",
                  hertz ? "hertz " : "linear", pair ? "pair " : "plane", im.record.steps, im.record.max_overlap,
                  im.separated ? ", separated" : "", im.record.error.c_str());
      // Before this guard the pairs "rebounded" from overlaps of 1.8 R (linear) and 2.0 R (Hertz),
      // the spheres on the plane from 2.6 R and 1.0 R, the linear pair with e = 0.72 for 0.5.
      EXPECT_FALSE(im.separated);
      EXPECT_THAT(im.record.error, HasSubstr("runaway overlap"));
      EXPECT_THAT(im.record.error, HasSubstr("simulation.overlap_limit"));
      EXPECT_THAT(im.record.error, HasSubstr(pair ? "particles 0 and 1" : "wall 'floor'"));
      EXPECT_TRUE(im.record.finite);
      EXPECT_LE(im.record.max_overlap, 1.0);  // the last step that completed was still in range
    }
  }
}

// ------------------------------------------------------------------------------------------
// Restitution 0.01 and 1.0
// ------------------------------------------------------------------------------------------

TEST(StabilityRestitution, ExtremesOfTheInputAreMetWithinTwoPercent) {
  // e = 1: the default step (0.2 of critical). e = 0.01: the restitution's first-order error in dt
  // (the dashpot sees the half-step velocity) is amplified by |ln e| = 4.6, so the step must
  // resolve the contact finely: at the default step the measured e is 0.0016 (linear, 35 steps
  // per contact) and 0.0089 (Hertz, 513 steps); 0.002 and 0.02 of critical meet the 2 %.
  const MaterialConfig grain = ts::material("grain", 2600, 1e8, 0.3);
  const double r = 0.005, speed = 1.0;
  const double kn = 1e5;
  for (bool hertz : {false, true}) {
    for (double e : {0.01, 1.0}) {
      for (bool pair : {true, false}) {
        SCOPED_TRACE(std::string(hertz ? "hertz" : "linear") + (pair ? " pair" : " plane") + " e " + std::to_string(e));
        const scene::InteractionConfig law =
            hertz ? ts::hertz("grain", "grain", e) : ts::linear("grain", "grain", kn, e);
        const double fraction = e == 1.0 ? 0.2 : hertz ? 0.02 : 0.002;
        Simulation sim(pair ? head_on(grain, law, r, speed, fraction)
                            : on_floor(grain, law, r, Vec3(0, 0, -speed), fraction),
                       one_thread());
        const Impact im = measure(sim, pair ? pair_probe() : floor_probe(), 100000, false);
        ASSERT_TRUE(im.record.finite);
        ASSERT_TRUE(im.separated) << im.record.error;
        std::printf("[stability restitution] %s %s e %.2f at %.3g of critical: %ld contact steps, measured %.5f, "
                    "energy excess in contact %.2g, after %.2g\n",
                    hertz ? "hertz " : "linear", pair ? "pair " : "plane", e, fraction, im.contact_steps,
                    im.restitution, im.record.max_energy_excess, im.record.final_energy_excess);
        EXPECT_NEAR(im.restitution / e, 1.0, 0.02);
        // In contact the integrator's energy (kinetic + elastic) fluctuates by O((omega dt)^2):
        // 0.6 % at 13 steps per elastic Hertz contact. After it none is made.
        EXPECT_LT(im.record.max_energy_excess, 0.01);
        EXPECT_LT(im.record.final_energy_excess, 1e-9);
        EXPECT_LT(im.record.max_overlap, 0.1);
      }
    }
  }
}

// ------------------------------------------------------------------------------------------
// Friction 0 and 10
// ------------------------------------------------------------------------------------------

TEST(StabilityFriction, ZeroAndTenOnAnObliqueImpact) {
  // A sphere hits the plane at 45 degrees. Without friction its tangential velocity and spin do
  // not change at all; with mu = 10 it sticks. Either way the contact forces act through the
  // contact point or the centre, so the angular momentum about the contact point,
  // m v_x arm + I w_y with the lever arm r - delta/2, is kept, and no energy is made.
  const MaterialConfig grain = ts::material("grain", 2600, 1e8, 0.3);
  const double r = 0.005, e = 0.5;
  const Vec3 v0(1.0, 0, -1.0);
  for (double mu : {0.0, 10.0}) {
    SCOPED_TRACE("mu " + std::to_string(mu));
    Simulation sim(on_floor(grain, ts::hertz("grain", "grain", e, mu), r, v0), one_thread());
    const double mass = sim.particles().mass[0], inertia = 0.4 * mass * r * r;
    const Impact im = measure(sim, floor_probe(), 100000);
    ASSERT_TRUE(im.record.finite);
    ASSERT_TRUE(im.separated) << im.record.error;
    const Vec3 v = sim.particles().velocity[0], w = sim.particles().angular_velocity[0];
    const double l0 = mass * v0.x() * r, l1 = mass * v.x() * r + inertia * w.y();
    std::printf("[stability friction] mu %4.1f: normal e %.5f, v_x %.5f m/s (from %.1f), w_y %.4g rad/s, "
                "contact-point slip %.4g m/s, L about the contact point %.6g -> %.6g, energy excess %.2g\n",
                mu, im.restitution, v.x(), v0.x(), w.y(), v.x() - w.y() * r, l0, l1, im.record.max_energy_excess);
    EXPECT_NEAR(im.restitution / e, 1.0, 0.02);
    EXPECT_LT(im.record.max_energy_excess, 1e-9);
    // Kept up to the lever arm's change r - delta/2 while in contact: 0.11 % measured at mu = 10.
    EXPECT_NEAR(l1 / l0, 1.0, 3e-3);
    if (mu == 0.0) {
      EXPECT_EQ(v.x(), v0.x());
      EXPECT_EQ(w.norm(), 0.0);
    } else {
      // Stuck: the tangential velocity dropped to near the rolling value 5/7 v_x0 (the Mindlin
      // spring gives some of it back) and the sphere leaves rolling (w_y > 0 for motion along +x)
      // with little slip at the contact point.
      EXPECT_LT(v.x(), v0.x());
      EXPECT_GT(v.x(), 0.5 * v0.x());
      EXPECT_GT(w.y(), 0.0);
      EXPECT_LT(std::abs(v.x() - w.y() * r), 0.1 * v0.x());
    }
  }
}

// ------------------------------------------------------------------------------------------
// The time step at 0.5, 0.9, 1.0 and 1.1 of the critical step
// ------------------------------------------------------------------------------------------

// A pre-compressed lattice in a closed box (spacing 1.98 r: every neighbour pair overlaps by 1 %
// of the diameter), linear springs, e = 1, no friction, no gravity: the springs push from step 1
// and keep every contact loaded, the hardest case for the integrator.
SceneConfig compressed_lattice(double kn, int n = 4) {
  const double r = 0.005, spacing = 1.98 * r;
  SceneConfig c = ts::base_scene("compressed_lattice", Vec3::Constant(-0.01), Vec3::Constant(n * spacing + 0.01));
  c.source = "stability_lattice.yaml";
  c.materials = {ts::material("grain", 2600, 1e8, 0.3)};
  c.interactions = {ts::linear("grain", "grain", kn, 1.0)};
  scene::LatticeParticles lat;
  lat.material = "grain";
  lat.radius = r;
  lat.spacing = spacing;
  lat.counts = std::array<int, 3>{n, n, n};
  lat.region = {{0, 0, 0}, {n * spacing, n * spacing, n * spacing}};
  c.particles = {lat};
  scene::WallConfig box;
  box.name = "box";
  box.material = "grain";
  box.geometry = scene::BoxWall{{-0.01 * r, -0.01 * r, -0.01 * r},
                                {n * spacing + 0.01 * r, n * spacing + 0.01 * r, n * spacing + 0.01 * r},
                                {}};
  c.walls = {box};
  return c;
}

TEST(StabilityTimeStep, FractionsOfTheCriticalStepAreAllowedOrRefusedAsDocumented) {
  // The reported critical step is the one-contact limit 2/omega (m* = m/2; the linear law has no
  // Rayleigh term). A single impact is stable up to it and beyond; a loaded packing is not: its
  // stiffest mode is faster than one contact's. Allowed steps must then stop with the blow-up
  // diagnostic (per 100 steps, or the slow-growth guard since the start), never run on with
  // energy made from nothing; above 1.0 the step is refused unless allow_unstable.
  const double kn = 1e5;
  SceneConfig base = compressed_lattice(kn);
  const double critical = Simulation(base, one_thread()).time_step().critical;
  const double m = base.materials[0].density * 4.0 / 3.0 * M_PI * std::pow(0.005, 3);
  EXPECT_NEAR(critical / (2.0 / std::sqrt(kn / (0.5 * m))), 1.0, 1e-12);
  const MaterialConfig grain = base.materials[0];
  for (double f : {0.2, 0.5, 0.9, 1.0, 1.1}) {
    for (bool allow : {false, true}) {
      if (f <= 1.0 && allow) continue;
      SCOPED_TRACE("dt " + std::to_string(f) + " of critical" + (allow ? ", allow_unstable" : ""));
      SceneConfig c = base;
      ts::set_dt(c, f * critical);
      c.simulation.time_step.allow_unstable = allow;
      if (f > 1.0 && !allow) {
        try {
          Simulation sim(c, one_thread());
          FAIL() << "dt above the critical step accepted";
        } catch (const Error& ex) {
          const std::string msg = ex.what();
          std::printf("[stability dt] %.1f x critical: refused: %s\n", f, msg.c_str());
          EXPECT_THAT(msg, HasSubstr("above the critical step"));
          EXPECT_THAT(msg, HasSubstr("2/omega"));  // what sets the limit
          EXPECT_THAT(msg, HasSubstr("allow_unstable"));
        }
        continue;
      }
      // One elastic linear impact at this step (same spheres, same spring), then 200 steps of
      // free flight: an impact that made energy must be stopped by the slow-growth guard.
      SceneConfig one = head_on(grain, ts::linear("grain", "grain", kn, 1.0), 0.005, 0.5);
      ts::set_dt(one, f * critical);
      one.simulation.time_step.allow_unstable = allow;
      ::testing::internal::CaptureStderr();
      Simulation single(one, one_thread());
      const std::string warnings = ::testing::internal::GetCapturedStderr();
      const Impact im = measure(single, pair_probe(), 10000, false);
      ASSERT_TRUE(im.separated) << im.record.error;
      const CheckedRun after = run_checked(single, 200, false);

      Simulation sim(c, one_thread());
      EXPECT_EQ(sim.time_step().unstable, f > 1.0);
      const CheckedRun rec = run_checked(sim, 6000, false);
      const std::string& error = rec.error;
      std::printf("[stability dt] %.1f x critical%s: single impact e %.4f (%ld contact steps)%s%s; lattice: %ld "
                  "steps, energy excess %.3g, max overlap %.3g R%s%s\n",
                  f, allow ? " (allow_unstable)" : "", im.restitution, im.contact_steps,
                  after.error.empty() ? "" : ", then stopped: ", after.error.substr(0, 60).c_str(), sim.step_count(),
                  rec.max_energy_excess, rec.max_overlap, error.empty() ? "" : "; stopped: ", error.c_str());
      EXPECT_TRUE(rec.finite);
      if (f <= 0.5) {
        // Three or more steps per contact: the elastic impact keeps its energy.
        EXPECT_NEAR(im.restitution, 1.0, 0.01);
        EXPECT_EQ(after.error, "");
        EXPECT_EQ(warnings.find("steps"), std::string::npos) << warnings;
      } else {
        // Stable for one contact but resolved by under two steps: a wrong rebound (0.45 at 0.9,
        // 2.6 at 1.0, 0.32 at 1.1), said before the run, and stopped if it made energy.
        EXPECT_THAT(warnings, HasSubstr("resolves the shortest contact"));
        EXPECT_GT(std::abs(im.restitution - 1.0), 0.05);
        if (im.restitution > 1.0) {
          EXPECT_THAT(after.error, HasSubstr("slow energy growth"));
        }
      }
      if (f == 0.2) {
        EXPECT_EQ(error, "");
        EXPECT_LT(rec.max_energy_excess, 0.02);
      } else {
        // Unstable for the packing: stopped by a guard naming the energy, the slow-growth one at
        // 0.5 (at step 4300, energy 2.2 times the start), the per-100-step one above (in 4 to 10
        // steps). Before the slow-growth guard, 0.5 ran on to 3.3 times its energy in 6000 steps.
        EXPECT_THAT(error, HasSubstr("energy"));
        if (f == 0.5) {
          EXPECT_THAT(error, HasSubstr("slow energy growth"));
          EXPECT_LT(rec.max_energy_excess, 1.5);
        } else {
          EXPECT_LT(sim.step_count(), 20);
        }
      }
    }
  }
}

TEST(StabilityTimeStep, LoaderRefusesAFractionAboveOneEvenWithAllowUnstable) {
  const std::string yaml = R"(
name: dt_fraction
materials:
  - {name: ball, density: 2500, youngs_modulus: 1.0e8, poisson_ratio: 0.25}
interactions:
  - {materials: [ball, ball], normal: linear, normal_stiffness: 1.0e5, restitution: 0.7, friction: 0.0}
domain: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.1, 0.2]}
particles:
  - explicit:
      material: ball
      spheres:
        - {position: [0, 0, 0.0101], radius: 0.01, velocity: [0, 0, -1]}
simulation:
  gravity: [0, 0, 0]
  duration: 1.0e-3
  threads: 1
)";
  for (const char* allow : {"false", "true"}) {
    try {
      scene::parse_scene_text(yaml, "dt.yaml",
                              {"simulation.time_step.fraction_of_critical=1.1",
                               std::string("simulation.time_step.allow_unstable=") + allow});
      FAIL() << "fraction_of_critical 1.1 accepted";
    } catch (const Error& ex) {
      const std::string msg = ex.what();
      std::printf("[stability dt] fraction_of_critical 1.1, allow_unstable %s: %s\n", allow, msg.c_str());
      EXPECT_THAT(msg, HasSubstr("simulation.time_step.fraction_of_critical"));
      EXPECT_THAT(msg, HasSubstr("(0, 1]"));
    }
  }
  EXPECT_NO_THROW(scene::parse_scene_text(yaml, "dt.yaml", {"simulation.time_step.fraction_of_critical=1.0"}));
}

// ------------------------------------------------------------------------------------------
// Crossing the skin in one step
// ------------------------------------------------------------------------------------------

TEST(StabilitySkin, ParticleCrossingATinySkinInOneStepStillMeetsItsPartner) {
  // Steel at 50 m/s each with a 0.1 micrometre skin: each step moves a sphere ~500 skins. The
  // list must be rebuilt every step the skin is used up and the collision must be the one a
  // generous skin gives, to the last digits; no touching pair may be absent from the list.
  const double r = 0.005, v = 50.0, e = 0.9;
  SceneConfig sc = head_on(kSteel, ts::hertz("steel", "steel", e), r, v);
  Simulation ref(sc, one_thread());
  const Impact a = measure(ref, pair_probe(), 100000);
  sc.simulation.skin = 1e-7;
  Simulation tiny(sc, one_thread());
  const long builds0 = tiny.neighbors().builds;
  const Impact b = measure(tiny, pair_probe(), 100000);
  const double per_step = v * tiny.dt();
  std::printf("[stability skin] skin %.3g m, %.3g m per step (%.0f skins): %ld builds in %ld steps, e %.6f "
              "(default skin %.3g m: e %.6f, %ld builds), missed contacts %ld\n",
              sc.simulation.skin, per_step, per_step / sc.simulation.skin, tiny.neighbors().builds - builds0,
              b.record.steps, b.restitution, ref.neighbors().skin, a.restitution, ref.neighbors().builds,
              b.record.missed);
  ASSERT_TRUE(a.separated);
  ASSERT_TRUE(b.separated);
  ASSERT_GT(per_step, 100 * sc.simulation.skin);
  EXPECT_EQ(b.record.missed, 0);
  EXPECT_EQ(tiny.neighbors().builds - builds0, b.record.steps);  // every step used the skin up
  EXPECT_NEAR(b.restitution, a.restitution, 1e-9);
  EXPECT_NEAR(b.peak_overlap / a.peak_overlap, 1.0, 1e-9);
  EXPECT_NEAR(b.restitution / e, 1.0, 0.02);
}

}  // namespace
}  // namespace soil_dem
