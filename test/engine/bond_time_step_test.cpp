// Critical time step of a bonded pair against its largest eigenfrequency. The 12 x 12 stiffness
// matrix is built here from the bond's elastic energy (Potyondy & Cundall 2004: normal, shear at
// the bond centre, twist, bending) plus the contact's normal and tangential springs, by finite
// differences of that energy; it is checked column by column against the forces bond_pass()
// produces, and the generalized eigenproblem K v = w^2 M v is solved with Eigen's generalized
// solver (the engine takes another route). Then a run at 0.9 of the reported step keeps its
// energy bounded, and one at 1.2 times the true limit is refused, or blows up when allowed.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "soil_dem/contact/bonds.h"
#include "soil_dem/sim/simulation.h"
#include "test_scenes.h"

namespace soil_dem {
namespace {

using Mat12 = Eigen::Matrix<double, 12, 12>;
using Vec12 = Eigen::Matrix<double, 12, 1>;

constexpr double kR = 0.01;      // m, radius of the smaller sphere
constexpr double kRho = 2000;    // kg/m^3
constexpr double kKn = 1e10;     // Pa/m, bond normal stiffness
constexpr double kContact = 1e5; // N/m, contact normal spring (k_t = 2/7 of it)

struct Pair {
  double ri, rj, kn, ks, kc_n, kc_t;
  double lambda = 1;  // bond radius multiplier
  double mass(double r) const { return kRho * 4.0 / 3.0 * M_PI * r * r * r; }
  double inertia(double r) const { return 0.4 * mass(r) * r * r; }
  double bond_radius() const { return lambda * std::min(ri, rj); }
};

// Elastic energy of the pair for small displacements q = (u_i, theta_i, u_j, theta_j) from the
// bonded configuration (centres on x, surfaces touching, bond centre at the contact point).
double pair_energy(const Pair& p, const Vec12& q) {
  const Vec3 n = Vec3::UnitX();
  const Vec3 ui = q.segment<3>(0), ti = q.segment<3>(3), uj = q.segment<3>(6), tj = q.segment<3>(9);
  const double rb = p.bond_radius();
  const double area = M_PI * rb * rb, second = 0.25 * M_PI * std::pow(rb, 4), polar = 2 * second;
  // Material points of i and j at the bond centre, a lever arm r from each centre.
  const Vec3 at_i = ui + ti.cross(p.ri * n), at_j = uj + tj.cross(-p.rj * n);
  const Vec3 rel = at_j - at_i;
  const Vec3 shear = rel - rel.dot(n) * n;
  const Vec3 dtheta = tj - ti;
  const Vec3 bend = dtheta - dtheta.dot(n) * n;
  const double stretch = (uj - ui).dot(n);
  return 0.5 * (p.kn * area + p.kc_n) * stretch * stretch + 0.5 * (p.ks * area + p.kc_t) * shear.squaredNorm() +
         0.5 * p.ks * polar * std::pow(dtheta.dot(n), 2) + 0.5 * p.kn * second * bend.squaredNorm();
}

Mat12 stiffness(const Pair& p) {
  Mat12 k;
  const double h = 1e-4;
  for (int a = 0; a < 12; ++a)
    for (int b = 0; b < 12; ++b) {
      const Vec12 ea = h * Vec12::Unit(a), eb = h * Vec12::Unit(b);
      k(a, b) = (pair_energy(p, ea + eb) - pair_energy(p, ea - eb) - pair_energy(p, eb - ea) +
                 pair_energy(p, -ea - eb)) / (4 * h * h);
    }
  return k;
}

Mat12 mass_matrix(const Pair& p) {
  Vec12 d;
  d << Vec3::Constant(p.mass(p.ri)), Vec3::Constant(p.inertia(p.ri)), Vec3::Constant(p.mass(p.rj)),
      Vec3::Constant(p.inertia(p.rj));
  return d.asDiagonal();
}

double true_critical_step(const Pair& p) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Mat12> es(stiffness(p), mass_matrix(p), Eigen::EigenvaluesOnly);
  return 2.0 / std::sqrt(es.eigenvalues().maxCoeff());
}

scene::SceneConfig bonded_scene(const Pair& p, const Vec3& v1, const Vec3& w1) {
  scene::SceneConfig c = test_scenes::base_scene("bond_time_step", Vec3::Constant(-1), Vec3::Constant(1));
  c.materials.push_back(test_scenes::material("rock", kRho, 1e7, 0.3));
  scene::InteractionConfig ic = test_scenes::linear("rock", "rock", p.kc_n, 1.0, 0.5, p.kc_t);
  scene::BondConfig b;
  b.gap = 1e-6;
  b.normal_stiffness = p.kn;
  b.shear_stiffness = p.ks;
  b.radius_multiplier = p.lambda;
  b.tensile_strength = 1e30;
  b.shear_strength = 1e30;
  ic.bond = b;
  c.interactions.push_back(ic);
  scene::ExplicitParticles ex;
  ex.material = "rock";
  ex.spheres = {test_scenes::sphere(Vec3::Zero(), p.ri, -0.3 * v1, -0.7 * w1),
                test_scenes::sphere(Vec3(p.ri + p.rj, 0, 0), p.rj, v1, w1)};
  c.particles.push_back(ex);
  return c;
}

// The matrix above is the one the engine's force pass integrates: each column is the force and
// torque change bond_pass() produces for a small displacement of that degree of freedom.
TEST(BondTimeStep, HandStiffnessIsTheForcePassStiffness) {
  Pair p{kR, 2 * kR, kKn, 0.4 * kKn, 0, 0};
  p.lambda = 0.7;
  ParticleState s;
  s.add(Vec3::Zero(), p.ri, kRho, 0, 0);
  s.add(Vec3(p.ri + p.rj, 0, 0), p.rj, kRho, 0, 1);
  const Mat12 k = stiffness(p);
  const double eps = 1e-9;
  for (int a = 0; a < 12; ++a) {
    ParticleState t = s;
    BondSet set;
    Bond b;
    b.i = 0;
    b.j = 1;
    b.radius = p.bond_radius();
    b.rest_distance = p.ri + p.rj;
    b.kn = p.kn;
    b.ks = p.ks;
    b.tensile_strength = b.shear_strength = 1e30;
    set.bonds.push_back(b);
    // Displacement eps along DOF a, delivered as a velocity eps/dt over dt = 1 (positions moved too).
    const int body = a / 6, kind = (a % 6) / 3, axis = a % 3;
    if (kind == 0) {
      t.position[body][axis] += eps;
      t.velocity[body][axis] = eps;
    } else {
      t.angular_velocity[body][axis] = eps;
    }
    bond_pass(t, set, 1.0, nullptr);
    Vec12 f;
    f << t.force[0], t.torque[0], t.force[1], t.torque[1];
    const Vec12 expected = -k.col(a) * eps;
    EXPECT_LT((f - expected).norm(), 1e-6 * k.col(a).norm() * eps + 1e-20) << "column " << a;
  }
}

TEST(BondTimeStep, CriticalStepIsTwoOverTheLargestPairEigenfrequency) {
  for (double lambda : {1.0, 0.5}) {
    for (double ratio : {1.0, 2.0, 4.0}) {
      for (double shear : {1.0, 0.4}) {
        Pair p{kR, ratio * kR, kKn, shear * kKn, kContact, 2.0 / 7.0 * kContact};
        p.lambda = lambda;
        const double truth = true_critical_step(p);
        Simulation sim(bonded_scene(p, Vec3::Zero(), Vec3::Zero()));
        ASSERT_EQ(sim.bonds().bonds.size(), 1u);
        EXPECT_EQ(sim.time_step().critical_source, "parallel bonds (1)");
        const double reported = sim.time_step().critical;
        std::printf("[bond dt] lambda %.1f, r_j/r_i %.0f, k_s/k_n %.1f: reported %.6g s, 2/omega_max %.6g s, "
                    "ratio %.4f\n", lambda, ratio, shear, reported, truth, reported / truth);
        EXPECT_NEAR(reported / truth, 1.0, 1e-6) << "lambda " << lambda << ", ratio " << ratio << ", k_s/k_n " << shear;
      }
    }
  }
}

// Total mechanical energy over a free run of a bonded pair set vibrating in all its modes.
double max_energy_growth(scene::SceneConfig c, long steps) {
  Simulation sim(c);
  const double e0 = sim.energies().total();
  double worst = 1;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    worst = std::max(worst, sim.energies().total() / e0);
  }
  return worst;
}

TEST(BondTimeStep, StableBelowTheReportedStepAndNotAboveTheTrueLimit) {
  const Vec3 v1(0.02, -0.03, 0.05), w1(4.0, 3.0, -5.0);  // m/s, rad/s: every mode excited
  // Equal spheres with a thin bond (where a single-body estimate was 14 % too large) and a
  // radius ratio of 4.
  for (double ratio : {1.0, 4.0}) {
    Pair p{kR, ratio * kR, kKn, (ratio == 1 ? 1.0 : 0.4) * kKn, kContact, 2.0 / 7.0 * kContact};
    p.lambda = ratio == 1 ? 0.5 : 1.0;
    scene::SceneConfig c = bonded_scene(p, v1, w1);
    test_scenes::set_fraction_of_critical(c, 0.9);
    const double growth = max_energy_growth(c, 20000);
    std::printf("[bond dt] r_j/r_i %.0f at 0.9 x reported step: largest energy / initial %.4f\n", ratio, growth);
    // Verlet near its limit oscillates about the shadow energy (up to 1 / (1 - 0.9^2) = 5.3).
    EXPECT_LT(growth, 6.0) << "ratio " << ratio;

    const double truth = true_critical_step(p);
    test_scenes::set_dt(c, 1.2 * truth);
    try {
      Simulation refused(c);
      ADD_FAILURE() << "dt 1.2 x the true limit was accepted (critical " << refused.time_step().critical << " s)";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("parallel bonds"), std::string::npos) << e.what();
    }
    c.simulation.time_step.allow_unstable = true;
    bool blew_up = false;
    try {
      max_energy_growth(c, 2000);
    } catch (const SimulationError&) {
      blew_up = true;
    }
    EXPECT_TRUE(blew_up) << "ratio " << ratio << ": 1.2 x the true limit ran 2000 steps";
  }
}

}  // namespace
}  // namespace soil_dem
