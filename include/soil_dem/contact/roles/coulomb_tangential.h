// Tangential role: a spring with history and a Coulomb cap |f_t| <= mu f_n (Cundall & Strack
// 1979; Obermayr & Dressler n.d., eq. 2). The stored spring is carried into the current tangent
// plane with its length kept, so a rotating contact neither loses nor gains elastic energy from
// the projection, and turned about the normal with the pair's mean spin (twist_with_pair). With
// Mindlin's k_t it is the incremental spring with rescale (rescale_spring). Its stiffness is the
// normal role's k_t; its dashpot the damping role's c_t.
#pragma once

#include <cmath>

#include "soil_dem/contact/kernel_types.h"
#include "soil_dem/contact/roles/tangent_spring.h"

namespace soil_dem::contact {

struct CoulombTangential {
  static constexpr RoleKind kKind = RoleKind::tangential;
  static constexpr const char* kName = "CoulombTangential";
  static constexpr int kHistory = 3;  // the spring's displacement, m

  struct Params {
    double friction = 0;  // -, mu
  };

  static bool resolve(const PairInputs& in, Params& p) {
    p.friction = in.interaction.friction;
    return p.friction > 0;
  }
  static std::string describe(const Params& p) {
    return std::string(kName) + "(mu=" + format_parameter(p.friction) + ")";
  }
  // The tangential mode of a sphere, sqrt(k_t (1/m + R^2/I)) with I = 2/5 m R^2.
  static void bound(const Params&, const SpringQuery& q, ContactSprings& s) {
    s.tangential = true;
    s.omega_tangential = std::sqrt(3.5 * s.kt / q.m_eff);
  }

  template <bool kObserve>
  static SOIL_DEM_INLINE void apply(const Params& p, const ContactInput& c, double kt, double kt_ratio,
                                    double fn, double ct, double* h, ContactOutput& out) {
    Vec3 xi(h[0], h[1], h[2]);
    rotate_into_plane(xi, c.n);
    twist_with_pair(xi, c.n, c.w_mean.dot(c.n) * c.dt);
    const double rescaled = rescale_spring(xi, kt, kt_ratio);
    const Vec3 xi0 = xi;
    const Vec3 vt = c.v_rel - c.v_rel.dot(c.n) * c.n;
    xi += vt * c.dt;
    const Vec3 xi_trial = xi;
    Vec3 ft = -kt * xi - ct * vt;
    const double limit = p.friction * (fn > 0 ? fn : 0.0);
    const double ft2 = ft.squaredNorm();
    bool sliding = false;
    if (ft2 > limit * limit) {
      ft *= limit / std::sqrt(ft2);
      // While sliding the spring carries the whole capped force. Subtracting the dashpot part
      // instead (as some codes do) loads the spring against the slip at contact onset, where
      // c_t |v_t| exceeds mu f_n, and friction then pushes along the slip on the next step.
      xi = kt > 0 ? Vec3(-ft / kt) : Vec3::Zero();
      sliding = true;
    }
    out.sliding = sliding;
    if constexpr (kObserve) {
      out.friction_work += rescaled;
      // (An evaluation at dt = 0 may cap the spring, but the engine then restores the history.)
      if (sliding && c.dt > 0) out.friction_work += slip_work(kt, xi0, xi_trial, xi);
      else out.tangential_damping_work += ct * vt.squaredNorm() * c.dt;
    } else {
      (void)rescaled;
      (void)xi0;
      (void)xi_trial;
    }
    h[0] = xi.x();
    h[1] = xi.y();
    h[2] = xi.z();
    out.tangential = ft;
    out.force_i += ft;
  }
};

}  // namespace soil_dem::contact
