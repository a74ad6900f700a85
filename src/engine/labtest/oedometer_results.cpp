#include "soil_dem/labtest/oedometer_results.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "../io/h5.h"

namespace soil_dem::labtest {

namespace {

double phase_of(const OedometerRow& r) { return static_cast<double>(static_cast<int>(r.phase)); }

// The row columns, in the order of the CSV and the HDF5 datasets.
struct Column {
  const char* name;
  const char* units;
  double (*get)(const OedometerRow&);
};
const Column kColumns[] = {
    {"phase", "1", phase_of},
    {"displacement_m", "m", [](const OedometerRow& r) { return r.displacement; }},
    {"axial_strain", "1", [](const OedometerRow& r) { return r.axial_strain; }},
    {"top_force_N", "N", [](const OedometerRow& r) { return r.top_force; }},
    {"bottom_force_N", "N", [](const OedometerRow& r) { return r.bottom_force; }},
    {"axial_stress_Pa", "Pa", [](const OedometerRow& r) { return r.axial_stress; }},
    {"lateral_stress_Pa", "Pa", [](const OedometerRow& r) { return r.lateral_stress; }},
    {"inertial_number", "1", [](const OedometerRow& r) { return r.inertial_number; }},
    {"porosity", "1", [](const OedometerRow& r) { return r.porosity; }},
    {"time_s", "s", [](const OedometerRow& r) { return r.time; }},
};

}  // namespace

OedometerCurve curve_of(const OedometerRun& run) {
  OedometerCurve c;
  for (const OedometerRow& r : run.rows) {
    c.strain.push_back(r.axial_strain);
    c.axial.push_back(r.axial_stress);
    c.lateral.push_back(r.lateral_stress);
  }
  c.peak = run.peak_row;
  return c;
}

OedometerResult analyse_oedometer(const LabtestConfig& cfg, OedometerRun run) {
  OedometerResult r;
  r.properties = fit_oedometer(curve_of(run), cfg.oedometer);
  const double floor = kInertialStressFraction * run.target_force / run.area;
  for (const OedometerRow& row : run.rows)
    if (row.phase != OedometerPhase::seated && row.axial_stress >= floor)
      r.max_inertial_number = std::max(r.max_inertial_number, row.inertial_number);
  r.run = std::move(run);
  return r;
}

std::string format_oedometer(const OedometerResult& r) {
  const OedometerRun& run = r.run;
  const OedometerProperties& p = r.properties;
  std::ostringstream o;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "  seated in %.4g s at %.4g kPa (porosity %.4f, height %.4g mm); peak %.4g kN (%.4g kPa) at"
                " axial strain %.4f %%\n",
                run.seating.time, run.seating.stress.z() * 1e-3, run.seating.porosity, run.h0 * 1e3,
                run.peak_force * 1e-3, p.peak_stress * 1e-3, 100 * p.peak_strain);
  o << buf;
  std::snprintf(buf, sizeof buf, "  constrained modulus M: secant over the loading %.4g MPa; tangent", p.secant_modulus * 1e-6);
  o << buf;
  for (std::size_t k = 0; k < p.tangent_stress.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%s %.4g MPa at %.4g kPa", k ? "," : "", p.tangent_modulus[k] * 1e-6,
                  p.tangent_stress[k] * 1e-3);
    o << buf;
  }
  o << "\n";
  std::snprintf(buf, sizeof buf, "  unloading modulus %.4g MPa (secant over the unloading %.4g MPa)\n",
                p.unloading_modulus * 1e-6, p.unloading_secant_modulus * 1e-6);
  o << buf;
  std::snprintf(buf, sizeof buf, "  K0 = s_lateral / s_axial while loading: %.4f\n", p.k0);
  o << buf;
  std::snprintf(buf, sizeof buf, "  residual (plastic) strain %.4f %%, recovered on unloading %.4f %%\n",
                100 * p.residual_strain, 100 * p.recovered_strain);
  o << buf;
  std::snprintf(buf, sizeof buf, "  inertial number: at most %.3g (above %g of the target stress)\n",
                r.max_inertial_number, kInertialStressFraction);
  o << buf;
  return o.str();
}

std::vector<std::string> write_oedometer(const std::string& dir, const OedometerResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  const OedometerRun& run = r.run;
  const OedometerProperties& p = r.properties;
  std::vector<std::string> written;
  {
    const std::string path = dir + "/oedometer.csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << kColumns[c].name;
    out << "\n";
    for (const OedometerRow& row : run.rows) {
      for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << kColumns[c].get(row);
      out << "\n";
    }
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  {
    const std::string path = dir + "/oedometer_properties.csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    out << "property,value,units\n";
    out << "peak_force," << run.peak_force << ",N\n";
    out << "peak_stress," << p.peak_stress << ",Pa\n";
    out << "peak_strain," << p.peak_strain << ",1\n";
    out << "secant_modulus," << p.secant_modulus << ",Pa\n";
    for (std::size_t k = 0; k < p.tangent_stress.size(); ++k) {
      out << "tangent_modulus_at_" << p.tangent_stress[k] << "_Pa," << p.tangent_modulus[k] << ",Pa\n";
    }
    out << "unloading_modulus," << p.unloading_modulus << ",Pa\n";
    out << "unloading_secant_modulus," << p.unloading_secant_modulus << ",Pa\n";
    out << "k0," << p.k0 << ",1\n";
    out << "residual_strain," << p.residual_strain << ",1\n";
    out << "recovered_strain," << p.recovered_strain << ",1\n";
    out << "max_inertial_number," << r.max_inertial_number << ",1\n";
    out << "seated_height," << run.h0 << ",m\n";
    out << "seated_porosity," << run.seating.porosity << ",1\n";
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  const std::string h5path = dir + "/oedometer.h5";
  io::h5::File f(h5path, "lab test file");
  io::h5::Id file = f.create();
  f.attr(file, "kind", "oedometer");
  io::h5::Id g = f.create_group(file, "test");
  f.attr(g, "plate_speed_m_s", run.plate_speed);
  f.attr(g, "target_force_N", run.target_force);
  f.attr(g, "cylinder_radius_m", run.radius);
  f.attr(g, "seated_height_m", run.h0);
  f.attr(g, "mean_diameter_m", run.grains.mean_diameter);
  f.attr(g, "grain_density_kg_m3", run.grains.density);
  f.attr(g, "particles", static_cast<long long>(run.grains.count));
  f.attr(g, "seating_time_s", run.seating.time);
  f.attr(g, "seated_porosity", run.seating.porosity);
  f.attr(g, "peak_row", static_cast<long long>(run.peak_row));
  for (const Column& c : kColumns) {
    std::vector<double> v;
    for (const OedometerRow& row : run.rows) v.push_back(c.get(row));
    f.doubles(g, c.name, v, 0, c.units);
  }
  io::h5::Id fit = f.create_group(file, "fit");
  f.doubles(fit, "peak_force_N", {run.peak_force}, 0, "N");
  f.doubles(fit, "peak_stress_Pa", {p.peak_stress}, 0, "Pa");
  f.doubles(fit, "peak_strain", {p.peak_strain}, 0, "1");
  f.doubles(fit, "secant_modulus_Pa", {p.secant_modulus}, 0, "Pa");
  f.doubles(fit, "tangent_stress_Pa", p.tangent_stress, 0, "Pa");
  f.doubles(fit, "tangent_modulus_Pa", p.tangent_modulus, 0, "Pa");
  f.doubles(fit, "unloading_modulus_Pa", {p.unloading_modulus}, 0, "Pa");
  f.doubles(fit, "unloading_secant_modulus_Pa", {p.unloading_secant_modulus}, 0, "Pa");
  f.doubles(fit, "k0", {p.k0}, 0, "1");
  f.doubles(fit, "residual_strain", {p.residual_strain}, 0, "1");
  f.doubles(fit, "recovered_strain", {p.recovered_strain}, 0, "1");
  f.doubles(fit, "max_inertial_number", {r.max_inertial_number}, 0, "1");
  written.push_back(h5path);
  return written;
}

}  // namespace soil_dem::labtest
