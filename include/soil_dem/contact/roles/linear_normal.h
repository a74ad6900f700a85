// Normal role: the linear spring, plain (k constant; Cundall & Strack 1979, "Shallow foundation",
// "Excavator buckets" and Orosz et al., all n.d.; docs/references.md) or size-scaled
// (k_n = pi/2 E r, Obermayr & Dressler n.d., eq. 1). One formula k = k0 + k1 r covers both, so
// they share one kernel.
#pragma once

#include <algorithm>
#include <cmath>

#include "soil_dem/contact/kernel_types.h"

namespace soil_dem::contact {

struct LinearNormal {
  static constexpr RoleKind kKind = RoleKind::normal;
  static constexpr const char* kName = "LinearNormal";
  static constexpr int kHistory = 0;
  static constexpr bool kCohesive = false;

  // k = k_const + k_per_radius * r_scale; one of the two is zero.
  struct Params {
    double kn_const = 0, kn_per_radius = 0;  // N/m, N/m per m
    double kt_const = 0, kt_per_radius = 0;  // N/m, N/m per m
  };

  // Luding's law (luding_normal.h) replaces this spring, though it is declared `normal: linear`.
  static bool resolve(const PairInputs& in, Params& p) {
    const auto& ic = in.interaction;
    if (ic.cohesion.model == scene::CohesionModel::luding) return false;
    if (ic.normal == scene::NormalLaw::linear) {
      p.kn_const = ic.normal_stiffness;
      p.kt_const = ic.tangential_stiffness;
      return true;
    }
    if (ic.normal == scene::NormalLaw::scaled_linear) {
      // Obermayr & Dressler n.d. uses one modulus E for the bulk; for a pair of materials the
      // harmonic mean of the two moduli keeps the law symmetric and reduces to E for one material.
      const double e_pair = 2.0 / (1.0 / in.a.youngs_modulus + 1.0 / in.b.youngs_modulus);
      p.kn_per_radius = 0.5 * M_PI * e_pair;
      p.kt_per_radius = ic.tangential_stiffness_ratio * p.kn_per_radius;
      return true;
    }
    return false;
  }

  static std::string describe(const Params& p) {
    if (p.kn_per_radius > 0)
      return std::string(kName) + "(kn=" + format_parameter(p.kn_per_radius) + " N/m per m of radius)";
    return std::string(kName) + "(kn=" + format_parameter(p.kn_const) + " N/m)";
  }

  // The spring at r_scale; the impact lasts half a period of the damped spring.
  static void springs(double kn, double kt, const SpringQuery& q, ContactSprings& s) {
    s.kn = kn;
    s.kt = kt;
    const double z = q.damping_ratio;
    s.contact_time = M_PI / (std::sqrt(kn / q.m_eff) * std::sqrt(std::max(1e-12, 1.0 - z * z)));
    s.impact_overlap = q.velocity_scale * std::sqrt(q.m_eff / kn);
  }
  static void bound(const Params& p, const SpringQuery& q, ContactSprings& s) {
    springs(p.kn_const + p.kn_per_radius * q.r_scale, p.kt_const + p.kt_per_radius * q.r_scale, q, s);
    s.from_modulus = p.kn_per_radius > 0;
  }

  static SOIL_DEM_INLINE NormalResponse respond(const Params& p, const ContactInput& c) {
    const double kn = p.kn_const + p.kn_per_radius * c.r_scale;
    const double kt = p.kt_const + p.kt_per_radius * c.r_scale;
    return {kn * c.overlap, kn, kt, 0.5 * kn * c.overlap * c.overlap};
  }
};

}  // namespace soil_dem::contact
