// What a contact books as friction_work, against the stored energy of its springs: the Mindlin
// spring (k_t grows with the overlap) never gains energy without work, and what the rescale
// takes is booked; in steady sliding the booked work is mu f_n |v_t| dt per step, exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "soil_dem/contact/contact_law.h"

namespace soil_dem {
namespace {

using contact::ContactInput;
using Hertz = contact::ContactLaw<contact::HertzNormal, contact::CoulombTangential, contact::NoRolling>;
using Linear = contact::ContactLaw<contact::LinearNormal, contact::CoulombTangential, contact::NoRolling>;

ContactInput head_on(double overlap, double approach, double dt) {
  ContactInput c{};
  c.n = Vec3::UnitX();
  c.overlap = overlap;
  c.r_eff = c.r_scale = 0.005;
  c.m_eff = 1e-3;
  c.v_rel = approach * c.n;  // along the normal only: the spring is not stretched further
  c.dt = dt;
  return c;
}

// A stretched Hertz-Mindlin spring, loaded from delta to 2 delta and unloaded back at a fixed
// tangential displacement. The total form f_t = k_t(delta) xi would gain 0.5 dk_t |xi|^2 on the
// way in (41 % of its energy here); the incremental spring with rescale loses energy both ways,
// and each step's friction_work is exactly what the spring lost.
TEST(MindlinSpring, OverlapChangeAtFixedDisplacementCreatesNoEnergyAndBooksTheLoss) {
  PairParams p;
  p.law = scene::NormalLaw::hertz;
  p.get<contact::HertzNormal>().e_star = 1e8;
  p.get<contact::HertzNormal>().g_star = 4e7;
  p.get<contact::CoulombTangential>().friction = 0.5;
  const double d0 = 1e-5, dt = 1e-6, speed = 0.01;  // 1000 steps each way
  std::vector<double> h(Hertz::kHistory, 0.0);
  h[Hertz::kTangentialOffset + 1] = 5e-7;  // inside the Coulomb cone at d0
  double delta = d0;
  const double e_start = Hertz::stored_energy(p, head_on(delta, 0, 0), h.data()).tangential;
  double e = e_start, booked = 0;
  for (int dir : {+1, -1}) {
    for (int k = 0; k < 1000; ++k) {
      delta += dir * speed * dt;
      const auto out = Hertz::evaluate<true>(p, head_on(delta, dir * speed, dt), h.data());
      const double e_new = Hertz::stored_energy(p, head_on(delta, 0, 0), h.data()).tangential;
      ASSERT_LE(e_new, e * (1 + 1e-12)) << (dir > 0 ? "loading" : "unloading") << " step " << k;
      ASSERT_NEAR(out.friction_work, e - e_new, 1e-9 * e_start) << "step " << k;
      booked += out.friction_work;
      e = e_new;
    }
  }
  EXPECT_NEAR(delta, d0, 1e-15);
  EXPECT_GT(booked, 0.05 * e_start);  // the cycle lost energy, and it was booked
  EXPECT_NEAR(e_start - e, booked, 1e-9 * e_start);
}

// Steady sliding at a constant normal force with the linear spring: the capped spring keeps its
// length and the whole displacement slips, so each step books mu f_n |v_t| dt, what the bodies
// lose to the contact.
TEST(CoulombSlip, SteadySlidingBooksMuFnTimesTheSlip) {
  PairParams p;
  p.law = scene::NormalLaw::linear;
  p.get<contact::LinearNormal>().kn_const = 1e5;
  p.get<contact::LinearNormal>().kt_const = 3e4;
  p.get<contact::CoulombTangential>().friction = 0.4;
  const double overlap = 1e-4, dt = 1e-6, vt = 0.2;
  ContactInput c = head_on(overlap, 0, dt);
  c.v_rel = Vec3(0, vt, 0);
  std::vector<double> h(Linear::kHistory, 0.0);
  const double fn = p.get<contact::LinearNormal>().kn_const * overlap;
  for (int k = 0; k < 2000; ++k) {
    const auto out = Linear::evaluate<true>(p, c, h.data());
    const bool capped = std::abs(out.tangential.norm() - p.get<contact::CoulombTangential>().friction * fn) < 1e-12 * fn;
    if (k > 1000) {  // the spring reaches the cap after 667 steps
      ASSERT_TRUE(capped) << "step " << k;
      ASSERT_NEAR(out.friction_work, p.get<contact::CoulombTangential>().friction * fn * vt * dt, 1e-12 * p.get<contact::CoulombTangential>().friction * fn * vt * dt) << "step " << k;
    }
  }
}

}  // namespace
}  // namespace soil_dem
