// Soil properties fitted to element-test curves (definitions in docs/lab-tests.md). Stresses and
// strains are compression positive; angles in radians.
#pragma once

#include <vector>

namespace soil_dem::labtest {

// Mobilised friction angle of a stress state with zero cohesion: sin(phi) = (s1 - s3) / (s1 + s3).
double friction_angle(double s1, double s3);

// Dilatancy angle from the slope r = d(ev)/d(e1) of the volumetric against the axial strain
// (both compression positive; dilation is r < 0): sin(psi) = r / (r - 2) (Vermeer & de Borst
// 1984). Positive for a dilating sample, negative for a contracting one.
double dilatancy_angle(double slope);

// Critical-state friction angle from M = q / p' in triaxial compression: sin(phi) = 3M / (6 + M).
double friction_angle_from_M(double m);

// One curve: axial strain e1, volumetric strain ev, the principal stresses s1 >= s3 and the mean
// stress p, row by row, from the consolidated state (e1 = 0) on.
struct Curve {
  std::vector<double> e1, ev, s1, s3, p;
};

struct CurveProperties {
  double q_peak = 0;           // Pa, largest s1 - s3
  double e1_peak = 0;          // -, where it is reached
  double phi_peak = 0;         // rad, friction_angle at the peak row
  double s1_peak = 0, s3_peak = 0;  // Pa
  double q_residual = 0;       // Pa, mean of s1 - s3 over the residual part
  double p_residual = 0;       // Pa, mean p over the residual part
  double phi_residual = 0;     // rad, friction_angle of the residual means of s1 and s3
  double s1_residual = 0, s3_residual = 0;  // Pa
  double e50 = 0;              // Pa, secant modulus q_peak/2 / e1 where q first reaches q_peak/2
  double dilation_slope = 0;   // -, most negative d(ev)/d(e1) fitted over a window
  double e1_dilation = 0;      // -, centre of that window
  double psi = 0;              // rad, dilatancy_angle(dilation_slope)
};

// residual_fraction: the last part of the e1 range that counts as residual (mean over its rows);
// window: the e1 span of each least-squares slope of ev. Throws Error when the curve has fewer
// than 3 rows, is not increasing in e1, or never loads (q_peak <= 0).
CurveProperties fit_curve(const Curve& c, double residual_fraction, double window);

// Mohr-Coulomb envelope tangent to the circles (s3_k, s1_k): with s = (s1 + s3)/2 and
// t = (s1 - s3)/2, t = c cos(phi) + s sin(phi) by least squares over the tests. Needs >= 2
// tests with distinct s; Error otherwise.
struct MohrCoulomb {
  double cohesion = 0;  // Pa
  double phi = 0;       // rad
};
MohrCoulomb fit_mohr_coulomb(const std::vector<double>& s1, const std::vector<double>& s3);

// Critical-state line through the residual states: q = M p (least squares through the origin;
// one test suffices), and, with >= 2 distinct p, e = Gamma - lambda ln(p / 1 kPa) for the void
// ratios e.
struct CriticalStateLine {
  double m = 0;             // -
  double phi = 0;           // rad, friction_angle_from_M(m)
  bool has_void_line = false;
  double gamma = 0;         // -, void ratio at p = 1 kPa
  double lambda = 0;        // -, slope in e - ln p
};
CriticalStateLine fit_critical_state(const std::vector<double>& p, const std::vector<double>& q,
                                     const std::vector<double>& void_ratio);

}  // namespace soil_dem::labtest
