// Stress-controlled walls for the lab tests: a proportional servo whose gain follows from the
// stiffness of the contacts the wall carries, so that one step corrects at most a set fraction of
// the force error and the wall approaches its target without overshoot.
//
// Why that bound holds: the wall is kinematic and moves by v dt in a step. With K the sum of the
// normal tangent stiffnesses of its contacts, the load changes by at most K v dt (the grains
// behind those contacts yield too: the sample is a spring in series with them, softer than K).
// With v = fraction * (F_target - F) / (K dt) the error therefore shrinks each step by a factor in
// [1 - fraction, 1): monotone while fraction <= 1 for a massless sample. The grains touching the
// wall have mass and ring at about a fifteenth of the step frequency, so the loop must stay far
// slower than that: the loader allows (0, 0.5], the default 0.05 (and the gain is refreshed as
// contacts form and Hertz contacts stiffen).
#pragma once

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/geometry/wall.h"
#include "soil_dem/state/particle_state.h"

namespace soil_dem::labtest {

// Normal tangent stiffness of one sphere-wall contact, N/m: linear k_n (+ per-radius part with
// the sphere's radius), Hertz dF/d(delta) = 2 E* sqrt(r delta) at the overlap `overlap`.
double contact_normal_stiffness(const PairParams& p, double radius, double overlap);

// The stiffness of a sphere of radius r pressed on the wall by its share of a stress,
// sigma pi r^2: the floor of the servo's stiffness while the wall has no contact yet, N/m.
double share_stiffness(const PairParams& p, double radius, double stress);

// Sum of the contact stiffnesses of the spheres overlapping a wall now (plane, or cylinder: a
// change of its radius changes every overlap on it by the same amount), N/m.
double wall_contact_stiffness(const Wall& wall, const ParticleState& particles, const PairTable& pairs);

class StressServo {
 public:
  StressServo() = default;
  StressServo(double fraction, double max_speed) : fraction_(fraction), max_speed_(max_speed) {}

  void set_target(double stress) { target_ = stress; }  // Pa, compression positive
  double target() const { return target_; }
  // K: the wall's contact stiffness (N/m), dt the step (s).
  void set_stiffness(double stiffness, double dt) { gain_ = fraction_ / (stiffness * dt); }
  double gain() const { return gain_; }  // m/s per N
  double max_speed() const { return max_speed_; }

  // Integral action, for a wall that must keep moving to hold its stress (the lateral faces of a
  // dilating sample): a proportional servo trails such a wall by the force error
  // v K dt / fraction, tens of percent at the loading rates of a DEM test. The integral adds
  // fraction/kIntegralSteps of the proportional velocity per step, so the loop (an integrator
  // plant under PI control) keeps real poles down to an effective stiffness of a tenth of K:
  // its error after a change of the wall's required speed decays without changing sign. Off
  // (and reset) by default: a target step with integral action would overshoot.
  static constexpr double kIntegralSteps = 40;
  void set_integral(bool on) {
    integral_on_ = on;
    integral_ = 0;
  }

  // Speed of the wall into the sample (along its normal), m/s, for the stress it measures over
  // its current area (m^2): positive while it carries less than the target. Advances the
  // integral by one step when it is on (call once per step).
  double command(double measured_stress, double area);

 private:
  double fraction_ = 0.05;
  double max_speed_ = 0;
  double target_ = 0;
  double gain_ = 0;
  bool integral_on_ = false;
  double integral_ = 0;  // m/s, the integral's share of the speed
};

}  // namespace soil_dem::labtest
