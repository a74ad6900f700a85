#include "soil_dem/labtest/torsional_results.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "../io/h5.h"

namespace soil_dem::labtest {

namespace {

struct RowColumn {
  const char* name;
  const char* units;
  double (*get)(const TorsionalRow&);
};
const RowColumn kRows[] = {
    {"amplitude", "1", [](const TorsionalRow& r) { return static_cast<double>(r.amplitude); }},
    {"cycle", "1", [](const TorsionalRow& r) { return static_cast<double>(r.cycle); }},
    {"time_s", "s", [](const TorsionalRow& r) { return r.time; }},
    {"rotation_rad", "rad", [](const TorsionalRow& r) { return r.rotation; }},
    {"torque_Nm", "N m", [](const TorsionalRow& r) { return r.torque; }},
    {"shear_strain", "1", [](const TorsionalRow& r) { return r.shear_strain; }},
    {"shear_stress_Pa", "Pa", [](const TorsionalRow& r) { return r.shear_stress; }},
    {"vertical_stress_Pa", "Pa", [](const TorsionalRow& r) { return r.vertical_stress; }},
    {"height_m", "m", [](const TorsionalRow& r) { return r.height; }},
};

struct AmplitudeColumn {
  const char* name;
  const char* units;
  double (*get)(const TorsionalAmplitude&);
};
const AmplitudeColumn kAmplitudes[] = {
    {"target_shear_strain", "1", [](const TorsionalAmplitude& a) { return a.target_strain; }},
    {"shear_strain_amplitude", "1", [](const TorsionalAmplitude& a) { return a.strain_amplitude; }},
    {"shear_stress_amplitude_Pa", "Pa", [](const TorsionalAmplitude& a) { return a.stress_amplitude; }},
    {"shear_modulus_Pa", "Pa", [](const TorsionalAmplitude& a) { return a.shear_modulus; }},
    {"damping_ratio", "1", [](const TorsionalAmplitude& a) { return a.damping_ratio; }},
    {"loop_area_J_m3", "J/m^3", [](const TorsionalAmplitude& a) { return a.loop_area; }},
    {"strain_energy_J_m3", "J/m^3", [](const TorsionalAmplitude& a) { return a.strain_energy; }},
    {"natural_frequency_Hz", "Hz", [](const TorsionalAmplitude& a) { return a.natural_frequency; }},
    {"frequency_ratio", "1", [](const TorsionalAmplitude& a) { return a.frequency_ratio; }},
    {"inertial_number", "1", [](const TorsionalAmplitude& a) { return a.inertial_number; }},
    {"vertical_stress_Pa", "Pa", [](const TorsionalAmplitude& a) { return a.mean_vertical_stress; }},
};

template <class T, class Columns>
void write_csv(const std::string& path, const std::vector<T>& items, const Columns& cols) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write");
  out.precision(10);
  for (std::size_t c = 0; c < std::size(cols); ++c) out << (c ? "," : "") << cols[c].name;
  out << "\n";
  for (const T& item : items) {
    for (std::size_t c = 0; c < std::size(cols); ++c) out << (c ? "," : "") << cols[c].get(item);
    out << "\n";
  }
  if (!out) throw Error(path + ": write failed");
}

}  // namespace

double max_frequency_ratio(const TorsionalRun& run) {
  double m = 0;
  for (const TorsionalAmplitude& a : run.amplitudes) m = std::max(m, a.frequency_ratio);
  return m;
}

double max_inertial_number(const TorsionalRun& run) {
  double m = 0;
  for (const TorsionalAmplitude& a : run.amplitudes) m = std::max(m, a.inertial_number);
  return m;
}

std::string format_torsional(const TorsionalRun& run) {
  std::ostringstream o;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "  seated in %.4g s at %.4g kPa vertical, %.4g kPa lateral (porosity %.4f, height %.4g mm);"
                " R = %.4g mm, R_eq = %.4g mm, f = %.4g Hz\n",
                run.seating.time, run.seating.stress.z() * 1e-3, run.seating.stress.x() * 1e-3, run.seating.porosity,
                run.h0 * 1e3, run.radius * 1e3, run.equivalent_radius * 1e3, run.frequency);
  o << buf;
  o << "  gamma_a (target)  gamma_a (measured)  tau_a [kPa]  G [MPa]   D        f/f_1     I\n";
  for (const TorsionalAmplitude& a : run.amplitudes) {
    std::snprintf(buf, sizeof buf, "  %-16.4g  %-18.4g  %-11.4g  %-8.4g  %-7.4f  %-8.3g  %.3g\n", a.target_strain,
                  a.strain_amplitude, a.stress_amplitude * 1e-3, a.shear_modulus * 1e-6, a.damping_ratio,
                  a.frequency_ratio, a.inertial_number);
    o << buf;
  }
  return o.str();
}

std::vector<std::string> write_torsional(const std::string& dir, const TorsionalRun& run) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  std::vector<std::string> written;
  write_csv(dir + "/torsional_shear.csv", run.rows, kRows);
  written.push_back(dir + "/torsional_shear.csv");
  write_csv(dir + "/torsional_shear_properties.csv", run.amplitudes, kAmplitudes);
  written.push_back(dir + "/torsional_shear_properties.csv");
  const std::string h5path = dir + "/torsional_shear.h5";
  io::h5::File f(h5path, "lab test file");
  io::h5::Id file = f.create();
  f.attr(file, "kind", "torsional_shear");
  io::h5::Id g = f.create_group(file, "test");
  f.attr(g, "frequency_Hz", run.frequency);
  f.attr(g, "cylinder_radius_m", run.radius);
  f.attr(g, "equivalent_radius_m", run.equivalent_radius);
  f.attr(g, "seated_height_m", run.h0);
  f.attr(g, "mean_stress_Pa", run.mean_stress);
  f.attr(g, "mean_diameter_m", run.grains.mean_diameter);
  f.attr(g, "grain_density_kg_m3", run.grains.density);
  f.attr(g, "particles", static_cast<long long>(run.grains.count));
  f.attr(g, "seating_time_s", run.seating.time);
  f.attr(g, "seated_porosity", run.seating.porosity);
  f.attr(g, "shear_stress_convention", "uniform over the section: tau = 3 T / (2 pi R^3)");
  f.attr(g, "shear_strain_convention", "gamma = theta R_eq / H");
  for (const RowColumn& c : kRows) {
    std::vector<double> v;
    for (const TorsionalRow& r : run.rows) v.push_back(c.get(r));
    f.doubles(g, c.name, v, 0, c.units);
  }
  io::h5::Id a = f.create_group(file, "amplitudes");
  for (const AmplitudeColumn& c : kAmplitudes) {
    std::vector<double> v;
    for (const TorsionalAmplitude& am : run.amplitudes) v.push_back(c.get(am));
    f.doubles(a, c.name, v, 0, c.units);
  }
  written.push_back(h5path);
  return written;
}

}  // namespace soil_dem::labtest
