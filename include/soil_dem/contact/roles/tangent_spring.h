// The tangent-plane spring that the tangential and rolling roles share: carried into the current
// tangent plane, turned with the pair, rescaled with Mindlin's stiffness, and the work its
// Coulomb cap takes.
#pragma once

#include <cmath>

#include "soil_dem/contact/kernel_types.h"

namespace soil_dem::contact {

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

}  // namespace soil_dem::contact
