// A contact law composed at compile time from roles (normal, tangential, rolling), each with an
// empty default, in the spirit of LAMMPS GRANULAR's roles and MercuryDPM's species but with no
// virtual call and no shared blackboard: every role is a struct of static SOIL_DEM_INLINE functions and
// declares how many history doubles it keeps per contact. A scene picks one composition once per
// run (the LawVariant of src/engine/sim/compiled_law.h), so the inner loop is monomorphic and a
// scene without friction or rolling resistance carries neither their arithmetic nor their history.
//
// Roles: Normal (elastic normal force; may keep history, e.g. Luding's maximum overlap),
// Tangential, Rolling, and Cohesion (a non-contact attraction acting up to a rupture distance,
// which makes the pair pass evaluate separated pairs; without it they are skipped as before).
//
// Checklist to add a role model (e.g. a cohesion law):
//   1. write a struct with `static constexpr int kHistory`, a `kName` for `soil_dem check`, and
//      the static functions its role needs (see the existing ones), each naming the paper and
//      equation it implements;
//   2. add its parameters to PairParams and its YAML keys to the scene loader and docs;
//   3. add the composition to LawVariant in src/engine/sim/compiled_law.h (only the
//      combinations scenes really use);
//   4. add a test in test/engine/ against a closed-form solution.
#pragma once

#include <cmath>
#include <string>

#include "soil_dem/contact/pair_params.h"
#include "soil_dem/core/types.h"

// The inner loop is a handful of these small functions; they must inline into the loop whatever
// the compiler's size heuristics say.
#if defined(__GNUC__)
#define SOIL_DEM_INLINE inline __attribute__((always_inline))
#else
#define SOIL_DEM_INLINE inline
#endif

namespace soil_dem::contact {

// Geometry and kinematics of one contact, seen from body i; body j is a particle or a wall.
struct ContactInput {
  Vec3 n;             // unit normal from i toward j
  double overlap;     // m, > 0
  double r_eff;       // R* = r_i r_j / (r_i + r_j), or r_i against a wall
  double r_scale;     // radius of the size-scaled linear law, m
  double m_eff;       // m*, kg
  double inertia_eff; // I* of the relative rotation, kg m^2 (rolling damping)
  Vec3 v_rel;         // velocity of i relative to j at the contact point, m/s
  Vec3 w_rel;         // w_i - w_j, rad/s
  // 0.5 (w_i + w_j), rad/s (a wall's w is 0, a tool's its w_world): the pair's mean spin, whose
  // component along n turns the tangent-plane springs with the pair (twist_with_pair).
  Vec3 w_mean = Vec3::Zero();
  double dt;          // s; 0 evaluates the force without advancing the history
};

struct ContactOutput {
  Vec3 force_i = Vec3::Zero();      // N, force on i (j gets the opposite)
  Vec3 tangential = Vec3::Zero();   // N, tangential part of force_i (its torque uses lever arms)
  Vec3 rolling_torque_i = Vec3::Zero();  // N m on i (j gets the opposite)
  double normal_force = 0;          // N, scalar, positive in compression
  bool sliding = false;             // the tangential force is at its Coulomb cap (the one used)
  // Energy terms of this step, filled only when the kernel is asked to observe. They are booked
  // per contact, so the energy balance of Simulation::energies is an independent check.
  double normal_damping_work = 0;      // J taken by the normal dashpot
  double tangential_damping_work = 0;  // J taken by tangential/rolling dashpots while sticking
  // J taken by Coulomb sliding and rolling slip (force times slip), by the rescale of stretched
  // springs when Mindlin's k_t changes with the overlap, and by Luding's plastic branches.
  double friction_work = 0;
};

struct NormalResponse {
  double f_elastic;  // N
  double stiffness;  // N/m, tangent stiffness dF/d(delta), sets the dashpot
  double kt;         // N/m, tangential spring stiffness of the same law
  double energy;     // J stored in the normal spring
  double adhesion = 0;  // N, attraction the Coulomb limit adds to f_n (cohesive roles only)
  double kt_exponent = 0;  // p in k_t ~ delta^p (Mindlin: 1/2), for the spring rescale
};

// Linear spring-dashpot, plain (k constant; Cundall & Strack 1979, "Shallow foundation", "Excavator
// buckets" and Orosz et al., all n.d.; docs/references.md) or size-scaled (k_n = pi/2 E r, Obermayr
// & Dressler n.d., eq. 1); one formula k = k0 + k1 r covers both.
struct LinearNormal {
  static constexpr int kHistory = 0;
  static constexpr bool kCohesive = false;
  static constexpr const char* kName = "LinearNormal";
  static SOIL_DEM_INLINE NormalResponse respond(const PairParams& p, const ContactInput& c) {
    const double kn = p.kn_const + p.kn_per_radius * c.r_scale;
    const double kt = p.kt_const + p.kt_per_radius * c.r_scale;
    return {kn * c.overlap, kn, kt, 0.5 * kn * c.overlap * c.overlap};
  }
};

// Hertz normal force with Mindlin's no-slip tangential stiffness (Johnson 1985; Yang & Wang n.d.):
// f = 4/3 E* sqrt(R*) delta^1.5, S_n = 2 E* a, k_t = 8 G* a, a = sqrt(R* delta).
struct HertzNormal {
  static constexpr int kHistory = 0;
  static constexpr bool kCohesive = false;
  static constexpr const char* kName = "HertzNormal";
  static SOIL_DEM_INLINE NormalResponse respond(const PairParams& p, const ContactInput& c) {
    const double a = std::sqrt(c.r_eff * c.overlap);
    const double f = (4.0 / 3.0) * p.e_star * a * c.overlap;
    return {f, 2.0 * p.e_star * a, 8.0 * p.g_star * a, 0.4 * f * c.overlap, 0.0, 0.5};
  }
};

// Per-pair choice, for scenes that mix laws across material pairs.
struct MixedNormal {
  static constexpr int kHistory = 0;
  static constexpr bool kCohesive = false;
  static constexpr const char* kName = "MixedNormal(Hertz|Linear)";
  static SOIL_DEM_INLINE NormalResponse respond(const PairParams& p, const ContactInput& c) {
    return p.law == scene::NormalLaw::hertz ? HertzNormal::respond(p, c)
                                            : LinearNormal::respond(p, c);
  }
};

// Luding's hysteretic spring with adhesion (Luding 2008, Granular Matter 10:235, section 2;
// "Excavator buckets" n.d., sec. 3.1 with K_n = k1, B_n = k2_max, B_t = k_c):
//   loading           f = k1 delta                  while delta reaches a new maximum
//   un/reloading      f = k2 (delta - delta0)       delta0 = (1 - k1/k2) delta_max
//   cohesive limit    f = -kc delta                 where k2 (delta - delta0) would fall below it
// with k2 growing with delta_max from k1 to k2_max at the plastic limit overlap
// delta_p = k2_max / (k2_max - k1) phi_f 2 R*, constant beyond. On the cohesive branch
// delta_max shrinks so that the un/reloading line through the current point keeps the slope
// k2(delta_max): the next reversal then follows a line, as in Luding's force-overlap diagram.
// History: delta_max.
// The Coulomb limit is mu (f + kc delta), so a tensile contact still has friction.
struct LudingNormal {
  static constexpr int kHistory = 1;
  static constexpr bool kCohesive = true;
  static constexpr const char* kName = "LudingNormal";

  static SOIL_DEM_INLINE double k2_of(const PairParams& p, double delta_max, double delta_p) {
    return delta_max >= delta_p ? p.luding_k2_max
                                : p.kn_const + (p.luding_k2_max - p.kn_const) * delta_max / delta_p;
  }
  static SOIL_DEM_INLINE double plastic_limit(const PairParams& p, const ContactInput& c) {
    return p.luding_k2_max / (p.luding_k2_max - p.kn_const) * p.luding_phi_f * 2.0 * c.r_eff;
  }
  // Force and new delta_max for overlap delta and stored delta_max.
  struct State {
    double f, delta_max, k2, stiffness;
  };
  static SOIL_DEM_INLINE State state(const PairParams& p, const ContactInput& c, double dmax_old) {
    const double k1 = p.kn_const, kc = p.luding_kc;
    const double d = c.overlap;
    const double dp = plastic_limit(p, c);
    if (d >= dmax_old) return {k1 * d, d, k2_of(p, d, dp), k1};  // virgin loading
    const double k2 = k2_of(p, dmax_old, dp);
    const double f = k2 * (d - (1.0 - k1 / k2) * dmax_old);
    if (f > -kc * d) return {f, dmax_old, k2, k2};
    // Cohesive limit: find delta_max with k2(dm) (d - delta0(dm)) = -kc d, i.e.
    // (k2(dm) + kc) d = (k2(dm) - k1) dm. Beyond delta_p k2 is constant; below, k2 - k1 = a dm
    // and a dm^2 - a d dm - (k1 + kc) d = 0.
    double dm = (p.luding_k2_max + kc) / (p.luding_k2_max - k1) * d;
    if (dm < dp) {
      const double a = (p.luding_k2_max - k1) / dp;
      dm = 0.5 * (d + std::sqrt(d * d + 4.0 * (k1 + kc) * d / a));
    }
    return {-kc * d, dm, k2_of(p, dm, dp), k2};
  }
  static SOIL_DEM_INLINE NormalResponse respond(const PairParams& p, const ContactInput& c, double* h) {
    const State st = state(p, c, h[0]);
    if (c.dt > 0) h[0] = st.delta_max;
    const double d0 = (1.0 - p.kn_const / st.k2) * st.delta_max;
    const double stretch = c.overlap - d0;
    return {st.f, st.stiffness, p.kt_const, 0.5 * st.k2 * stretch * stretch, p.luding_kc * c.overlap};
  }
  static SOIL_DEM_INLINE NormalResponse respond_const(const PairParams& p, const ContactInput& c,
                                                      const double* h) {
    double tmp = h[0];
    ContactInput c0 = c;
    c0.dt = 0;
    return respond(p, c0, &tmp);
  }
  // Plastic work of the step (J, >= 0 up to the step's round-off): the work of the elastic force
  // over the overlap change (trapezoid) minus the change of the stored energy. Every branch is
  // linear in delta, so on an un/reloading line the two cancel and on the loading and cohesive
  // branches it is the energy the plastic history took. A contact that formed in this step
  // started from delta = 0 with nothing stored.
  static SOIL_DEM_INLINE double plastic_work(const PairParams& p, const ContactInput& c, double dmax_old,
                                             const NormalResponse& now, double approach) {
    if (c.dt <= 0) return 0.0;
    ContactInput c0 = c;
    double dd = approach * c.dt;
    c0.overlap = c.overlap - dd;
    if (c0.overlap < 0) {
      c0.overlap = 0;
      dd = c.overlap;
    }
    const NormalResponse before = respond_const(p, c0, &dmax_old);
    return 0.5 * (before.f_elastic + now.f_elastic) * dd - (now.energy - before.energy);
  }
};

// Per-pair choice among the dry laws and Luding's, for scenes that enable Luding cohesion. The
// dry pairs keep their force; they carry (and ignore) one history slot.
struct CohesiveNormal {
  static constexpr int kHistory = 1;
  static constexpr bool kCohesive = true;
  static constexpr const char* kName = "CohesiveNormal(Luding|Hertz|Linear)";
  static SOIL_DEM_INLINE NormalResponse respond(const PairParams& p, const ContactInput& c, double* h) {
    if (p.cohesion == scene::CohesionModel::luding) return LudingNormal::respond(p, c, h);
    return MixedNormal::respond(p, c);
  }
  static SOIL_DEM_INLINE NormalResponse respond_const(const PairParams& p, const ContactInput& c,
                                                      const double* h) {
    if (p.cohesion == scene::CohesionModel::luding) return LudingNormal::respond_const(p, c, h);
    return MixedNormal::respond(p, c);
  }
  static SOIL_DEM_INLINE double plastic_work(const PairParams& p, const ContactInput& c, double dmax_old,
                                             const NormalResponse& now, double approach) {
    if (p.cohesion == scene::CohesionModel::luding) return LudingNormal::plastic_work(p, c, dmax_old, now, approach);
    return 0.0;
  }
};

struct NoCohesion {
  static constexpr int kHistory = 0;
  static constexpr bool kLongRange = false;
  static constexpr const char* kName = "";
};

// Linear capillary cohesion (Obermayr & Dressler n.d., "cohesive soil"): an attraction c(delta)
// that grows linearly as the surfaces approach, from 0 at the rupture gap d_r to f_c at contact,
// and stays f_c while they overlap, so the bridge pulls before the contact forms and after it
// parts:
//   c = f_c                        delta >= 0
//   c = f_c (1 + delta / d_r)      -d_r < delta < 0
//   c = 0                          delta <= -d_r.
// Its potential (dU/d delta = +c, zero beyond d_r) is -f_c (d_r/2 + delta) in contact and
// -f_c (d_r + delta)^2 / (2 d_r) in the gap. Pairs with f_c = 0 get no attraction.
struct LinearCapillary {
  static constexpr int kHistory = 0;
  static constexpr bool kLongRange = true;
  static constexpr const char* kName = "LinearCapillary";
  static SOIL_DEM_INLINE double force(const PairParams& p, double delta) {
    if (delta >= 0) return p.capillary_force;
    if (delta <= -p.capillary_rupture) return 0.0;
    return p.capillary_force * (1.0 + delta / p.capillary_rupture);
  }
  static SOIL_DEM_INLINE double energy(const PairParams& p, double delta) {
    if (delta >= 0) return -p.capillary_force * (0.5 * p.capillary_rupture + delta);
    if (delta <= -p.capillary_rupture) return 0.0;
    const double s = p.capillary_rupture + delta;
    return -p.capillary_force * s * s / (2.0 * p.capillary_rupture);
  }
};

// Carries a stored spring into the current tangent plane keeping its length; returns the old
// squared length. When the out-of-plane part is below round-off the rescale is skipped.
SOIL_DEM_INLINE double rotate_into_plane(Vec3& xi, const Vec3& n) {
  const double len2_old = xi.squaredNorm();
  const double xn = xi.dot(n);
  if (xn * xn > 1e-15 * len2_old) {
    xi -= xn * n;
    const double len2 = xi.squaredNorm();
    if (len2 > 0) xi *= std::sqrt(len2_old / len2);
  } else {
    xi -= xn * n;
  }
  return len2_old;
}

// Turns a tangent-plane spring (xi . n = 0) about n by `angle`: the spring is attached to the
// contact patch, which turns with the pair's mean spin about the normal (Yade's ScGeom twist,
// LIGGGHTS' tangential history rotation: 0.5 (w_i + w_j) . n dt). Without it a pair spinning
// together about n drags its stretched spring across the patch and the force turns against them.
// Cayley form of the rotation, by 2 atan(angle / 2) = angle (1 - angle^2 / 12 + ...): exactly
// orthogonal, so the length (the stored energy) is kept to round-off, with one division and no
// sin or cos in the inner loop.
SOIL_DEM_INLINE void twist_with_pair(Vec3& xi, const Vec3& n, double angle) {
  const double t = 0.5 * angle;
  const double s = 1.0 / (1.0 + t * t);
  xi = ((1.0 - t * t) * s) * xi + (2.0 * t * s) * n.cross(xi);
}

// Mindlin's k_t grows with the overlap. A spring kept as a displacement in the total form
// f_t = -k_t(delta) xi gains 0.5 (k_t,new - k_t,old) |xi|^2 at fixed xi whenever the overlap grows,
// with no work done (docs/contact-models.md, measured). The incremental form with rescale on
// unloading (LAMMPS granular `mindlin_rescale/force`, which bench/oblique_peer reproduces to 2-3
// digits; its `mindlin_rescale` keeps a displacement) instead keeps the force while loading,
// f_new = f_old - k_t,new v_t dt, and scales it by k_t,new / k_t,old while unloading: in the stored
// displacement xi = -f / k_t both are xi *= min(k_t,old / k_t,new, 1). Either way the spring
// energy can only fall; the J it loses is returned (booked as dissipation by the kernels).
// kt_ratio = k_t,old / k_t,new; 1 for the linear laws.
SOIL_DEM_INLINE double rescale_spring(Vec3& xi, double kt, double kt_ratio) {
  const double keep = kt_ratio < 1.0 ? kt_ratio : 1.0;
  const double lost = 0.5 * kt * xi.squaredNorm() * (kt_ratio - keep * keep);
  xi *= keep;
  return lost;
}

// Energy the Coulomb cap takes from a spring of stiffness k in one step: the frictional work,
// the spring's mean force over the step times the slip, with xi0 the spring at the start of the
// step, xi_trial = xi0 + v_t dt the uncapped and xi = -f / k the capped spring; the slip is the
// part of the step's displacement the spring did not take, xi_trial - xi:
//   0.5 k (xi0 + xi) . (xi_trial - xi).
// With it the spring's energy change plus this work is 0.5 k (xi0 + xi) . v_t dt, the trapezoidal
// work of the spring force over the step, in sliding steps as in sticking ones and as for a
// linear normal spring: the balance then sees a capped spring exactly as an elastic one. The
// two other readings are off by a finite amount per step: the difference of the trial and the
// capped elastic energies, 0.5 k (|xi_trial|^2 - |xi|^2), books the trapezoidal work of the
// uncapped force, 0.5 k |v_t dt|^2 too much in every step of steady sliding; the end-of-step force
// times the slip misses 0.5 k |xi - xi0|^2, which is large at the onset of sliding, where the
// dashpot share of the capped force loads the spring in one step.
SOIL_DEM_INLINE double slip_work(double k, const Vec3& xi0, const Vec3& xi_trial, const Vec3& xi) {
  return 0.5 * k * (xi0 + xi).dot(xi_trial - xi);
}

struct NoTangential {
  static constexpr int kHistory = 0;
  static constexpr const char* kName = "";
};

// Tangential spring with history and a Coulomb cap |f_t| <= mu f_n (Cundall & Strack 1979;
// Obermayr & Dressler n.d., eq. 2). The stored spring is carried into the current tangent plane
// with its length kept, so a rotating contact neither loses nor gains elastic energy from the
// projection, and turned about the normal with the pair's mean spin (twist_with_pair). With
// Mindlin's k_t it is the incremental spring with rescale (rescale_spring).
struct CoulombTangential {
  static constexpr int kHistory = 3;
  static constexpr const char* kName = "CoulombTangential";
  template <bool kObserve>
  static SOIL_DEM_INLINE void apply(const PairParams& p, const ContactInput& c, double kt, double kt_ratio,
                                    double fn, double cn, double* h, ContactOutput& out) {
    Vec3 xi(h[0], h[1], h[2]);
    rotate_into_plane(xi, c.n);
    twist_with_pair(xi, c.n, c.w_mean.dot(c.n) * c.dt);
    const double rescaled = rescale_spring(xi, kt, kt_ratio);
    const Vec3 xi0 = xi;
    const Vec3 vt = c.v_rel - c.v_rel.dot(c.n) * c.n;
    xi += vt * c.dt;
    const Vec3 xi_trial = xi;
    // c_t = 2 zeta sqrt(m* k_t) = c_n sqrt(k_t / S_n), and k_t / S_n is fixed per pair.
    const double ct = cn * p.tangential_damping_scale;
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

struct NoRolling {
  static constexpr int kHistory = 0;
  static constexpr const char* kName = "";
};

// Rolling resistance as an elastic-perfectly-plastic spring on the accumulated rolling
// displacement (Obermayr & Dressler n.d., eq. 3; Luding 2008): v_r = -R* (w_i - w_j) x n, f_r =
// -k_r xi_r - c_r v_r capped at mu_r f_n, torque on i = -R* n x f_r. The spring is k_r = k_t as in
// Obermayr & Dressler n.d.; the dashpot is a fraction of critical damping of the rolling mode
// (I*/R*^2 against k_r).
struct SpringRolling {
  static constexpr int kHistory = 3;
  static constexpr const char* kName = "SpringRolling";
  template <bool kObserve>
  static SOIL_DEM_INLINE void apply(const PairParams& p, const ContactInput& c, double kt, double kt_ratio,
                                    double fn, double /*cn*/, double* h, ContactOutput& out) {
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
      return Normal::respond(p, c, h + kNormalOffset);
    } else {
      (void)h;
      return Normal::respond(p, c);
    }
  }
  static SOIL_DEM_INLINE NormalResponse normal_const(const PairParams& p, const ContactInput& c,
                                                     const double* h) {
    if constexpr (Normal::kHistory > 0) {
      return Normal::respond_const(p, c, h + kNormalOffset);
    } else {
      (void)h;
      return Normal::respond(p, c);
    }
  }

  // A pair whose surfaces are apart (c.overlap < 0) but within the cohesion's reach: attraction
  // only, no dashpot and no friction (their springs start when the surfaces touch).
  static SOIL_DEM_INLINE ContactOutput evaluate_separated(const PairParams& p, const ContactInput& c) {
    ContactOutput out;
    if constexpr (kLongRange) {
      const double fc = Cohesion::force(p, c.overlap);
      out.normal_force = -fc;
      out.force_i = fc * c.n;
    }
    return out;
  }
  static SOIL_DEM_INLINE double separated_energy(const PairParams& p, double overlap) {
    if constexpr (kLongRange) {
      return Cohesion::energy(p, overlap);
    } else {
      (void)p;
      (void)overlap;
      return 0.0;
    }
  }

  // Normal force with a viscous dashpot c_n = 2 zeta sqrt(m* S_n) (Cundall & Strack for the
  // linear law; for Hertz the same form with zeta from hertz_damping_ratio, which is the Tsuji
  // et al. 1992 delta^1/4 damping with an exact restitution map).
  template <bool kObserve>
  static SOIL_DEM_INLINE ContactOutput evaluate(const PairParams& p, const ContactInput& c, double* h) {
    ContactOutput out;
    double dmax_old = 0;  // Luding's history before this step, for its plastic work
    if constexpr (kObserve && Normal::kHistory > 0) dmax_old = h[kNormalOffset];
    const NormalResponse nr = normal(p, c, h);
    const double approach = c.v_rel.dot(c.n);  // d(delta)/dt
    const double cn = 2.0 * p.damping_ratio * std::sqrt(c.m_eff * nr.stiffness);
    double fn = nr.f_elastic + cn * approach;
    // A dry contact cannot pull: the Hertz dashpot is not allowed to make the normal force
    // tensile at the end of an impact (its restitution map accounts for this). The linear law
    // keeps the classical unclamped dashpot, whose closed forms are its verification reference.
    if (p.no_tension && fn < 0) fn = 0;
    const double fn_contact = fn;
    if constexpr (kLongRange) fn -= Cohesion::force(p, c.overlap);
    out.normal_force = fn;
    out.force_i = -fn * c.n;
    if constexpr (kObserve) {
      out.normal_damping_work = (fn_contact - nr.f_elastic) * approach * c.dt;  // the dashpot's share
      if constexpr (Normal::kHistory > 0) out.friction_work += Normal::plastic_work(p, c, dmax_old, nr, approach);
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
      if (nr.kt_exponent != 0.0 && c.dt > 0) {
        const double rel = 1.0 - approach * c.dt / c.overlap;  // delta_old / delta
        if (rel > 0) kt_ratio = nr.kt_exponent == 0.5 ? std::sqrt(rel) : std::pow(rel, nr.kt_exponent);
      }
      Tangential::template apply<kObserve>(p, c, nr.kt, kt_ratio, fn_limit, cn, h + kTangentialOffset, out);
    }
    if constexpr (kHasRolling) {
      Rolling::template apply<kObserve>(p, c, nr.kt, kt_ratio, fn_limit, cn, h + kRollingOffset, out);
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
    if constexpr (kLongRange) e.normal += Cohesion::energy(p, c.overlap);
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
