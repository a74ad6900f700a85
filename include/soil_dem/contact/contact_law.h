// A contact law composed at compile time from roles (normal, damping, tangential, rolling,
// cohesion), in the spirit of LAMMPS GRANULAR's sub-models and MercuryDPM's species but with no
// virtual call and no shared blackboard: every role model is a struct of static SOIL_DEM_INLINE
// functions on its own parameters and declares how many history doubles it keeps per contact
// (contact/roles/*.h, registered in contact/role_registry.h). A scene picks one composition once
// per run (the LawVariant of src/engine/sim/compiled_law.h), so the inner loop is monomorphic and
// a scene without friction or rolling resistance carries neither their arithmetic nor their
// history. The damping role (viscous_damping.h) is in every composition.
//
// To add a role model (e.g. a cohesion law), see contact/role_registry.h: its header, its
// registry row, its YAML keys in the scene loader and docs/scene-format.md, its physics in
// docs/contact-models.md, the compositions scenes use in compiled_law.h, and a test in
// test/engine/ against a closed-form solution.
#pragma once

#include <cmath>
#include <string>
#include <type_traits>

#include "soil_dem/contact/kernel_types.h"
#include "soil_dem/contact/pair_params.h"

namespace soil_dem::contact {

// Per-pair choice of the dry normal laws, for scenes that mix laws across material pairs.
struct MixedNormal {
  static constexpr int kHistory = 0;
  static constexpr bool kCohesive = false;
  static constexpr const char* kName = "MixedNormal(Hertz|Linear)";
  static SOIL_DEM_INLINE NormalResponse respond(const PairParams& p, const ContactInput& c) {
    return p.law == scene::NormalLaw::hertz ? HertzNormal::respond(p.get<HertzNormal>(), c)
                                            : LinearNormal::respond(p.get<LinearNormal>(), c);
  }
};

// Per-pair choice among the dry laws and Luding's, for scenes that enable Luding cohesion. The
// dry pairs keep their force; they carry (and ignore) one history slot.
struct CohesiveNormal {
  static constexpr int kHistory = 1;
  static constexpr bool kCohesive = true;
  static constexpr const char* kName = "CohesiveNormal(Luding|Hertz|Linear)";
  static SOIL_DEM_INLINE NormalResponse respond(const PairParams& p, const ContactInput& c, double* h) {
    if (p.cohesion == scene::CohesionModel::luding) return LudingNormal::respond(p.get<LudingNormal>(), c, h);
    return MixedNormal::respond(p, c);
  }
  static SOIL_DEM_INLINE NormalResponse respond_const(const PairParams& p, const ContactInput& c,
                                                      const double* h) {
    if (p.cohesion == scene::CohesionModel::luding)
      return LudingNormal::respond_const(p.get<LudingNormal>(), c, h);
    return MixedNormal::respond(p, c);
  }
  static SOIL_DEM_INLINE double plastic_work(const PairParams& p, const ContactInput& c, double dmax_old,
                                             const NormalResponse& now, double approach) {
    if (p.cohesion == scene::CohesionModel::luding)
      return LudingNormal::plastic_work(p.get<LudingNormal>(), c, dmax_old, now, approach);
    return 0.0;
  }
};

// The empty roles of the compositions without them.
struct NoTangential {
  static constexpr int kHistory = 0;
  static constexpr const char* kName = "";
};
struct NoRolling {
  static constexpr int kHistory = 0;
  static constexpr const char* kName = "";
};
struct NoCohesion {
  static constexpr int kHistory = 0;
  static constexpr bool kLongRange = false;
  static constexpr const char* kName = "";
};

// A registered role reads its own parameters; a per-pair choice (MixedNormal, CohesiveNormal)
// reads the pair's.
template <class Role>
SOIL_DEM_INLINE decltype(auto) role_params(const PairParams& p) {
  if constexpr (Registry::contains<Role>) {
    return (p.get<Role>());
  } else {
    return (p);
  }
}

template <class Normal, class Tangential, class Rolling, class Cohesion = NoCohesion>
struct ContactLaw {
  // History layout per contact: [normal | tangential | rolling | cohesion].
  static constexpr int kNormalOffset = 0;
  static constexpr int kTangentialOffset = Normal::kHistory;
  static constexpr int kRollingOffset = kTangentialOffset + Tangential::kHistory;
  static constexpr int kHistory =
      Normal::kHistory + Tangential::kHistory + Rolling::kHistory + Cohesion::kHistory;
  static constexpr bool kHasTangential = Tangential::kHistory > 0;
  static constexpr bool kHasRolling = Rolling::kHistory > 0;
  static constexpr bool kCohesive = Normal::kCohesive || Cohesion::kLongRange;
  static constexpr bool kLongRange = Cohesion::kLongRange;
  static_assert(!kHasRolling || kHasTangential,
                "rolling resistance needs the tangential spring: its stiffness is k_t");

  // "HertzNormal + CoulombTangential + SpringRolling"
  static std::string name() {
    std::string s = Normal::kName;
    for (const char* role : {Tangential::kName, Rolling::kName, Cohesion::kName}) {
      if (role[0] != '\0') s += std::string(" + ") + role;
    }
    return s;
  }

  static SOIL_DEM_INLINE NormalResponse normal(const PairParams& p, const ContactInput& c, double* h) {
    if constexpr (Normal::kHistory > 0) {
      return Normal::respond(role_params<Normal>(p), c, h + kNormalOffset);
    } else {
      (void)h;
      return Normal::respond(role_params<Normal>(p), c);
    }
  }
  static SOIL_DEM_INLINE NormalResponse normal_const(const PairParams& p, const ContactInput& c,
                                                     const double* h) {
    if constexpr (Normal::kHistory > 0) {
      return Normal::respond_const(role_params<Normal>(p), c, h + kNormalOffset);
    } else {
      (void)h;
      return Normal::respond(role_params<Normal>(p), c);
    }
  }

  // A pair whose surfaces are apart (c.overlap < 0) but within the cohesion's reach: attraction
  // only, no dashpot and no friction (their springs start when the surfaces touch).
  static SOIL_DEM_INLINE ContactOutput evaluate_separated(const PairParams& p, const ContactInput& c) {
    ContactOutput out;
    if constexpr (kLongRange) {
      const double fc = Cohesion::force(p.get<Cohesion>(), c.overlap);
      out.normal_force = -fc;
      out.force_i = fc * c.n;
    }
    return out;
  }
  static SOIL_DEM_INLINE double separated_energy(const PairParams& p, double overlap) {
    if constexpr (kLongRange) {
      return Cohesion::energy(p.get<Cohesion>(), overlap);
    } else {
      (void)p;
      (void)overlap;
      return 0.0;
    }
  }

  // The normal force with the damping role's dashpot, then the tangential and rolling roles on
  // the normal role's k_t.
  template <bool kObserve>
  static SOIL_DEM_INLINE ContactOutput evaluate(const PairParams& p, const ContactInput& c, double* h) {
    ContactOutput out;
    double dmax_old = 0;  // Luding's history before this step, for its plastic work
    if constexpr (kObserve && Normal::kHistory > 0) dmax_old = h[kNormalOffset];
    const NormalResponse nr = normal(p, c, h);
    const double approach = c.v_rel.dot(c.n);  // d(delta)/dt
    const ViscousDamping::Params& damping = p.get<ViscousDamping>();
    const double cn = ViscousDamping::normal_coefficient(damping, c.m_eff, nr.stiffness);
    double fn = nr.f_elastic + cn * approach;
    if (damping.no_tension && fn < 0) fn = 0;
    const double fn_contact = fn;
    if constexpr (kLongRange) fn -= Cohesion::force(p.get<Cohesion>(), c.overlap);
    out.normal_force = fn;
    out.force_i = -fn * c.n;
    if constexpr (kObserve) {
      out.normal_damping_work = (fn_contact - nr.f_elastic) * approach * c.dt;  // the dashpot's share
      if constexpr (Normal::kHistory > 0) out.friction_work += Normal::plastic_work(role_params<Normal>(p), c, dmax_old, nr, approach);
    }
    // Coulomb and rolling limits see the compression plus the adhesion holding the contact
    // together (as in Luding 2008), so an adhesive contact in tension still has friction.
    double fn_limit = fn_contact;
    if constexpr (Normal::kCohesive) fn_limit += nr.adhesion;
    // k_t,old / k_t,new for the spring rescale: the overlap of the previous step is
    // delta - (d delta/dt) dt, with the approach speed at mid-step as the integrator moved the
    // bodies. A contact that formed in this step has no spring to rescale.
    double kt_ratio = 1.0;
    if constexpr (kHasTangential) {
      // An unloading contact (approach <= 0) has k_t,old / k_t,new >= 1, which rescale_spring
      // caps at 1 for the spring: only the lost energy it books reads the ratio, so without
      // observation its division and root are skipped, with the same bits.
      if (nr.kt_exponent != 0.0 && c.dt > 0 && (kObserve || approach > 0)) {
        const double rel = 1.0 - approach * c.dt / c.overlap;  // delta_old / delta
        if (rel > 0) kt_ratio = nr.kt_exponent == 0.5 ? std::sqrt(rel) : std::pow(rel, nr.kt_exponent);
      }
      // c_t = 2 zeta sqrt(m* k_t) = c_n sqrt(k_t / S_n), and k_t / S_n is fixed per pair.
      const double ct = cn * damping.tangential_damping_scale;
      Tangential::template apply<kObserve>(p.get<Tangential>(), c, nr.kt, kt_ratio, fn_limit, ct,
                                           h + kTangentialOffset, out);
      if constexpr (kHasRolling) {
        Rolling::template apply<kObserve>(p.get<Rolling>(), c, nr.kt, kt_ratio, fn_limit, ct, h + kRollingOffset,
                                          out);
      }
    }
    return out;
  }

  // Energy stored in a contact, from its geometry and history alone (no update).
  struct StoredEnergy {
    double normal = 0;      // J
    double tangential = 0;  // J, tangential and rolling springs
  };
  static SOIL_DEM_INLINE StoredEnergy stored_energy(const PairParams& p, const ContactInput& c,
                                           const double* h) {
    const NormalResponse nr = normal_const(p, c, h);
    StoredEnergy e;
    e.normal = nr.energy;
    if constexpr (kLongRange) e.normal += Cohesion::energy(p.get<Cohesion>(), c.overlap);
    if constexpr (kHasTangential) {
      const double* t = h + kTangentialOffset;
      e.tangential += 0.5 * nr.kt * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    }
    if constexpr (kHasRolling) {
      const double* r = h + kRollingOffset;
      e.tangential += 0.5 * nr.kt * (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    }
    return e;
  }
};

}  // namespace soil_dem::contact
