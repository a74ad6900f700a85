// Normal impact benchmarks (Chung & Ooi 2011, cases 1-3; docs/references.md)
// and the linear laws against their own closed forms. Every case builds a SceneConfig, runs it
// through Simulation and records each step: contact duration (first overlap to separation, the
// crossings interpolated linearly between steps), peak overlap, peak normal force and the normal
// restitution (rebound / approach speed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <tuple>
#include <vector>

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/sim/simulation.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

namespace ts = test_scenes;
using scene::MaterialConfig;
using scene::SceneConfig;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ImpactMeasurement {
  double contact_time = 0;    // s
  double peak_overlap = 0;    // m
  double peak_force = 0;      // N
  double approach_speed = 0;  // m/s, before contact
  double rebound_speed = 0;   // m/s, after separation
  double restitution = 0;     // -
  long contact_steps = 0;
  bool separated = false;
};

// Observables of one binary collision, read from the simulation after each step.
struct ImpactProbe {
  std::function<double(const Simulation&)> overlap;   // m, signed: > 0 in contact
  std::function<double(const Simulation&)> force;     // N, magnitude of the normal force
  std::function<double(const Simulation&)> approach;  // m/s, relative normal approach speed
};

ImpactProbe two_sphere_probe() {
  return {[](const Simulation& s) {
            const auto& p = s.particles();
            return p.radius[0] + p.radius[1] - (p.position[1] - p.position[0]).norm();
          },
          [](const Simulation& s) {
            const auto& p = s.particles();
            const Vec3 n = (p.position[1] - p.position[0]).normalized();
            return std::abs(p.force[0].dot(n));
          },
          [](const Simulation& s) {
            const auto& p = s.particles();
            const Vec3 n = (p.position[1] - p.position[0]).normalized();
            return (p.velocity[0] - p.velocity[1]).dot(n);
          }};
}

ImpactProbe wall_probe() {  // plane z = 0, normal +z, wall 0
  return {[](const Simulation& s) { return s.particles().radius[0] - s.particles().position[0].z(); },
          [](const Simulation& s) { return std::abs(s.walls()[0].force.z()); },
          [](const Simulation& s) { return -s.particles().velocity[0].z(); }};
}

ImpactMeasurement measure_impact(Simulation& sim, const ImpactProbe& probe, long max_steps) {
  ImpactMeasurement m;
  m.approach_speed = probe.approach(sim);
  double prev_t = sim.time(), prev_d = probe.overlap(sim);
  EXPECT_LT(prev_d, 0.0) << "the bodies must start apart";
  double t_start = kNaN;
  for (long k = 0; k < max_steps; ++k) {
    sim.step();
    const double t = sim.time(), d = probe.overlap(sim);
    if (prev_d <= 0 && d > 0 && std::isnan(t_start)) {
      t_start = prev_t + (t - prev_t) * (-prev_d) / (d - prev_d);
    }
    if (d > 0) {
      ++m.contact_steps;
      m.peak_overlap = std::max(m.peak_overlap, d);
      m.peak_force = std::max(m.peak_force, probe.force(sim));
    }
    if (prev_d > 0 && d <= 0) {
      const double t_end = prev_t + (t - prev_t) * prev_d / (prev_d - d);
      m.contact_time = t_end - t_start;
      // The step that separated the bodies evaluated no contact force: velocities are final.
      m.rebound_speed = -probe.approach(sim);
      m.restitution = m.rebound_speed / m.approach_speed;
      m.separated = true;
      break;
    }
    prev_t = t;
    prev_d = d;
  }
  EXPECT_TRUE(m.separated) << "no separation within " << max_steps << " steps";
  return m;
}

// Asserts measured / expected = 1 within tol, and records both in the test's XML properties.
void expect_rel(double measured, double expected, double tol, const std::string& what) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.6g vs %.6g (ratio %.5f)", measured, expected, measured / expected);
  std::string key = what;
  for (char& ch : key) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
  ::testing::Test::RecordProperty(key, buf);
  EXPECT_NEAR(measured / expected, 1.0, tol)
      << what << ": measured " << measured << ", expected " << expected;
}

// ------------------------------------------------------------------------------------------
// Hertz: Chung & Ooi cases 1a, 1b, 2a, 2b, 3
// ------------------------------------------------------------------------------------------

struct HertzCase {
  std::string name;
  MaterialConfig material;
  bool pair;           // two identical spheres head-on; otherwise sphere on a rigid plane
  double radius;       // m
  double speed;        // m/s, of each sphere (pair) or of the sphere (plane)
  double restitution;  // input e
  double t_c;          // expected, s (NaN: not asserted)
  double delta_max;    // expected total overlap, m
  double f_max;        // expected, N
};

void PrintTo(const HertzCase& c, std::ostream* os) { *os << c.name; }

const MaterialConfig kGlass = ts::material("glass", 2800, 4.8e10, 0.20);
const MaterialConfig kLimestone = ts::material("limestone", 2500, 2.0e10, 0.25);
const MaterialConfig kAlAlloy = ts::material("al_alloy", 2699, 7.0e10, 0.30);
const MaterialConfig kMgAlloy = ts::material("mg_alloy", 1800, 4.0e10, 0.35);
const MaterialConfig kAlOxide = ts::material("al_oxide", 4000, 3.8e11, 0.23);
const MaterialConfig kCastIron = ts::material("cast_iron", 7000, 1.0e11, 0.25);

std::vector<HertzCase> hertz_cases() {
  std::vector<HertzCase> c = {
      {"1a_glass_pair", kGlass, true, 0.010, 10.0, 1.0, 40.3e-6, 274.1e-6, 10.70e3},
      {"1b_limestone_pair", kLimestone, true, 0.010, 10.0, 1.0, 54.2e-6, 368.3e-6, 7.11e3},
      {"2a_al_alloy_plane", kAlAlloy, false, 0.10, 0.2, 1.0, 731e-6, 49.72e-6, 11.37e3},
      {"2b_mg_alloy_plane", kMgAlloy, false, 0.10, 0.2, 1.0, 767e-6, 52.12e-6, 7.23e3},
  };
  for (const auto& [mat, f, d] : {std::tuple{kAlOxide, 615.0, 8.09e-6},
                                  std::tuple{kCastIron, 507.0, 17.19e-6}}) {
    for (double e : {1.0, 0.8, 0.6, 0.4, 0.2}) {
      const bool elastic = e == 1.0;
      c.push_back({"3_" + mat.name + "_e" + std::to_string(static_cast<int>(std::lround(e * 10))),
                   mat, false, 0.0025, 3.9, e, kNaN, elastic ? d : kNaN, elastic ? f : kNaN});
    }
  }
  return c;
}

class ImpactHertzChungOoi : public ::testing::TestWithParam<HertzCase> {};

TEST_P(ImpactHertzChungOoi, MatchesBenchmark) {
  const HertzCase& c = GetParam();
  const double dt = 0.01 * ts::rayleigh_time(c.material, c.radius);
  const double v_rel = c.pair ? 2.0 * c.speed : c.speed;
  // Contact after 20.5 steps: the first overlap falls mid-step, not on a rounding tie.
  const double gap = 20.5 * v_rel * dt;
  SceneConfig sc;
  if (c.pair) {
    sc = ts::two_sphere_head_on(c.material, ts::hertz(c.material.name, c.material.name, c.restitution),
                                c.radius, c.speed, gap);
  } else {
    const MaterialConfig wall = ts::rigid_wall_material();
    sc = ts::sphere_on_plane(c.material, wall, ts::hertz(c.material.name, wall.name, c.restitution),
                             c.radius, Vec3(0, 0, -c.speed), gap);
  }
  ts::set_dt(sc, dt);
  Simulation sim(sc);
  // The engine's Rayleigh time is the one the benchmark's dt refers to.
  ASSERT_NEAR(sim.time_step().rayleigh / ts::rayleigh_time(c.material, c.radius), 1.0, 1e-12);
  ASSERT_DOUBLE_EQ(sim.dt(), dt);

  const ImpactMeasurement m = measure_impact(sim, c.pair ? two_sphere_probe() : wall_probe(), 200000);
  ASSERT_TRUE(m.separated);
  EXPECT_GT(m.contact_steps, 100) << "time resolution of the contact";
  EXPECT_NEAR(m.approach_speed / v_rel, 1.0, 1e-12);

  // Closed-form elastic values from the inputs (reference note), as a second, unrounded target.
  const MaterialConfig other = c.pair ? c.material : ts::rigid_wall_material();
  const double es = ts::e_star(c.material, other);
  const double rs = c.pair ? 0.5 * c.radius : c.radius;
  const double ms = ts::sphere_mass(c.material, c.radius) * (c.pair ? 0.5 : 1.0);
  const double delta = std::pow(15.0 * ms * v_rel * v_rel / (16.0 * es * std::sqrt(rs)), 0.4);
  const double force = 4.0 / 3.0 * es * std::sqrt(rs) * std::pow(delta, 1.5);
  const double t_c = 2.9432 * delta / v_rel;  // 2 int_0^1 dx / sqrt(1 - x^2.5) = 2.9432

  if (!std::isnan(c.t_c)) expect_rel(m.contact_time, c.t_c, 0.01, "contact time (table)");
  if (!std::isnan(c.delta_max)) expect_rel(m.peak_overlap, c.delta_max, 0.01, "peak overlap (table)");
  if (!std::isnan(c.f_max)) expect_rel(m.peak_force, c.f_max, 0.01, "peak force (table)");
  if (c.restitution == 1.0) {
    expect_rel(m.contact_time, t_c, 0.01, "contact time (closed form)");
    expect_rel(m.peak_overlap, delta, 0.01, "peak overlap (closed form)");
    expect_rel(m.peak_force, force, 0.01, "peak force (closed form)");
  }
  expect_rel(m.restitution, c.restitution, 0.01, "restitution");
}

INSTANTIATE_TEST_SUITE_P(ImpactChungOoi, ImpactHertzChungOoi, ::testing::ValuesIn(hertz_cases()),
                         [](const ::testing::TestParamInfo<HertzCase>& i) { return i.param.name; });

// ------------------------------------------------------------------------------------------
// Linear spring-dashpot against the damped oscillator
// ------------------------------------------------------------------------------------------

// m x'' + c x' + k x = 0, x(0) = 0, x'(0) = v: contact time, restitution and the exact peaks of
// the overlap x and of the contact force k x + c x' (the latter found on a fine grid).
struct DampedOscillator {
  double t_c, restitution, delta_max, f_max;
};

DampedOscillator damped_oscillator(double k, double m, double zeta, double v) {
  const double w0 = std::sqrt(k / m), c = 2.0 * zeta * std::sqrt(m * k);
  const double a = c / (2.0 * m), wd = std::sqrt(w0 * w0 - a * a);
  DampedOscillator o;
  o.t_c = M_PI / wd;
  o.restitution = std::exp(-a * o.t_c);
  const double t_peak = std::atan2(wd, a) / wd;  // x'(t) = 0
  o.delta_max = v / wd * std::exp(-a * t_peak) * std::sin(wd * t_peak);
  o.f_max = 0;
  const int n = 400000;
  for (int i = 0; i <= n; ++i) {
    const double t = o.t_c * i / n;
    const double x = v / wd * std::exp(-a * t) * std::sin(wd * t);
    const double xd = v * std::exp(-a * t) * (std::cos(wd * t) - a / wd * std::sin(wd * t));
    o.f_max = std::max(o.f_max, k * x + c * xd);
  }
  return o;
}

struct LinearCase {
  bool pair;
  double restitution;
};

void PrintTo(const LinearCase& c, std::ostream* os) {
  *os << (c.pair ? "sphere-sphere" : "sphere-wall") << ", e " << c.restitution;
}

class ImpactLinearClosedForm : public ::testing::TestWithParam<LinearCase> {};

TEST_P(ImpactLinearClosedForm, MatchesDampedOscillator) {
  const LinearCase& c = GetParam();
  const MaterialConfig mat = ts::material("grain", 2600, 1e8, 0.3);
  const double r = 0.01, speed = 1.0, kn = 1e5;
  const double v_rel = c.pair ? 2.0 * speed : speed;
  const double m_eff = ts::sphere_mass(mat, r) * (c.pair ? 0.5 : 1.0);
  const double zeta = linear_damping_ratio(c.restitution);
  const DampedOscillator o = damped_oscillator(kn, m_eff, zeta, v_rel);
  const double dt = o.t_c / 2000.0;
  const double gap = 20.5 * v_rel * dt;
  SceneConfig sc;
  if (c.pair) {
    sc = ts::two_sphere_head_on(mat, ts::linear(mat.name, mat.name, kn, c.restitution), r, speed, gap);
  } else {
    const MaterialConfig wall = ts::rigid_wall_material();
    sc = ts::sphere_on_plane(mat, wall, ts::linear(mat.name, wall.name, kn, c.restitution), r,
                             Vec3(0, 0, -speed), gap);
  }
  ts::set_dt(sc, dt);
  Simulation sim(sc);
  const ImpactMeasurement m = measure_impact(sim, c.pair ? two_sphere_probe() : wall_probe(), 100000);
  ASSERT_TRUE(m.separated);
  // The restitution formula of the reference note, e = exp(-c t_c / 2 m*), is the input e.
  ASSERT_NEAR(o.restitution, c.restitution, 1e-9);
  expect_rel(m.contact_time, o.t_c, 0.01, "contact time");
  expect_rel(m.restitution, o.restitution, 0.01, "restitution");
  expect_rel(m.peak_overlap, o.delta_max, 0.01, "peak overlap");
  expect_rel(m.peak_force, o.f_max, 0.01, "peak force");
}

INSTANTIATE_TEST_SUITE_P(
    ImpactLinear, ImpactLinearClosedForm,
    ::testing::Values(LinearCase{true, 1.0}, LinearCase{true, 0.7}, LinearCase{true, 0.3},
                      LinearCase{false, 1.0}, LinearCase{false, 0.7}, LinearCase{false, 0.3}),
    [](const ::testing::TestParamInfo<LinearCase>& i) {
      return std::string(i.param.pair ? "pair" : "wall") + "_e" +
             std::to_string(static_cast<int>(std::lround(i.param.restitution * 10)));
    });

// ------------------------------------------------------------------------------------------
// Size-scaled linear law (Obermayr & Dressler n.d.; docs/references.md): k_n = pi/2 E r, so t_c is
// proportional to R
// ------------------------------------------------------------------------------------------

class ImpactScaledLinear : public ::testing::TestWithParam<bool> {};

TEST_P(ImpactScaledLinear, ContactTimeScalesWithRadius) {
  const bool pair = GetParam();
  const MaterialConfig mat = ts::material("grain", 2600, 1e7, 0.3);
  const double e = 0.5, speed = 0.5, r0 = 0.002;
  const double zeta = linear_damping_ratio(e);
  std::vector<ImpactMeasurement> ms;
  std::vector<DampedOscillator> os;
  for (double scale : {1.0, 10.0}) {
    SCOPED_TRACE("radius " + std::to_string(r0 * scale) + " m");
    const double r = r0 * scale;
    // k_n = pi/2 E r, r = 2 r1 r2 / (r1 + r2) = R for two equal spheres, r = R against a wall
    // (wall of the same material, so the pair modulus is E).
    const double kn = 0.5 * M_PI * mat.youngs_modulus * r;
    const double m_eff = ts::sphere_mass(mat, r) * (pair ? 0.5 : 1.0);
    const double v_rel = pair ? 2.0 * speed : speed;
    const DampedOscillator o = damped_oscillator(kn, m_eff, zeta, v_rel);
    const double dt = o.t_c / 2000.0;  // scales with R too: same steps per contact
    const double gap = 20.5 * v_rel * dt;
    SceneConfig sc = pair ? ts::two_sphere_head_on(mat, ts::scaled_linear(mat.name, mat.name, e), r, speed, gap)
                          : ts::sphere_on_plane(mat, mat, ts::scaled_linear(mat.name, mat.name, e), r,
                                                Vec3(0, 0, -speed), gap);
    ts::set_dt(sc, dt);
    Simulation sim(sc);
    const ImpactMeasurement m = measure_impact(sim, pair ? two_sphere_probe() : wall_probe(), 100000);
    ASSERT_TRUE(m.separated);
    expect_rel(m.contact_time, o.t_c, 0.01, "contact time");
    expect_rel(m.restitution, e, 0.01, "restitution");
    expect_rel(m.peak_overlap, o.delta_max, 0.01, "peak overlap");
    ms.push_back(m);
    os.push_back(o);
  }
  // Closed form: w0 = sqrt(k/m*) is proportional to 1/R, so t_c(10 R) = 10 t_c(R); the overlap
  // at a given speed scales the same way and the restitution does not change.
  EXPECT_NEAR(os[1].t_c / os[0].t_c, 10.0, 1e-9);
  expect_rel(ms[1].contact_time / ms[0].contact_time, 10.0, 0.01, "t_c(10 R) / t_c(R)");
  expect_rel(ms[1].peak_overlap / ms[0].peak_overlap, 10.0, 0.01, "delta_max(10 R) / delta_max(R)");
  expect_rel(ms[1].restitution, ms[0].restitution, 0.01, "restitution(10 R) / restitution(R)");
}

INSTANTIATE_TEST_SUITE_P(ImpactSeedZero, ImpactScaledLinear, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return std::string(i.param ? "pair" : "wall");
                         });

// ------------------------------------------------------------------------------------------
// The Hertz restitution map
// ------------------------------------------------------------------------------------------

// Independent integration of the dimensionless Hertz impact x'' = -max(0, x^1.5 + 2 sqrt(1.5) z x^0.25 x')
// (the engine clamps the Hertz normal force at zero; velocity Verlet with the velocity-dependent
// term iterated), to check hertz_restitution itself.
double reference_hertz_restitution(double zeta) {
  const double c = 2.0 * std::sqrt(1.5) * zeta, h = 1e-5;
  auto acc = [c](double x, double v) {
    const double xp = std::max(x, 0.0);
    return std::min(0.0, -xp * std::sqrt(xp) - c * std::sqrt(std::sqrt(xp)) * v);
  };
  double x = 0, v = 1, a = acc(x, v);
  for (long i = 0; i < 100000000; ++i) {
    const double vh = v + 0.5 * h * a;
    const double xn = x + h * vh;
    double vn = vh, an = a;
    for (int it = 0; it < 3; ++it) {
      an = acc(xn, vn);
      vn = vh + 0.5 * h * an;
    }
    if (i > 0 && xn <= 0) return -(v + (vn - v) * x / (x - xn));
    x = xn;
    v = vn;
    a = an;
  }
  return kNaN;
}

TEST(ImpactDampingMap, HertzMapInvertsHertzRestitution) {
  EXPECT_NEAR(hertz_restitution(0.0), 1.0, 1e-6);
  EXPECT_EQ(hertz_damping_ratio(1.0), 0.0);
  for (double e : {0.95, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1}) {
    SCOPED_TRACE("e = " + std::to_string(e));
    const double zeta = hertz_damping_ratio(e);
    EXPECT_GT(zeta, 0.0);
    EXPECT_NEAR(hertz_restitution(zeta), e, 1e-6);
  }
  for (double zeta : {0.05, 0.2, 0.5}) {
    SCOPED_TRACE("zeta = " + std::to_string(zeta));
    EXPECT_NEAR(hertz_restitution(zeta), reference_hertz_restitution(zeta), 1e-4);
  }
}

TEST(ImpactDampingMap, LinearMapIsWrongForHertz) {
  // The linear-spring formula inverts the linear law exactly ...
  for (double e : {0.9, 0.5, 0.2}) {
    const double zeta = linear_damping_ratio(e);
    EXPECT_NEAR(std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta)), e, 1e-12);
  }
  // ... but used with the Hertz law it misses the restitution by more than 1 % at e = 0.5:
  // this is why the engine maps e through hertz_damping_ratio for Hertz pairs.
  const double e = 0.5;
  const double with_linear_map = hertz_restitution(linear_damping_ratio(e));
  EXPECT_GT(std::abs(with_linear_map - e) / e, 0.01) << "restitution " << with_linear_map;
  EXPECT_GT(std::abs(hertz_damping_ratio(e) - linear_damping_ratio(e)) / linear_damping_ratio(e), 0.01);
}

}  // namespace
}  // namespace soil_dem
