#include "soil_dem/labtest/results.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "../io/h5.h"

namespace soil_dem::labtest {

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string pressure_tag(double pa) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%gkPa", pa * 1e-3);
  return buf;
}

Curve curve_of(const TestRun& run) {
  Curve c;
  for (const TestRow& r : run.rows) {
    c.e1.push_back(r.axial_strain);
    c.ev.push_back(r.volumetric_strain);
    c.s1.push_back(r.s1);
    c.s3.push_back(r.s3);
    c.p.push_back(r.p);
  }
  return c;
}

// The row columns, in the order of the CSV and the HDF5 datasets.
struct Column {
  const char* name;
  const char* units;
  double TestRow::*field;
};
const Column kColumns[] = {
    {"axial_strain", "1", &TestRow::axial_strain},
    {"volumetric_strain", "1", &TestRow::volumetric_strain},
    {"s1_Pa", "Pa", &TestRow::s1},
    {"s2_Pa", "Pa", &TestRow::s2},
    {"s3_Pa", "Pa", &TestRow::s3},
    {"q_Pa", "Pa", &TestRow::q},
    {"p_Pa", "Pa", &TestRow::p},
    {"inertial_number", "1", &TestRow::inertial_number},
    {"porosity", "1", &TestRow::porosity},
    {"time_s", "s", &TestRow::time},
};

}  // namespace

LabtestResult analyse(const LabtestConfig& cfg, std::vector<TestRun> runs) {
  LabtestResult r;
  r.kind = cfg.kind;
  r.cell = cfg.cell_shape;
  r.runs = std::move(runs);
  std::vector<double> s1p, s3p, s1r, s3r, pr, qr;
  for (const TestRun& run : r.runs) {
    const CurveProperties cp = fit_curve(curve_of(run), cfg.residual_fraction, cfg.dilatancy_window);
    r.properties.push_back(cp);
    s1p.push_back(cp.s1_peak);
    s3p.push_back(cp.s3_peak);
    s1r.push_back(cp.s1_residual);
    s3r.push_back(cp.s3_residual);
    pr.push_back(cp.p_residual);
    qr.push_back(cp.q_residual);
    const double e_end = run.rows.back().axial_strain;
    const double e_res = e_end - cfg.residual_fraction * e_end;
    double n = 0;
    long k = 0;
    for (const TestRow& row : run.rows) {
      r.max_inertial_number = std::max(r.max_inertial_number, row.inertial_number);
      if (row.axial_strain < e_res) continue;
      n += row.porosity;
      ++k;
    }
    n /= static_cast<double>(k);
    r.void_ratio_residual.push_back(n / (1 - n));
  }
  if (r.runs.size() >= 2) {
    r.peak_envelope = fit_mohr_coulomb(s1p, s3p);
    r.residual_envelope = fit_mohr_coulomb(s1r, s3r);
  }
  r.critical_state = fit_critical_state(pr, qr, r.void_ratio_residual);
  return r;
}

std::string format_properties(const LabtestResult& r) {
  std::ostringstream o;
  char buf[512];
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const TestRun& run = r.runs[k];
    const CurveProperties& p = r.properties[k];
    std::snprintf(buf, sizeof buf,
                  "  sigma3 %g kPa: consolidated in %.4g s (porosity %.4f); q peak %.4g kPa at e1 %.4f;"
                  " phi peak %.2f deg, residual %.2f deg (q %.4g kPa, p %.4g kPa, e %.4f);"
                  " E50 %.4g MPa; psi %.2f deg (dev/de1 %.3f at e1 %.3f)\n",
                  run.confining * 1e-3, run.consolidation.time, run.consolidation.porosity, p.q_peak * 1e-3,
                  p.e1_peak, p.phi_peak * kDeg, p.phi_residual * kDeg, p.q_residual * 1e-3, p.p_residual * 1e-3,
                  r.void_ratio_residual[k], p.e50 * 1e-6, p.psi * kDeg, p.dilation_slope, p.e1_dilation);
    o << buf;
  }
  if (r.peak_envelope) {
    std::snprintf(buf, sizeof buf, "  Mohr-Coulomb peak:     phi %.2f deg, c %.4g kPa\n",
                  r.peak_envelope->phi * kDeg, r.peak_envelope->cohesion * 1e-3);
    o << buf;
    std::snprintf(buf, sizeof buf, "  Mohr-Coulomb residual: phi %.2f deg, c %.4g kPa\n",
                  r.residual_envelope->phi * kDeg, r.residual_envelope->cohesion * 1e-3);
    o << buf;
  }
  const CriticalStateLine& c = r.critical_state;
  // sin phi = 3M / (6 + M) holds for axisymmetric compression only.
  if (r.kind == LabtestKind::triaxial)
    std::snprintf(buf, sizeof buf, "  critical state: M %.4f (phi_cs %.2f deg)", c.m, c.phi * kDeg);
  else
    std::snprintf(buf, sizeof buf, "  critical state: M %.4f (q/p in plane strain; phi: the residual angles above)", c.m);
  o << buf;
  if (c.has_void_line) {
    std::snprintf(buf, sizeof buf, "; e = %.4f - %.4f ln(p / 1 kPa)", c.gamma, c.lambda);
    o << buf;
  }
  o << "\n";
  std::snprintf(buf, sizeof buf, "  inertial number: at most %.3g\n", r.max_inertial_number);
  o << buf;
  return o.str();
}

std::vector<std::string> write_results(const std::string& dir, const LabtestResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  const std::string kind = kind_name(r.kind);
  std::vector<std::string> written;
  for (const TestRun& run : r.runs) {
    const std::string path = dir + "/" + kind + "_" + pressure_tag(run.confining) + ".csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << kColumns[c].name;
    out << "\n";
    for (const TestRow& row : run.rows) {
      for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << row.*kColumns[c].field;
      out << "\n";
    }
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  {
    const std::string path = dir + "/" + kind + "_properties.csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    out << "sigma3_Pa,q_peak_Pa,e1_peak,phi_peak_deg,q_residual_Pa,p_residual_Pa,phi_residual_deg,"
           "void_ratio_residual,e50_Pa,psi_deg,dilation_slope,consolidation_time_s,consolidated_porosity\n";
    for (std::size_t k = 0; k < r.runs.size(); ++k) {
      const CurveProperties& p = r.properties[k];
      out << r.runs[k].confining << "," << p.q_peak << "," << p.e1_peak << "," << p.phi_peak * kDeg << ","
          << p.q_residual << "," << p.p_residual << "," << p.phi_residual * kDeg << "," << r.void_ratio_residual[k]
          << "," << p.e50 << "," << p.psi * kDeg << "," << p.dilation_slope << "," << r.runs[k].consolidation.time
          << "," << r.runs[k].consolidation.porosity << "\n";
    }
    written.push_back(path);
  }
  const std::string h5path = dir + "/" + kind + ".h5";
  io::h5::File f(h5path, "lab test file");
  io::h5::Id file = f.create();
  f.attr(file, "kind", kind);
  f.attr(file, "cell", std::string(r.cell == CellShape::cylinder ? "cylinder" : "box"));
  io::h5::Id tests = f.create_group(file, "tests");
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const TestRun& run = r.runs[k];
    const CurveProperties& p = r.properties[k];
    io::h5::Id g = f.create_group(tests, std::to_string(k));
    f.attr(g, "confining_pressure_Pa", run.confining);
    f.attr(g, "axial_strain_rate_per_s", run.axial_strain_rate);
    f.attr(g, "mean_diameter_m", run.grains.mean_diameter);
    f.attr(g, "grain_density_kg_m3", run.grains.density);
    f.attr(g, "particles", static_cast<long long>(run.grains.count));
    f.attr(g, "consolidation_time_s", run.consolidation.time);
    f.attr(g, "consolidated_porosity", run.consolidation.porosity);
    const Vec3& peak = run.consolidation.peak_stress;
    f.attr(g, "consolidation_peak_stress_Pa", std::vector<double>{peak.x(), peak.y(), peak.z()});
    for (const Column& c : kColumns) {
      std::vector<double> v;
      for (const TestRow& row : run.rows) v.push_back(row.*c.field);
      f.doubles(g, c.name, v, 0, c.units);
    }
    io::h5::Id fit = f.create_group(g, "fit");
    f.doubles(fit, "q_peak_Pa", {p.q_peak}, 0, "Pa");
    f.doubles(fit, "axial_strain_at_peak", {p.e1_peak}, 0, "1");
    f.doubles(fit, "phi_peak_rad", {p.phi_peak}, 0, "rad");
    f.doubles(fit, "q_residual_Pa", {p.q_residual}, 0, "Pa");
    f.doubles(fit, "p_residual_Pa", {p.p_residual}, 0, "Pa");
    f.doubles(fit, "phi_residual_rad", {p.phi_residual}, 0, "rad");
    f.doubles(fit, "void_ratio_residual", {r.void_ratio_residual[k]}, 0, "1");
    f.doubles(fit, "e50_Pa", {p.e50}, 0, "Pa");
    f.doubles(fit, "psi_rad", {p.psi}, 0, "rad");
  }
  io::h5::Id all = f.create_group(file, "fit");
  if (r.peak_envelope) {
    f.doubles(all, "mohr_coulomb_peak_phi_rad", {r.peak_envelope->phi}, 0, "rad");
    f.doubles(all, "mohr_coulomb_peak_cohesion_Pa", {r.peak_envelope->cohesion}, 0, "Pa");
    f.doubles(all, "mohr_coulomb_residual_phi_rad", {r.residual_envelope->phi}, 0, "rad");
    f.doubles(all, "mohr_coulomb_residual_cohesion_Pa", {r.residual_envelope->cohesion}, 0, "Pa");
  }
  f.doubles(all, "critical_state_M", {r.critical_state.m}, 0, "1");
  f.doubles(all, "critical_state_phi_rad", {r.critical_state.phi}, 0, "rad");
  if (r.critical_state.has_void_line) {
    f.doubles(all, "critical_state_gamma", {r.critical_state.gamma}, 0, "1");
    f.doubles(all, "critical_state_lambda", {r.critical_state.lambda}, 0, "1");
  }
  f.doubles(all, "max_inertial_number", {r.max_inertial_number}, 0, "1");
  written.push_back(h5path);
  return written;
}

}  // namespace soil_dem::labtest
