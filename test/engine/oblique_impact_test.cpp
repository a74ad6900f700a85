// Oblique impact of a sphere on a rigid plane with Coulomb friction, Hertz-Mindlin contact, free
// rotation and no gravity (the other half of Chung & Ooi's benchmark;
// Chung & Ooi 2011 in docs/references.md). Rigid-body theory with Coulomb friction (and Maw, Barber
// & Fawcett 1976 for the compliant contact): for tan(theta) > 3.5 mu (1 + e) the contact slides
// throughout and the tangential impulse is mu times the normal impulse; below it the contact
// sticks in part, the tangential impulse is smaller than mu J_n and the slip of the contact point
// is removed (or reversed). The impulses are measured from the sphere's velocity change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;

struct ObliqueResult {
  double j_n = 0;         // N s, normal impulse on the sphere (along +z)
  double j_t = 0;         // N s, tangential impulse (along x; negative: friction opposes slip)
  double spin = 0;        // rad/s, w_y after the impact
  double slip_in = 0;     // m/s, contact-point tangential velocity before
  double slip_out = 0;    // m/s, after
  double restitution = 0; // normal
  double mass = 0, inertia = 0, radius = 0;
  double energy_in = 0, energy_out = 0;  // J, kinetic
  // Steps in contact where the friction force on the sphere pointed along the forward slip (+x)
  // while the contact point was slipping forward, and the largest such f_x / (mu f_n).
  long forward_friction_steps = 0;
  double max_forward_friction = 0;
  double min_slip = 1e300;  // m/s, smallest contact-point slip seen during the contact
  double balance_in = 0, balance_out = 0;  // J, EnergyReport::balance() (constant if it closes)
  bool separated = false;
};

struct ObliqueCase {
  double restitution;
  double limit_fraction;  // tan(theta) / (3.5 mu (1 + e))
};

void PrintTo(const ObliqueCase& c, std::ostream* os) {
  *os << "e " << c.restitution << ", tan(theta) " << c.limit_fraction << " x 3.5 mu (1 + e)";
}

constexpr double kMu = 0.3;
constexpr double kSpeed = 1.0;    // m/s
constexpr double kRadius = 0.01;  // m

double tan_limit(double e) { return 3.5 * kMu * (1.0 + e); }

ObliqueResult run_oblique(const ObliqueCase& c) {
  const scene::MaterialConfig mat = ts::material("al_alloy", 2699, 7.0e10, 0.30);
  const scene::MaterialConfig wall = ts::rigid_wall_material();
  const double theta = std::atan(c.limit_fraction * tan_limit(c.restitution));
  const Vec3 v0(kSpeed * std::sin(theta), 0, -kSpeed * std::cos(theta));
  const double dt = 0.01 * ts::rayleigh_time(mat, kRadius);
  const double gap = 20.5 * -v0.z() * dt;
  scene::SceneConfig sc = ts::sphere_on_plane(mat, wall, ts::hertz(mat.name, wall.name, c.restitution, kMu),
                                              kRadius, v0, gap, Vec3::Zero(), Vec3(-1, -1, -1), Vec3(1, 1, 1));
  ts::set_dt(sc, dt);
  Simulation sim(sc);
  const auto& p = sim.particles();
  ObliqueResult r;
  r.mass = p.mass[0];
  r.radius = p.radius[0];
  r.inertia = 0.4 * r.mass * r.radius * r.radius;
  EXPECT_GT(p.inv_inertia[0], 0.0) << "rotation must be free";
  auto kinetic = [&] {
    return 0.5 * r.mass * p.velocity[0].squaredNorm() + 0.5 * r.inertia * p.angular_velocity[0].squaredNorm();
  };
  // Contact point at -R z: its velocity is v + w x (-R z), x component v_x - R w_y.
  auto slip = [&] { return p.velocity[0].x() - r.radius * p.angular_velocity[0].y(); };
  const Vec3 v_in = p.velocity[0];
  r.slip_in = slip();
  r.energy_in = kinetic();
  r.balance_in = sim.energies().balance();
  bool touched = false;
  for (long k = 0; k < 200000; ++k) {
    sim.step();
    const double overlap = p.radius[0] - p.position[0].z();
    if (overlap > 0) {
      touched = true;
      const Vec3 f = p.force[0];
      const double s = slip();
      r.min_slip = std::min(r.min_slip, s);
      if (s > 0 && f.x() > 0) {
        ++r.forward_friction_steps;
        if (f.z() > 0) r.max_forward_friction = std::max(r.max_forward_friction, f.x() / (kMu * f.z()));
      }
    }
    if (touched && overlap <= 0) {
      r.separated = true;
      break;
    }
  }
  const Vec3 v_out = p.velocity[0];
  r.j_n = r.mass * (v_out.z() - v_in.z());
  r.j_t = r.mass * (v_out.x() - v_in.x());
  r.spin = p.angular_velocity[0].y();
  r.slip_out = slip();
  r.restitution = v_out.z() / -v_in.z();
  r.energy_out = kinetic();
  r.balance_out = sim.energies().balance();
  return r;
}

std::string case_name(const ::testing::TestParamInfo<ObliqueCase>& i) {
  char b[64];
  std::snprintf(b, sizeof b, "e%02d_tan_x%03d", static_cast<int>(std::lround(i.param.restitution * 10)),
                static_cast<int>(std::lround(i.param.limit_fraction * 100)));
  return b;
}

void record(const ObliqueResult& r) {
  char b[200];
  std::snprintf(b, sizeof b,
                "Jt/(mu Jn) %.5f, I w/(R Jt) %.5f, slip %.4g -> %.4g m/s, e %.5f, forward friction"
                " steps %ld (max f_x/(mu f_n) %.3f), energy balance drift %.3g of KE",
                std::abs(r.j_t) / (kMu * r.j_n), r.inertia * r.spin / (r.radius * std::abs(r.j_t)),
                r.slip_in, r.slip_out, r.restitution, r.forward_friction_steps, r.max_forward_friction,
                (r.balance_out - r.balance_in) / r.energy_in);
  ::testing::Test::RecordProperty("result", b);
}

// Above the limit angle: gross sliding throughout the contact.
class ObliqueImpactSliding : public ::testing::TestWithParam<ObliqueCase> {};

TEST_P(ObliqueImpactSliding, TangentialImpulseIsMuTimesNormal) {
  const ObliqueCase& c = GetParam();
  const ObliqueResult r = run_oblique(c);
  record(r);
  ASSERT_TRUE(r.separated);
  ASSERT_GT(r.j_n, 0.0);
  EXPECT_LT(r.j_t, 0.0) << "friction opposes the slip";
  // Gross sliding: the contact point slips forward throughout, so Coulomb friction points
  // backward (-x) at every step, at mu f_n.
  EXPECT_GT(r.min_slip, 0.0);
  EXPECT_EQ(r.forward_friction_steps, 0)
      << "friction pushed the sphere along its slip; largest f_x / (mu f_n) = " << r.max_forward_friction;
  EXPECT_NEAR(std::abs(r.j_t) / (kMu * r.j_n), 1.0, 0.01);
  EXPECT_NEAR(r.restitution / c.restitution, 1.0, 0.01);
  // Angular momentum about the contact point: I dw = R |J_t| (the lever arm is R - delta/2).
  EXPECT_NEAR(r.inertia * r.spin / (r.radius * std::abs(r.j_t)), 1.0, 0.01);
  // Still slipping forward at separation, by exactly what the Coulomb impulse leaves:
  // slip_out = slip_in - (1/m + R^2/I) mu J_n = slip_in - 3.5 mu J_n / m.
  EXPECT_GT(r.slip_out, 0.0);
  const double predicted = r.slip_in - 3.5 * kMu * r.j_n / r.mass;
  EXPECT_NEAR(r.slip_out / predicted, 1.0, 0.01) << "slip " << r.slip_out << " vs " << predicted;
  EXPECT_LE(r.energy_out, r.energy_in * (1 + 1e-9));
  // Kinetic + elastic + dissipated is conserved: the slip work booked per step closes the
  // engine's energy balance (measured 2026-12-17: at most 7.1e-5 of the impact energy).
  EXPECT_NEAR(r.balance_out, r.balance_in, 2.5e-4 * r.energy_in) << "energy balance drift";
}

INSTANTIATE_TEST_SUITE_P(ObliqueImpact, ObliqueImpactSliding,
                         ::testing::Values(ObliqueCase{1.0, 1.2}, ObliqueCase{1.0, 2.0},
                                           ObliqueCase{1.0, 4.0}, ObliqueCase{0.7, 1.2},
                                           ObliqueCase{0.7, 3.0}),
                         case_name);

// Below the limit angle: the contact sticks for part of the impact.
class ObliqueImpactSticking : public ::testing::TestWithParam<ObliqueCase> {};

TEST_P(ObliqueImpactSticking, TangentialImpulseBelowCoulombLimit) {
  const ObliqueCase& c = GetParam();
  const ObliqueResult r = run_oblique(c);
  record(r);
  ASSERT_TRUE(r.separated);
  ASSERT_GT(r.j_n, 0.0);
  EXPECT_LT(r.j_t, 0.0) << "friction opposes the slip";
  EXPECT_LT(std::abs(r.j_t) / (kMu * r.j_n), 0.95);
  EXPECT_NEAR(r.restitution / c.restitution, 1.0, 0.01);
  EXPECT_NEAR(r.inertia * r.spin / (r.radius * std::abs(r.j_t)), 1.0, 0.01);
  EXPECT_GT(r.spin, 0.0) << "leaves spinning forward (top spin from the friction)";
  // Below the limit a full Coulomb impulse would reverse the slip (rigid theory: the contact
  // sticks and the sphere leaves rolling, slip 0). With Mindlin's tangential compliance the
  // stuck contact point oscillates elastically, so the slip may end reversed (MBF's negative
  // tangential restitution) or, at small angles, only reduced; it never grows.
  EXPECT_LT(r.slip_in - 3.5 * kMu * r.j_n / r.mass, 0.0) << "the case is below the limit angle";
  EXPECT_LT(std::abs(r.slip_out), r.slip_in);
  EXPECT_LE(r.energy_out, r.energy_in * (1 + 1e-9));
  // The incremental Mindlin spring with rescale books what the rescale takes, so the balance
  // closes here too (measured 2026-12-17: at most 2.6e-4 of the impact energy; the total form
  // f_t = k_t(delta) xi it replaced created 0.7 to 3 % of it while the overlap grew).
  EXPECT_NEAR(r.balance_out, r.balance_in, 1e-3 * r.energy_in) << "energy balance drift";
}

INSTANTIATE_TEST_SUITE_P(ObliqueImpact, ObliqueImpactSticking,
                         ::testing::Values(ObliqueCase{1.0, 0.1}, ObliqueCase{1.0, 0.3},
                                           ObliqueCase{1.0, 0.6}, ObliqueCase{0.7, 0.3}),
                         case_name);

}  // namespace
}  // namespace soil_dem
