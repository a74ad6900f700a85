// Rolling role: resistance as an elastic-perfectly-plastic spring on the accumulated rolling
// displacement (Obermayr & Dressler n.d., eq. 3; Luding 2008): v_r = -R* (w_i - w_j) x n,
// f_r = -k_r xi_r - c_r v_r capped at mu_r f_n, torque on i = -R* n x f_r. The spring is
// k_r = k_t as in Obermayr & Dressler n.d., so it needs the tangential role; the dashpot is a
// fraction of critical damping of the rolling mode (I*/R*^2 against k_r).
#pragma once

#include <cmath>

#include "soil_dem/contact/kernel_types.h"
#include "soil_dem/contact/roles/tangent_spring.h"

namespace soil_dem::contact {

struct SpringRolling {
  static constexpr RoleKind kKind = RoleKind::rolling;
  static constexpr const char* kName = "SpringRolling";
  static constexpr int kHistory = 3;  // the rolling displacement, m

  struct Params {
    double rolling_friction = 0;  // -, mu_r
    double rolling_damping = 0;   // -, fraction of critical rolling damping
  };

  static bool resolve(const PairInputs& in, Params& p) {
    p.rolling_friction = in.interaction.rolling_friction;
    p.rolling_damping = in.interaction.rolling_damping;
    return p.rolling_friction > 0;
  }
  static std::string describe(const Params& p) {
    return std::string(kName) + "(mu_r=" + format_parameter(p.rolling_friction) + ")";
  }
  // k_r = k_t on the rolling mass I*/R*^2 (0.4 m* for a sphere on a wall, 1.6 m* for two equal
  // spheres) is slower than the tangential mode, k_t on m*/3.5, which bounds the step already.
  static void bound(const Params&, const SpringQuery&, ContactSprings&) {}

  template <bool kObserve>
  static SOIL_DEM_INLINE void apply(const Params& p, const ContactInput& c, double kt, double kt_ratio,
                                    double fn, double /*ct*/, double* h, ContactOutput& out) {
    Vec3 xi(h[0], h[1], h[2]);
    rotate_into_plane(xi, c.n);
    twist_with_pair(xi, c.n, c.w_mean.dot(c.n) * c.dt);  // a tangent-plane spring like f_t's
    const double kr = kt;
    const double rescaled = rescale_spring(xi, kr, kt_ratio);
    const Vec3 xi0 = xi;
    const Vec3 vr = -c.r_eff * c.w_rel.cross(c.n);
    xi += vr * c.dt;
    const Vec3 xi_trial = xi;
    const double m_roll = c.inertia_eff / (c.r_eff * c.r_eff);
    const double cr = 2.0 * p.rolling_damping * std::sqrt(m_roll * kr);
    Vec3 fr = -kr * xi - cr * vr;
    const double limit = p.rolling_friction * (fn > 0 ? fn : 0.0);
    const double fr2 = fr.squaredNorm();
    bool slipping = false;
    if (fr2 > limit * limit) {
      fr *= limit / std::sqrt(fr2);
      xi = kr > 0 ? Vec3(-fr / kr) : Vec3::Zero();  // as for sliding friction
      slipping = true;
    }
    if constexpr (kObserve) {
      // The rolling torque -R* n x f_r on the relative spin does the work f_r . v_r, so the
      // rolling slip is booked as the sliding one.
      out.friction_work += rescaled;
      if (slipping && c.dt > 0) out.friction_work += slip_work(kr, xi0, xi_trial, xi);
      else out.tangential_damping_work += cr * vr.squaredNorm() * c.dt;
    } else {
      (void)rescaled;
      (void)xi0;
      (void)xi_trial;
    }
    h[0] = xi.x();
    h[1] = xi.y();
    h[2] = xi.z();
    out.rolling_torque_i = -c.r_eff * c.n.cross(fr);
  }
};

}  // namespace soil_dem::contact
