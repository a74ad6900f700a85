#include "soil_dem/labtest/direct_shear_results.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "../io/h5.h"

namespace soil_dem::labtest {

namespace {

struct Column {
  const char* name;
  const char* units;
  double (*get)(const DirectShearRow&);
};
const Column kColumns[] = {
    {"displacement_m", "m", [](const DirectShearRow& r) { return r.displacement; }},
    {"shear_force_N", "N", [](const DirectShearRow& r) { return r.shear_force; }},
    {"restraint_force_N", "N", [](const DirectShearRow& r) { return r.restraint_force; }},
    {"normal_force_N", "N", [](const DirectShearRow& r) { return r.normal_force; }},
    {"area_m2", "m^2", [](const DirectShearRow& r) { return r.area; }},
    {"shear_stress_Pa", "Pa", [](const DirectShearRow& r) { return r.shear_stress; }},
    {"normal_stress_Pa", "Pa", [](const DirectShearRow& r) { return r.normal_stress; }},
    {"stress_ratio", "1", [](const DirectShearRow& r) { return r.stress_ratio; }},
    {"dilation_m", "m", [](const DirectShearRow& r) { return r.dilation; }},
    {"porosity", "1", [](const DirectShearRow& r) { return r.porosity; }},
    {"inertial_number", "1", [](const DirectShearRow& r) { return r.inertial_number; }},
    {"time_s", "s", [](const DirectShearRow& r) { return r.time; }},
};

constexpr double kDeg = 180.0 / M_PI;
// The criterion of a steady residual (docs/lab-tests.md).
constexpr double kResidualDriftLimit = 0.05;

}  // namespace

DirectShearStrength fit_direct_shear_curve(const DirectShearRun& run, double residual_fraction) {
  const auto& rows = run.rows;
  if (rows.size() < 3) throw Error("direct shear curve: fewer than 3 rows");
  DirectShearStrength s;
  s.normal_stress = run.normal_stress;
  // The peak is where the mobilised friction tau / sigma_n = T / N is largest: under the cap's
  // constant force both stresses grow with u on the corrected area, so the largest tau alone
  // drifts towards the end of the travel (measured on the example: 4.5 mm against 1.4 mm).
  std::size_t peak = 1;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k].stress_ratio > rows[peak].stress_ratio) peak = k;
    s.max_inertial_number = std::max(s.max_inertial_number, rows[k].inertial_number);
  }
  s.ratio_peak = rows[peak].stress_ratio;
  s.tau_peak = rows[peak].shear_stress;
  if (!(s.tau_peak > 0)) throw Error("direct shear curve: the sample never carried shear (peak tau <= 0)");
  s.sigma_peak = rows[peak].normal_stress;
  s.u_peak = rows[peak].displacement;
  const double from = (1 - residual_fraction) * rows.back().displacement;
  std::vector<std::size_t> window;
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (rows[k].displacement >= from) window.push_back(k);
  const double n = static_cast<double>(window.size());
  for (std::size_t k : window) {
    s.tau_residual += rows[k].shear_stress / n;
    s.sigma_residual += rows[k].normal_stress / n;
    s.ratio_residual += rows[k].stress_ratio / n;
  }
  if (window.size() >= 2) {
    const std::size_t half = window.size() / 2;
    double first = 0, second = 0;
    for (std::size_t i = 0; i < half; ++i) first += rows[window[i]].stress_ratio / static_cast<double>(half);
    for (std::size_t i = half; i < window.size(); ++i)
      second += rows[window[i]].stress_ratio / static_cast<double>(window.size() - half);
    s.residual_drift = (second - first) / (0.5 * (first + second));
  }
  s.dilation_end = rows.back().dilation;
  return s;
}

CoulombEnvelope fit_coulomb_envelope(const std::vector<double>& sigma, const std::vector<double>& tau) {
  CoulombEnvelope e;
  const double n = static_cast<double>(sigma.size());
  double ms = 0, mt = 0;
  for (std::size_t k = 0; k < sigma.size(); ++k) {
    ms += sigma[k] / n;
    mt += tau[k] / n;
  }
  double sst = 0, sss = 0;
  for (std::size_t k = 0; k < sigma.size(); ++k) {
    sst += (sigma[k] - ms) * (tau[k] - mt);
    sss += (sigma[k] - ms) * (sigma[k] - ms);
  }
  if (sigma.size() >= 2 && sss > 1e-12 * ms * ms) {
    e.phi = std::atan(sst / sss);
    e.cohesion = mt - ms * sst / sss;
    e.has_cohesion = true;
  } else {
    e.phi = std::atan(mt / ms);
  }
  return e;
}

DirectShearResult analyse_direct_shear(const LabtestConfig& cfg, std::vector<DirectShearRun> runs) {
  DirectShearResult r;
  r.shear_band_thickness = cfg.direct_shear.shear_band_thickness;
  std::vector<double> sp, tp, sr, tr;
  for (const DirectShearRun& run : runs) {
    const DirectShearStrength s = fit_direct_shear_curve(run, cfg.residual_fraction);
    sp.push_back(s.sigma_peak);
    tp.push_back(s.tau_peak);
    sr.push_back(s.sigma_residual);
    tr.push_back(s.tau_residual);
    r.max_inertial_number = std::max(r.max_inertial_number, s.max_inertial_number);
    r.strengths.push_back(s);
  }
  r.peak = fit_coulomb_envelope(sp, tp);
  r.residual = fit_coulomb_envelope(sr, tr);
  r.runs = std::move(runs);
  return r;
}

std::string format_direct_shear(const DirectShearResult& r) {
  std::ostringstream o;
  char buf[512];
  for (const DirectShearStrength& s : r.strengths) {
    std::snprintf(buf, sizeof buf,
                  "  sigma_n %.4g kPa: peak tau %.4g kPa at u = %.4g mm (sigma_n %.4g kPa, peak tau/sigma_n %.4f);"
                  " residual tau %.4g kPa (sigma_n %.4g kPa, tau/sigma_n %.4f, drift %+.1f %% over its window);"
                  " dilation at the end %.4g mm\n",
                  s.normal_stress * 1e-3, s.tau_peak * 1e-3, s.u_peak * 1e3, s.sigma_peak * 1e-3, s.ratio_peak,
                  s.tau_residual * 1e-3, s.sigma_residual * 1e-3, s.ratio_residual, 100 * s.residual_drift,
                  s.dilation_end * 1e3);
    o << buf;
    if (std::abs(s.residual_drift) > kResidualDriftLimit) {
      std::snprintf(buf, sizeof buf,
                    "  warning: at sigma_n %.4g kPa the residual tau/sigma_n still moves by %.1f %% between the two"
                    " halves of its window (more than %.0f %%): not a steady residual; a longer travel"
                    " (labtest.max_displacement) or box settles it\n",
                    s.normal_stress * 1e-3, 100 * std::abs(s.residual_drift), 100 * kResidualDriftLimit);
      o << buf;
    }
  }
  for (const auto& [name, e] : {std::pair<const char*, CoulombEnvelope>{"peak", r.peak}, {"residual", r.residual}}) {
    if (e.has_cohesion)
      std::snprintf(buf, sizeof buf, "  Mohr-Coulomb (%s): phi = %.2f deg, c = %.4g kPa\n", name, e.phi * kDeg,
                    e.cohesion * 1e-3);
    else
      std::snprintf(buf, sizeof buf, "  Mohr-Coulomb (%s, one normal stress: c = 0 assumed): phi = %.2f deg\n",
                    name, e.phi * kDeg);
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "  inertial number: at most %.3g (shear band %g mean diameters)\n",
                r.max_inertial_number, r.shear_band_thickness);
  o << buf;
  return o.str();
}

std::vector<std::string> write_direct_shear(const std::string& dir, const DirectShearResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  std::vector<std::string> written;
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const std::string path = dir + "/direct_shear_" + std::to_string(k + 1) + ".csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << kColumns[c].name;
    out << "\n";
    for (const DirectShearRow& row : r.runs[k].rows) {
      for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << kColumns[c].get(row);
      out << "\n";
    }
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  {
    const std::string path = dir + "/direct_shear_properties.csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    out << "normal_stress_Pa,tau_peak_Pa,sigma_peak_Pa,u_peak_m,ratio_peak,tau_residual_Pa,sigma_residual_Pa,"
           "ratio_residual,dilation_end_m,max_inertial_number,residual_drift\n";
    for (const DirectShearStrength& s : r.strengths)
      out << s.normal_stress << "," << s.tau_peak << "," << s.sigma_peak << "," << s.u_peak << "," << s.ratio_peak
          << "," << s.tau_residual << "," << s.sigma_residual << "," << s.ratio_residual << "," << s.dilation_end
          << "," << s.max_inertial_number << "," << s.residual_drift << "\n";
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  {
    const std::string path = dir + "/direct_shear_envelope.csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    out << "envelope,phi_rad,phi_deg,cohesion_Pa,has_cohesion\n";
    for (const auto& [name, e] : {std::pair<const char*, CoulombEnvelope>{"peak", r.peak}, {"residual", r.residual}})
      out << name << "," << e.phi << "," << e.phi * kDeg << "," << e.cohesion << "," << (e.has_cohesion ? 1 : 0) << "\n";
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  const std::string h5path = dir + "/direct_shear.h5";
  io::h5::File f(h5path, "lab test file");
  io::h5::Id file = f.create();
  f.attr(file, "kind", "direct_shear");
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const DirectShearRun& run = r.runs[k];
    io::h5::Id g = f.create_group(file, "test_" + std::to_string(k + 1));
    f.attr(g, "normal_stress_Pa", run.normal_stress);
    f.attr(g, "shear_speed_m_s", run.shear_speed);
    f.attr(g, "consolidated_height_m", run.h0);
    f.attr(g, "nominal_area_m2", run.area0);
    f.attr(g, "mean_diameter_m", run.grains.mean_diameter);
    f.attr(g, "grain_density_kg_m3", run.grains.density);
    f.attr(g, "particles", static_cast<long long>(run.grains.count));
    f.attr(g, "consolidation_time_s", run.consolidation.time);
    f.attr(g, "consolidated_porosity", run.consolidation.porosity);
    f.attr(g, "max_normal_error", run.max_normal_error);
    f.attr(g, "area_convention", "corrected: width (length - displacement)");
    for (const Column& c : kColumns) {
      std::vector<double> v;
      for (const DirectShearRow& row : run.rows) v.push_back(c.get(row));
      f.doubles(g, c.name, v, 0, c.units);
    }
  }
  io::h5::Id fit = f.create_group(file, "fit");
  std::vector<double> sn, tp, sp, rp, trs, srs, rr, drift;
  for (const DirectShearStrength& s : r.strengths) {
    sn.push_back(s.normal_stress);
    tp.push_back(s.tau_peak);
    sp.push_back(s.sigma_peak);
    rp.push_back(s.ratio_peak);
    trs.push_back(s.tau_residual);
    srs.push_back(s.sigma_residual);
    rr.push_back(s.ratio_residual);
    drift.push_back(s.residual_drift);
  }
  f.doubles(fit, "normal_stress_Pa", sn, 0, "Pa");
  f.doubles(fit, "tau_peak_Pa", tp, 0, "Pa");
  f.doubles(fit, "sigma_peak_Pa", sp, 0, "Pa");
  f.doubles(fit, "ratio_peak", rp, 0, "1");
  f.doubles(fit, "tau_residual_Pa", trs, 0, "Pa");
  f.doubles(fit, "sigma_residual_Pa", srs, 0, "Pa");
  f.doubles(fit, "ratio_residual", rr, 0, "1");
  f.doubles(fit, "residual_drift", drift, 0, "1");
  f.doubles(fit, "phi_peak_rad", {r.peak.phi}, 0, "rad");
  f.doubles(fit, "cohesion_peak_Pa", {r.peak.cohesion}, 0, "Pa");
  f.doubles(fit, "phi_residual_rad", {r.residual.phi}, 0, "rad");
  f.doubles(fit, "cohesion_residual_Pa", {r.residual.cohesion}, 0, "Pa");
  f.doubles(fit, "max_inertial_number", {r.max_inertial_number}, 0, "1");
  written.push_back(h5path);
  return written;
}

}  // namespace soil_dem::labtest
