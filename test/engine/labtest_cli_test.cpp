// The `labtest:` scene section and `soil_dem labtest` end to end: the section's defaults and the
// messages for bad values (file, key, allowed range), and a small two-pressure triaxial run that
// writes its CSV and HDF5 files, prints the fitted properties, warns about a dynamic loading
// rate, and refuses it when asked to.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/scene/scene_loader.h"

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string scene_with(const std::string& labtest, const std::string& walls = "") {
  return "name: lt\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.02, -0.02, -0.02], max: [0.04, 0.04, 0.04]}\n"
         "particles:\n"
         "  - random: {material: g, region: {box: {min: [0.0012, 0.0012, 0.0012], max: [0.0168, 0.0168, 0.0168]}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 200}\n" +
         (walls.empty() ? "walls: [{name: cell, material: s, box: {min: [0, 0, 0], max: [0.018, 0.018, 0.018]}}]\n"
                        : walls) +
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 4, global_damping: 0.1}\n" + labtest;
}

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "lt.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestScene, SectionWithDefaults) {
  const auto cfg = scene::parse_scene_text(
      scene_with("labtest: {kind: triaxial, cell: cell, confining_pressures: [50e3, 100e3], axial_strain_rate: 2}\n"),
      "lt.yaml");
  ASSERT_TRUE(cfg.labtest);
  const labtest::LabtestConfig& c = *cfg.labtest;
  EXPECT_EQ(c.kind, labtest::LabtestKind::triaxial);
  EXPECT_EQ(c.confining_pressures, (std::vector<double>{50e3, 100e3}));
  EXPECT_EQ(c.axial_strain_rate, 2);
  EXPECT_EQ(c.max_axial_strain, 0.15);
  EXPECT_EQ(c.inertial_number_limit, 1e-3);
  EXPECT_FALSE(c.refuse_dynamic);
  EXPECT_EQ(c.servo.fraction, 0.05);
  EXPECT_FALSE(c.servo.max_speed);
  EXPECT_FALSE(c.consolidation.friction);
  EXPECT_FALSE(scene::parse_scene_text(scene_with(""), "lt.yaml").labtest);
}

TEST(LabtestScene, BadValuesNameTheirKey) {
  const std::string head = "labtest: {kind: triaxial, cell: cell, axial_strain_rate: 2, ";
  EXPECT_THAT(load_error(scene_with(head + "confining_pressures: [100e3, 50e3]}\n")),
              HasSubstr("lt.yaml: labtest.confining_pressures.1: value 50000 must be above the previous"));
  EXPECT_THAT(load_error(scene_with(head + "confining_pressures: [-1]}\n")),
              HasSubstr("labtest.confining_pressures.0: value -1 is out of range (0, inf)"));
  EXPECT_THAT(load_error(scene_with(head + "confining_pressures: [1e5], servo: {fraction: 0.8}}\n")),
              HasSubstr("labtest.servo.fraction: value 0.8 is out of range (0, 0.5]"));
  EXPECT_THAT(load_error(scene_with(head + "confining_pressures: [1e5], gain: 1}\n")),
              HasSubstr("labtest.gain: unknown key (allowed: kind, cell, confining_pressures"));
  EXPECT_THAT(load_error(scene_with("labtest: {kind: shear, cell: cell, axial_strain_rate: 2, confining_pressures: [1e5]}\n")),
              HasSubstr("labtest.kind: unknown value 'shear' (allowed: triaxial, biaxial, oedometer, footing, direct_shear, torsional_shear, repose)"));
  EXPECT_THAT(load_error(scene_with(head + "confining_pressures: [1e5], max_axial_strain: 0.005}\n")),
              HasSubstr("labtest.max_axial_strain: value 0.005 gives fewer than 10 rows of record_strain_interval 0.001"));
  EXPECT_THAT(load_error(scene_with("labtest: {kind: triaxial, cell: box, axial_strain_rate: 2, confining_pressures: [1e5]}\n")),
              HasSubstr("labtest.cell: unknown wall 'box' (defined: 'cell')"));
  EXPECT_THAT(load_error(scene_with(head + "confining_pressures: [1e5]}\n",
                                    "walls: [{name: cell, material: s, box: {min: [0, 0, 0], max: [0.018, 0.018, 0.018],"
                                    " faces: [xmin, xmax, ymin, ymax, zmin]}}]\n")),
              HasSubstr("labtest.cell: wall 'cell' must be a box with all six faces"));
  EXPECT_THAT(load_error(scene_with(head + "confining_pressures: [1e5]}\n",
                                    "walls: [{name: cell, material: s, box: {min: [0, 0, 0], max: [0.018, 0.018, 0.018]},"
                                    " motion: {velocity: [0, 0, 1]}}]\n")),
              HasSubstr("labtest.cell: wall 'cell' must have no motion"));
}

struct CliResult {
  int code = -1;
  std::string output;
};

CliResult run_cli(const std::string& args) {
  const std::string cmd = std::string("'") + SOIL_DEM_CLI + "' " + args + " 2>&1";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  return r;
}

class LabtestCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "soil_dem_labtest_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    std::ofstream(dir_ + "/lt.yaml")
        << scene_with("labtest: {kind: triaxial, cell: cell, confining_pressures: [40e3, 80e3], axial_strain_rate: 3,\n"
                      "          max_axial_strain: 0.03, record_strain_interval: 0.001, dilatancy_window: 0.005,\n"
                      "          servo: {max_speed: 0.2}, consolidation: {friction: 0, global_damping: 0.5}}\n");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir_;
};

TEST_F(LabtestCli, TriaxialWritesCurvesAndPrintsTheFit) {
  const CliResult r = run_cli("labtest triaxial " + dir_ + "/lt.yaml --out " + dir_ + "/out");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sigma3 40 kPa: consolidated"));
  EXPECT_THAT(r.output, HasSubstr("Mohr-Coulomb peak:"));
  EXPECT_THAT(r.output, HasSubstr("critical state: M"));
  // I = 3 /s x 2 mm x sqrt(2650 / 40 kPa) = 1.5e-3: above the default limit, so a warning.
  EXPECT_THAT(r.output, HasSubstr("warning: labtest.axial_strain_rate: the loading is dynamic: inertial number 0.0015"));
  for (const char* f : {"triaxial_40kPa.csv", "triaxial_80kPa.csv", "triaxial_properties.csv", "triaxial.h5"})
    EXPECT_TRUE(fs::exists(dir_ + "/out/" + f)) << f;
  std::ifstream csv(dir_ + "/out/triaxial_40kPa.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "axial_strain,volumetric_strain,s1_Pa,s2_Pa,s3_Pa,q_Pa,p_Pa,inertial_number,porosity,time_s");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 31);  // e1 = 0, 0.001, ..., 0.03
}

TEST_F(LabtestCli, ADynamicRateIsRefusedWhenAskedAndAWrongKindIsNamed) {
  CliResult r = run_cli("labtest triaxial " + dir_ + "/lt.yaml --set labtest.refuse_dynamic=true");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labtest.axial_strain_rate: the loading is dynamic"));
  EXPECT_THAT(r.output, HasSubstr("quasi-static below an axial strain rate of"));
  r = run_cli("labtest biaxial " + dir_ + "/lt.yaml");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labtest.kind: the scene describes a triaxial test, not biaxial"));
  r = run_cli("labtest torsion " + dir_ + "/lt.yaml");
  EXPECT_EQ(r.code, 1) << r.output;
}

TEST_F(LabtestCli, CylinderCellRunsAndATooNarrowOneIsBadInput) {
  // 350 grains in a cylinder of radius 11.3 mm and height 20 mm (labtest_cylinder_test.cpp).
  std::ofstream(dir_ + "/cyl.yaml")
      << "name: cyl\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.03, -0.03, -0.02], max: [0.03, 0.03, 0.04]}\n"
         "particles:\n"
         "  - random: {material: g, region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0101, height: 0.0176}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 350}\n"
         "walls:\n"
         "  - {name: side, material: s, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.0113}}\n"
         "  - {name: base, material: s, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
         "  - {name: cap, material: s, plane: {point: [0, 0, 0.02], normal: [0, 0, -1]}}\n"
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 2, global_damping: 0.1}\n"
         "labtest: {kind: triaxial, cell: {shape: cylinder, cylinder: side, bottom: base, top: cap},\n"
         "          confining_pressures: [40e3], axial_strain_rate: 3, max_axial_strain: 0.02,\n"
         "          record_strain_interval: 0.001, dilatancy_window: 0.005, servo: {max_speed: 0.2},\n"
         "          consolidation: {friction: 0, global_damping: 0.5}}\n";
  CliResult r = run_cli("labtest triaxial " + dir_ + "/cyl.yaml --out " + dir_ + "/cyl");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sigma3 40 kPa: consolidated"));
  EXPECT_THAT(r.output, ::testing::ContainsRegex("face stresses \\([0-9.]+, [0-9.]+, [0-9.]+\\) kPa \\(peak "));
  EXPECT_TRUE(fs::exists(dir_ + "/cyl/triaxial_40kPa.csv"));
  // The consolidated sample is 6.6 largest grains across: 8 are asked for.
  r = run_cli("labtest triaxial " + dir_ + "/cyl.yaml --set labtest.cell.min_particles_across=8");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labtest.cell.min_particles_across: the consolidated sample in cylinder 'side'"));
}

}  // namespace
}  // namespace soil_dem
