// analyse() and write_results() (labtest/results.h) on synthetic runs: the properties of each
// curve and over the pressures (Mohr-Coulomb, critical state), and the files: one CSV per
// pressure, the properties CSV, and an HDF5 file whose every float dataset names its units.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "soil_dem/labtest/results.h"

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

// A drained test at sigma3 on a material of peak phi 40 deg and residual 30 deg (c = 0): q rises
// linearly to the peak at e1 = 0.02, falls to the residual by 0.06 and stays; the porosity falls
// from 0.40 to 0.38 - 0.01 ln(sigma3 / 100 kPa) over the residual part.
labtest::TestRun synthetic_run(double sigma3) {
  const auto q_of = [sigma3](double phi) { return sigma3 * 2 * std::sin(phi) / (1 - std::sin(phi)); };
  const double qp = q_of(40 * kDeg), qr = q_of(30 * kDeg);
  labtest::TestRun run;
  run.confining = sigma3;
  run.axial_strain_rate = 1;
  for (int i = 0; i <= 100; ++i) {
    labtest::TestRow r;
    r.axial_strain = 0.001 * i;
    const double e = r.axial_strain;
    r.q = e <= 0.02 ? qp * e / 0.02 : (e <= 0.06 ? qp + (qr - qp) * (e - 0.02) / 0.04 : qr);
    r.s3 = r.s2 = sigma3;
    r.s1 = sigma3 + r.q;
    r.p = sigma3 + r.q / 3;
    r.volumetric_strain = 0.2 * e;
    r.porosity = e >= 0.06 ? 0.38 - 0.01 * std::log(sigma3 / 100e3) : 0.40;
    r.inertial_number = 1e-4 * i / 100;
    run.rows.push_back(r);
  }
  return run;
}

herr_t check_units(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  if (info->type != H5O_TYPE_DATASET) return 0;
  auto& missing = *static_cast<std::vector<std::string>*>(data);
  const hid_t o = H5Oopen(root, name, H5P_DEFAULT);
  const hid_t t = H5Dget_type(o);
  if (H5Tget_class(t) == H5T_FLOAT && H5Aexists(o, "units") <= 0) missing.push_back(name);
  H5Tclose(t);
  H5Oclose(o);
  return 0;
}

TEST(LabtestResults, AnalysisOverPressuresAndTheFilesItWrites) {
  labtest::LabtestConfig cfg;
  cfg.residual_fraction = 0.2;
  cfg.dilatancy_window = 0.01;
  std::vector<labtest::TestRun> runs = {synthetic_run(50e3), synthetic_run(100e3), synthetic_run(200e3)};
  const labtest::LabtestResult r = labtest::analyse(cfg, std::move(runs));
  ASSERT_EQ(r.properties.size(), 3u);
  for (const auto& p : r.properties) {
    EXPECT_NEAR(p.phi_peak, 40 * kDeg, 1e-9);
    EXPECT_NEAR(p.phi_residual, 30 * kDeg, 1e-9);
    EXPECT_NEAR(p.dilation_slope, 0.2, 1e-9);  // contracting throughout: psi < 0
    EXPECT_LT(p.psi, 0);
  }
  ASSERT_TRUE(r.peak_envelope);
  EXPECT_NEAR(r.peak_envelope->phi, 40 * kDeg, 1e-9);
  EXPECT_NEAR(r.peak_envelope->cohesion, 0, 1e-6);
  EXPECT_NEAR(r.residual_envelope->phi, 30 * kDeg, 1e-9);
  // Residual: q / p = M with sin 30 deg = 3M / (6 + M), M = 1.2; e = n / (1 - n).
  EXPECT_NEAR(r.critical_state.m, 1.2, 1e-9);
  ASSERT_TRUE(r.critical_state.has_void_line);
  const double e100 = 0.38 / 0.62;
  EXPECT_NEAR(r.void_ratio_residual[1], e100, 1e-12);
  EXPECT_GT(r.critical_state.lambda, 0);
  EXPECT_NEAR(r.max_inertial_number, 1e-4, 1e-15);

  const fs::path dir = fs::temp_directory_path() / ("soil_dem_labtest_results_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::vector<std::string> files = labtest::write_results(dir.string(), r);
  EXPECT_EQ(files.size(), 5u);
  for (const char* f : {"triaxial_50kPa.csv", "triaxial_100kPa.csv", "triaxial_200kPa.csv", "triaxial_properties.csv",
                        "triaxial.h5"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream props(dir / "triaxial_properties.csv");
  std::string header, row;
  std::getline(props, header);
  std::getline(props, row);
  EXPECT_EQ(row.substr(0, row.find(',')), "50000");
  EXPECT_NE(header.find("phi_peak_deg"), std::string::npos);
  std::vector<std::string> missing;
  const hid_t h = H5Fopen((dir / "triaxial.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(h, 0);
  H5Ovisit2(h, H5_INDEX_NAME, H5_ITER_NATIVE, check_units, &missing, H5O_INFO_BASIC);
  H5Fclose(h);
  EXPECT_TRUE(missing.empty()) << missing.front();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace soil_dem
