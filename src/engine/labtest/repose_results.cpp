#include "soil_dem/labtest/repose_results.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../io/h5.h"

namespace soil_dem::labtest {

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::ofstream open_csv(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot write");
  out.precision(10);
  return out;
}

void close_csv(std::ofstream& out, const std::string& path, std::vector<std::string>& written) {
  out.flush();
  if (!out) throw Error(path + ": write failed");
  written.push_back(path);
}

}  // namespace

ReposeResult summarise_repose(std::vector<ReposeRun> runs) {
  ReposeResult r;
  r.runs = std::move(runs);
  const double n = static_cast<double>(r.runs.size());
  for (const ReposeRun& run : r.runs) {
    r.mean_angle += run.profile.mean_angle / n;
    r.sector_std += run.profile.std_angle / n;
    r.max_inertial_number = std::max(r.max_inertial_number, run.inertial_number);
  }
  if (r.runs.size() > 1) {
    double ss = 0;
    for (const ReposeRun& run : r.runs) ss += (run.profile.mean_angle - r.mean_angle) * (run.profile.mean_angle - r.mean_angle);
    r.seed_std = std::sqrt(ss / (n - 1));
  }
  return r;
}

std::string format_repose(const ReposeResult& r) {
  std::ostringstream o;
  char buf[512];
  for (const ReposeRun& run : r.runs) {
    const HeapProfile& p = run.profile;
    std::snprintf(buf, sizeof buf,
                  "  seed %lu: angle of repose %.2f deg (std over %d of %zu sectors %.2f deg); heap %.2f mm high,"
                  " foot radius %.2f mm; fill %.2f mm high, porosity %.3f; lift %.3g s, settled %.3g s later;"
                  " %ld grains left the domain\n",
                  run.seed, p.mean_angle * kDeg, p.fitted, p.sectors.size(), p.std_angle * kDeg, p.height * 1e3,
                  p.mean_foot_radius * 1e3, run.fill_height * 1e3, run.fill_porosity, run.lift_time, run.settle_time,
                  run.removed);
    o << buf;
  }
  std::snprintf(buf, sizeof buf,
                "  angle of repose %.2f deg, std over %zu seeds %.2f deg, mean std over sectors %.2f deg;"
                " lift inertial number %.3g\n",
                r.mean_angle * kDeg, r.runs.size(), r.seed_std * kDeg, r.sector_std * kDeg, r.max_inertial_number);
  o << buf;
  return o.str();
}

std::vector<std::string> write_repose(const std::string& dir, const ReposeResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create the output folder: " + ec.message());
  std::vector<std::string> written;
  {
    const std::string path = dir + "/repose_profile.csv";
    std::ofstream out = open_csv(path);
    out << "seed,sector,bin,radius_m,height_m,grains,fitted\n";
    for (const ReposeRun& run : r.runs)
      for (std::size_t k = 0; k < run.profile.sectors.size(); ++k) {
        const SectorProfile& s = run.profile.sectors[k];
        for (std::size_t j = 0; j < s.bins.size(); ++j) {
          const ProfileBin& b = s.bins[j];
          if (b.count == 0) continue;
          out << run.seed << "," << k << "," << j << "," << b.radius << "," << b.height << "," << b.count << ","
              << (b.fitted ? 1 : 0) << "\n";
        }
      }
    close_csv(out, path, written);
  }
  {
    const std::string path = dir + "/repose_sectors.csv";
    std::ofstream out = open_csv(path);
    out << "seed,sector,angle_deg,slope,intercept_m,foot_radius_m,points,fitted\n";
    for (const ReposeRun& run : r.runs)
      for (std::size_t k = 0; k < run.profile.sectors.size(); ++k) {
        const SectorProfile& s = run.profile.sectors[k];
        out << run.seed << "," << k << "," << s.angle * kDeg << "," << s.slope << "," << s.intercept << ","
            << s.foot_radius << "," << s.points << "," << (s.ok ? 1 : 0) << "\n";
      }
    close_csv(out, path, written);
  }
  {
    // Row 1 is the summary over the seeds (seed -1): the row that `soil_dem calibrate` reads.
    const std::string path = dir + "/repose_properties.csv";
    std::ofstream out = open_csv(path);
    out << "seed,heaps,repose_angle_deg,seed_std_deg,sector_std_deg,heap_height_m,foot_radius_m,fill_height_m,"
           "fill_porosity,lift_time_s,settle_time_s,inertial_number,froude_number,removed_grains\n";
    double height = 0, foot = 0, fill = 0, porosity = 0, lift = 0, settle = 0, froude = 0, removed = 0;
    const double n = static_cast<double>(r.runs.size());
    for (const ReposeRun& run : r.runs) {
      height += run.profile.height / n;
      foot += run.profile.mean_foot_radius / n;
      fill += run.fill_height / n;
      porosity += run.fill_porosity / n;
      lift += run.lift_time / n;
      settle += run.settle_time / n;
      froude += run.froude / n;
      removed += static_cast<double>(run.removed) / n;
    }
    out << -1 << "," << r.runs.size() << "," << r.mean_angle * kDeg << "," << r.seed_std * kDeg << ","
        << r.sector_std * kDeg << "," << height << "," << foot << "," << fill << "," << porosity << "," << lift << ","
        << settle << "," << r.max_inertial_number << "," << froude << "," << removed << "\n";
    for (const ReposeRun& run : r.runs)
      out << run.seed << ",1," << run.profile.mean_angle * kDeg << ",0," << run.profile.std_angle * kDeg << ","
          << run.profile.height << "," << run.profile.mean_foot_radius << "," << run.fill_height << ","
          << run.fill_porosity << "," << run.lift_time << "," << run.settle_time << "," << run.inertial_number << ","
          << run.froude << "," << run.removed << "\n";
    close_csv(out, path, written);
  }
  const std::string h5path = dir + "/repose.h5";
  io::h5::File f(h5path, "lab test file");
  io::h5::Id file = f.create();
  f.attr(file, "kind", "repose");
  {
    io::h5::Id g = f.create_group(file, "fit");
    f.doubles(g, "repose_angle_rad", {r.mean_angle}, 0, "rad");
    f.doubles(g, "seed_std_rad", {r.seed_std}, 0, "rad");
    f.doubles(g, "sector_std_rad", {r.sector_std}, 0, "rad");
    f.doubles(g, "inertial_number", {r.max_inertial_number}, 0, "1");
  }
  io::h5::Id heaps = f.create_group(file, "heaps");
  for (const ReposeRun& run : r.runs) {
    io::h5::Id g = f.create_group(heaps, "seed_" + std::to_string(run.seed));
    f.attr(g, "seed", static_cast<long long>(run.seed));
    f.attr(g, "floor_z_m", run.floor);
    f.attr(g, "centre_x_m", run.settings.centre_x);
    f.attr(g, "centre_y_m", run.settings.centre_y);
    f.attr(g, "bin_width_m", run.settings.bin_width);
    f.attr(g, "toe_height_m", run.settings.toe_height);
    f.attr(g, "fit_from_fraction", run.settings.fit_from);
    f.attr(g, "fit_to_fraction", run.settings.fit_to);
    f.attr(g, "mean_diameter_m", run.grains.mean_diameter);
    f.attr(g, "grain_density_kg_m3", run.grains.density);
    f.attr(g, "particles", static_cast<long long>(run.grains.count));
    f.attr(g, "fill_height_m", run.fill_height);
    f.attr(g, "fill_porosity", run.fill_porosity);
    f.attr(g, "lift_time_s", run.lift_time);
    f.attr(g, "settle_time_s", run.settle_time);
    f.attr(g, "inertial_number", run.inertial_number);
    f.attr(g, "froude_number", run.froude);
    f.attr(g, "removed_grains", static_cast<long long>(run.removed));
    f.doubles(g, "repose_angle_rad", {run.profile.mean_angle}, 0, "rad");
    f.doubles(g, "sector_std_rad", {run.profile.std_angle}, 0, "rad");
    f.doubles(g, "heap_height_m", {run.profile.height}, 0, "m");
    std::vector<double> angle, slope, intercept, foot, points;
    std::vector<double> sector, radius, height, fitted;
    for (std::size_t k = 0; k < run.profile.sectors.size(); ++k) {
      const SectorProfile& s = run.profile.sectors[k];
      angle.push_back(s.ok ? s.angle : 0.0);
      slope.push_back(s.slope);
      intercept.push_back(s.intercept);
      foot.push_back(s.foot_radius);
      points.push_back(s.points);
      for (const ProfileBin& b : s.bins) {
        if (b.count == 0) continue;
        sector.push_back(static_cast<double>(k));
        radius.push_back(b.radius);
        height.push_back(b.height);
        fitted.push_back(b.fitted ? 1.0 : 0.0);
      }
    }
    f.doubles(g, "sector_angle_rad", angle, 0, "rad");
    f.doubles(g, "sector_slope", slope, 0, "1");
    f.doubles(g, "sector_intercept_m", intercept, 0, "m");
    f.doubles(g, "sector_foot_radius_m", foot, 0, "m");
    f.doubles(g, "sector_fit_points", points, 0, "1");
    f.doubles(g, "profile_sector", sector, 0, "1");
    f.doubles(g, "profile_radius_m", radius, 0, "m");
    f.doubles(g, "profile_height_m", height, 0, "m");
    f.doubles(g, "profile_fitted", fitted, 0, "1");
  }
  written.push_back(h5path);
  return written;
}

}  // namespace soil_dem::labtest
