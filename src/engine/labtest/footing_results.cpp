#include "soil_dem/labtest/footing_results.h"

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

struct Column {
  const char* name;
  const char* units;
  double FootingRow::*field;
};
const Column kColumns[] = {
    {"settlement_m", "m", &FootingRow::settlement},
    {"settlement_over_B", "1", &FootingRow::relative_settlement},
    {"force_N", "N", &FootingRow::force},
    {"horizontal_force_N", "N", &FootingRow::horizontal_force},
    {"q_Pa", "Pa", &FootingRow::pressure},
    {"q_over_gamma_B", "1", &FootingRow::normalised},
    {"time_s", "s", &FootingRow::time},
};

}  // namespace

double biaxial_friction_angle(const std::string& path) {
  const std::string key = "labtest.friction_angle_from: ";
  try {
    io::h5::File f(path, "lab test file");
    io::h5::Id file = f.open_read();
    if (f.exists(file, "fit") && f.exists(file, "fit/mohr_coulomb_peak_phi_rad"))
      return f.read_doubles(file, "fit/mohr_coulomb_peak_phi_rad").at(0);
    return f.read_doubles(file, "tests/0/fit/phi_peak_rad").at(0);
  } catch (const Error& e) {
    throw Error(key + path + ": not the results of `soil_dem labtest biaxial` (" + e.what() + ")");
  }
}

FootingResult analyse_footing(const LabtestConfig& cfg, FootingRun run) {
  const FootingConfig& f = cfg.footing;
  FootingResult r;
  r.formula = f.n_gamma;
  std::vector<double> s, q;
  for (const FootingRow& row : run.rows) {
    s.push_back(row.relative_settlement);
    q.push_back(row.pressure);
  }
  r.ultimate = ultimate_load(s, q, f.peak_drop, f.ultimate_settlement, f.peak);
  const double gb = run.bed.unit_weight * run.width;
  r.n_gamma = 2 * r.ultimate.q / gb;
  if (!(r.n_gamma > 0))
    throw Error("labtest.width: the footing carried no load at s/B = " + std::to_string(r.ultimate.settlement));
  r.back_friction_angle = friction_angle_for_ngamma(r.formula, r.n_gamma);
  if (f.friction_angle) {
    r.friction_angle = *f.friction_angle;
    r.friction_angle_source = "labtest.friction_angle";
  } else if (!f.friction_angle_from.empty()) {
    r.friction_angle = biaxial_friction_angle(f.friction_angle_from);
    r.friction_angle_source = f.friction_angle_from;
  }
  if (r.friction_angle) {
    r.n_gamma_formula = bearing_factor_ngamma(r.formula, *r.friction_angle);
    r.q_u_formula = 0.5 * gb * r.n_gamma_formula;
  }
  r.run = std::move(run);
  return r;
}

std::string format_footing(const FootingResult& r) {
  const FootingRun& run = r.run;
  const FootingBed& bed = run.bed;
  std::ostringstream o;
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "  bed: %zu grains (d %.4g mm), gamma %.5g kN/m^3, porosity %.4f, %.4g mm deep (mean surface);"
                " thickness t %.4g mm\n",
                bed.grains.count, bed.grains.mean_diameter * 1e3, bed.unit_weight * 1e-3, bed.porosity,
                (bed.surface - bed.floor) * 1e3, bed.thickness * 1e3);
  o << buf;
  if (std::isfinite(bed.strike_level)) {
    std::snprintf(buf, sizeof buf, "  struck off at z = %.5g m: %ld grains removed, settled for %.3g s\n",
                  bed.strike_level, bed.struck_off, bed.strike_settle_time);
    o << buf;
  }
  std::snprintf(buf, sizeof buf,
                "  footing B %.4g mm at %.4g mm/s: inertial number %.3g, v/sqrt(gB) %.3g; first contact %.3g mm below"
                " the highest grain's top; %zu rows, %ld steps\n",
                run.width * 1e3, run.speed * 1e3, run.inertial_number, run.froude, run.approach * 1e3, run.rows.size(),
                run.steps);
  o << buf;
  std::snprintf(buf, sizeof buf, "  q_u %.5g kPa (%s at s/B = %.4f), q_u/(gamma B) %.4g\n", r.ultimate.q * 1e-3,
                r.ultimate.peak ? "peak" : "no peak: q", r.ultimate.settlement,
                r.ultimate.q / (bed.unit_weight * run.width));
  o << buf;
  std::snprintf(buf, sizeof buf, "  N_gamma measured 2 q_u/(gamma B) = %.4g: %s's N_gamma at phi = %.2f deg\n",
                r.n_gamma, formula_name(r.formula), r.back_friction_angle * kDeg);
  o << buf;
  if (r.friction_angle) {
    std::snprintf(buf, sizeof buf,
                  "  at phi = %.2f deg (%s): %s N_gamma %.4g, q_u = 0.5 gamma B N_gamma = %.5g kPa;"
                  " measured / formula %.3f\n",
                  *r.friction_angle * kDeg, r.friction_angle_source.c_str(), formula_name(r.formula),
                  r.n_gamma_formula, r.q_u_formula * 1e-3, r.n_gamma / r.n_gamma_formula);
    o << buf;
  }
  return o.str();
}

std::vector<std::string> write_footing(const std::string& dir, const FootingResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  const FootingRun& run = r.run;
  const FootingBed& bed = run.bed;
  std::vector<std::string> written;
  {
    const std::string path = dir + "/footing.csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << kColumns[c].name;
    out << "\n";
    for (const FootingRow& row : run.rows) {
      for (std::size_t c = 0; c < std::size(kColumns); ++c) out << (c ? "," : "") << row.*kColumns[c].field;
      out << "\n";
    }
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  {
    const std::string path = dir + "/footing_properties.csv";
    std::ofstream out(path);
    if (!out) throw Error(path + ": cannot write");
    out.precision(10);
    out << "property,value,units\n";
    out << "width," << run.width << ",m\n";
    out << "speed," << run.speed << ",m/s\n";
    out << "thickness," << bed.thickness << ",m\n";
    out << "unit_weight," << bed.unit_weight << ",N/m^3\n";
    out << "porosity," << bed.porosity << ",1\n";
    out << "bed_depth," << bed.surface - bed.floor << ",m\n";
    out << "approach," << run.approach << ",m\n";
    if (std::isfinite(bed.strike_level)) {
      out << "strike_level," << bed.strike_level << ",m\n";
      out << "struck_off_grains," << bed.struck_off << ",1\n";
    }
    out << "q_u," << r.ultimate.q << ",Pa\n";
    out << "settlement_over_B_at_q_u," << r.ultimate.settlement << ",1\n";
    out << "q_u_is_peak," << (r.ultimate.peak ? 1 : 0) << ",1\n";
    out << "n_gamma_measured," << r.n_gamma << ",1\n";
    out << "friction_angle_back_calculated," << r.back_friction_angle * kDeg << ",deg\n";
    if (r.friction_angle) {
      out << "friction_angle," << *r.friction_angle * kDeg << ",deg\n";
      out << "n_gamma_formula," << r.n_gamma_formula << ",1\n";
      out << "q_u_formula," << r.q_u_formula << ",Pa\n";
    }
    out << "inertial_number," << run.inertial_number << ",1\n";
    out << "froude_number," << run.froude << ",1\n";
    if (!out) throw Error(path + ": write failed");
    written.push_back(path);
  }
  const std::string h5path = dir + "/footing.h5";
  io::h5::File f(h5path, "lab test file");
  io::h5::Id file = f.create();
  f.attr(file, "kind", "footing");
  f.attr(file, "n_gamma_formula", formula_name(r.formula));
  {
    io::h5::Id g = f.create_group(file, "test");
    f.attr(g, "width_m", run.width);
    f.attr(g, "speed_m_per_s", run.speed);
    f.attr(g, "thickness_m", bed.thickness);
    f.attr(g, "unit_weight_N_per_m3", bed.unit_weight);
    f.attr(g, "porosity", bed.porosity);
    f.attr(g, "mean_diameter_m", bed.grains.mean_diameter);
    f.attr(g, "grain_density_kg_per_m3", bed.grains.density);
    f.attr(g, "particles", static_cast<long long>(bed.grains.count));
    if (std::isfinite(bed.strike_level)) {
      f.attr(g, "strike_level_m", bed.strike_level);
      f.attr(g, "struck_off_grains", static_cast<long long>(bed.struck_off));
    }
    for (const Column& c : kColumns) {
      std::vector<double> v;
      for (const FootingRow& row : run.rows) v.push_back(row.*c.field);
      f.doubles(g, c.name, v, 0, c.units);
    }
  }
  {
    io::h5::Id g = f.create_group(file, "fit");
    f.doubles(g, "q_u_Pa", {r.ultimate.q}, 0, "Pa");
    f.doubles(g, "settlement_over_B_at_q_u", {r.ultimate.settlement}, 0, "1");
    f.doubles(g, "q_u_is_peak", {r.ultimate.peak ? 1.0 : 0.0}, 0, "1");
    f.doubles(g, "n_gamma_measured", {r.n_gamma}, 0, "1");
    f.doubles(g, "friction_angle_back_calculated_rad", {r.back_friction_angle}, 0, "rad");
    if (r.friction_angle) {
      f.doubles(g, "friction_angle_rad", {*r.friction_angle}, 0, "rad");
      f.doubles(g, "n_gamma_formula", {r.n_gamma_formula}, 0, "1");
      f.doubles(g, "q_u_formula_Pa", {r.q_u_formula}, 0, "Pa");
    }
    f.doubles(g, "inertial_number", {run.inertial_number}, 0, "1");
    f.doubles(g, "froude_number", {run.froude}, 0, "1");
  }
  {
    // The mechanism: displacements from the start of the loading to the row of q_u.
    const DisplacementField& d = run.fields.at(r.ultimate.row);
    io::h5::Id g = f.create_group(file, "mechanism");
    f.attr(g, "settlement_m", run.rows.at(r.ultimate.row).settlement);
    f.attr(g, "cell_m", d.cell);
    f.attr(g, "footing_centre_x_m", run.centre);
    f.attr(g, "footing_base_z_m", run.base_level);
    f.attr(g, "description", "mean grain displacement since the loading began, by grain position then");
    std::vector<double> x, z, count;
    for (int i = 0; i < d.nx; ++i) x.push_back(d.x0 + (i + 0.5) * d.cell);
    for (int k = 0; k < d.nz; ++k) z.push_back(d.z0 + (k + 0.5) * d.cell);
    for (int c : d.count) count.push_back(c);
    f.doubles(g, "x_m", x, 0, "m");
    f.doubles(g, "z_m", z, 0, "m");
    f.doubles(g, "displacement_x_m", d.ux, static_cast<hsize_t>(d.nx), "m");
    f.doubles(g, "displacement_z_m", d.uz, static_cast<hsize_t>(d.nx), "m");
    f.doubles(g, "grains", count, static_cast<hsize_t>(d.nx), "1");
  }
  written.push_back(h5path);
  return written;
}

}  // namespace soil_dem::labtest
