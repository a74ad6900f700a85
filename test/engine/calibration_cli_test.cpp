// `soil_dem calibrate` end to end on a small biaxial sample (200 grains, one confining
// pressure): the micro friction of a run is recovered from that run's peak friction angle within
// 10 %; a target beyond the model's reach is refused with the closest figure and its bound and no
// result file; bad keys are named. Runs the built CLI.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_folders.h"
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Cli {
  int code = -1;
  std::string output;
};

Cli cli(const std::string& args) {
  const std::string cmd = std::string("'") + SOIL_DEM_CLI + "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  Cli r;
  if (!pipe) return r;
  char buf[4096];
  while (fgets(buf, sizeof buf, pipe)) r.output += buf;
  const int st = pclose(pipe);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// The sample of config/calibration/biaxial_friction.yaml, as --set overrides.
const std::vector<std::string> kSets = {
    "particles.0.random.count=200", "walls.0.box.max=[0.018,0.018,0.018]",
    "particles.0.random.region.box.max=[0.0168,0.0168,0.0168]", "labtest.confining_pressures=[100e3]",
    "labtest.max_axial_strain=0.06", "labtest.axial_strain_rate=2"};

std::string scene() { return std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/biaxial_sand.yaml"; }

std::string targets_file(const fs::path& dir, const std::string& target, int max_evaluations = 8) {
  std::string t = "scene: " + scene() + "\ntest: biaxial\nset:\n";
  for (const auto& s : kSets) t += "  - " + s + "\n";
  t += "parameters: [{name: mu, key: interactions.0.friction, min: 0.1, max: 0.8}]\n";
  t += "targets: [" + target + "]\n";
  t += "optimiser: {max_evaluations: " + std::to_string(max_evaluations) + "}\n";
  fs::create_directories(dir);
  const fs::path p = dir / "targets.yaml";
  std::ofstream(p) << t;
  return p.string();
}

double csv_column(const std::string& path, const std::string& column) {
  std::ifstream f(path);
  std::string header, row;
  std::getline(f, header);
  std::getline(f, row);
  std::stringstream hs(header), rs(row);
  std::string name, cell;
  while (std::getline(hs, name, ',') && std::getline(rs, cell, ','))
    if (name == column) return std::stod(cell);
  ADD_FAILURE() << path << ": no column " << column;
  return 0;
}

TEST(CalibrationCli, RecoversTheMicroFrictionOfARunFromItsFrictionAngle) {
  const fs::path dir = test::fresh_test_folder("calibration_cli/recover");
  const double mu_true = 0.3;
  std::string made = "labtest biaxial '" + scene() + "' --threads 1 --out '" + (dir / "made").string() + "'";
  for (const auto& s : kSets) made += " --set '" + s + "'";
  made += " --set interactions.0.friction=0.3";
  const Cli m = cli(made);
  ASSERT_EQ(m.code, 0) << m.output;
  const double phi = csv_column((dir / "made/biaxial_properties.csv").string(), "phi_peak_deg");
  // The measured angle is the target; 0.2 deg is about 1 % of the range of mu over the bounds
  // (22.7 to 42.8 deg for mu 0.1 to 0.8 on this sample).
  char target[160];
  std::snprintf(target, sizeof target, "{property: phi_peak_deg, value: %.6f, tolerance: 0.2}", phi);
  const Cli r = cli("calibrate '" + targets_file(dir, target) + "' --jobs 2 --out '" + (dir / "cal").string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("reached after"));
  std::ifstream res(dir / "cal/calibration_result.yaml");
  std::stringstream ss;
  ss << res.rdbuf();
  const std::string text = ss.str();
  const auto at = text.find("value: ");
  ASSERT_NE(at, std::string::npos) << text;
  const double mu = std::stod(text.substr(at + 7));
  EXPECT_NEAR(mu, mu_true, 0.1 * mu_true) << r.output;
  EXPECT_TRUE(fs::exists(dir / "cal/calibration_history.csv"));
}

TEST(CalibrationCli, UnreachableTargetIsRefusedWithTheClosestFigure) {
  const fs::path dir = test::fresh_test_folder("calibration_cli/unreachable");
  // 60 deg is beyond any cohesionless sphere packing with mu <= 0.8 (42.8 deg here).
  const Cli r = cli("calibrate '" + targets_file(dir, "{property: phi_peak_deg, value: 60, tolerance: 0.5}") +
                    "' --jobs 2 --out '" + (dir / "cal").string() + "'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("targets.0 (phi_peak_deg 60 +- 0.5): out of the model's reach"));
  EXPECT_THAT(r.output, HasSubstr("is at the bound mu = 0.8"));
  EXPECT_THAT(r.output, HasSubstr("no result written"));
  EXPECT_FALSE(fs::exists(dir / "cal/calibration_result.yaml"));
  EXPECT_TRUE(fs::exists(dir / "cal/calibration_history.csv"));
}

TEST(CalibrationCli, BadKeysAreNamedBeforeAnyRun) {
  const fs::path dir = test::fresh_test_folder("calibration_cli/bad");
  const std::string good = "{property: phi_peak_deg, value: 30, tolerance: 0.5}";
  std::string path = targets_file(dir, good);
  {
    std::ofstream(path, std::ios::app) << "optimizer: {max_evaluations: 3}\n";
  }
  Cli r = cli("calibrate '" + path + "' --out '" + (dir / "cal").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("targets.yaml: optimizer: unknown key (allowed: scene, test, set"));
  r = cli("calibrate '" + targets_file(dir, "{property: phi_peak_deg, value: 30, tolerance: 0.5, confining_pressure: 5e4}") +
          "' --out '" + (dir / "cal").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("targets.0.confining_pressure: value 50000 is not one of the scene's"
                                  " labtest.confining_pressures (100000)"));
  // A parameter whose bound the scene refuses is named with the scene's own message.
  std::string t = targets_file(dir, good);
  std::ifstream in(t);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text.replace(text.find("min: 0.1, max: 0.8"), 18, "min: 0.1, max: 12");
  std::ofstream(t) << text;
  r = cli("calibrate '" + t + "' --out '" + (dir / "cal").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("parameters.0 (mu): the scene rejects interactions.0.friction = 12"));
  EXPECT_FALSE(fs::exists(dir / "cal/runs"));
}

// The tests of config/calibration/triaxial_torsional.yaml: a 200-grain triaxial sample at
// 100 kPa and a 150-grain torsional cylinder at one amplitude, as --set overrides.
const std::vector<std::string> kTriaxialSets = {
    "particles.0.random.count=200", "walls.0.box.max=[0.018,0.018,0.018]",
    "particles.0.random.region.box.max=[0.0168,0.0168,0.0168]", "labtest.confining_pressures=[100e3]",
    "labtest.max_axial_strain=0.06"};
const std::vector<std::string> kTorsionSets = {
    "particles.0.random.count=150", "walls.0.cylinder.radius=0.007", "particles.0.random.region.cylinder.radius=0.0058",
    "particles.0.random.region.cylinder.height=0.0236", "walls.2.plane.point=[0,0,0.0255]",
    "materials.0.youngs_modulus=1e8", "materials.1.youngs_modulus=1e8", "materials.2.youngs_modulus=1e8",
    "labtest.min_particles_across=5", "labtest.vertical_stress=5e4", "labtest.shear_strain_amplitudes=[3e-3]",
    "labtest.frequency=100", "labtest.cycles=2", "labtest.servo.max_speed=1.0", "labtest.consolidation.kinetic_ratio=1e-2"};

std::string shipped(const std::string& name) { return std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/" + name; }

std::string labtest_line(const std::string& kind, const std::string& scene_file, const std::vector<std::string>& sets,
                         const fs::path& out, double mu) {
  std::string c = std::string("'") + SOIL_DEM_CLI + "' labtest " + kind + " '" + scene_file + "' --threads 1 --out '" +
                  out.string() + "'";
  for (const auto& s : sets) c += " --set '" + s + "'";
  return c + " --set interactions.0.friction=" + std::to_string(mu) + " > '" + out.string() + ".log' 2>&1";
}

double torsional_damping(const std::string& path) {
  std::ifstream f(path);
  std::string header, row;
  std::getline(f, header);
  std::getline(f, row);
  std::stringstream hs(header), rs(row);
  std::string name, cell;
  while (std::getline(hs, name, ',') && std::getline(rs, cell, ','))
    if (name == "damping_ratio") return std::stod(cell);
  ADD_FAILURE() << path << ": no damping_ratio";
  return 0;
}

// Targets of two kinds: the triaxial peak angle and the torsional damping ratio of runs with
// mu = 0.5 give back mu within 10 % (the angle grows with mu, the damping ratio falls).
TEST(CalibrationCli, RecoversTheMicroFrictionFromATriaxialAngleAndATorsionalDampingRatio) {
  const fs::path dir = test::fresh_test_folder("calibration_cli/mixed");
  fs::create_directories(dir);
  const double mu_true = 0.5;
  const std::string both = labtest_line("triaxial", shipped("triaxial_sand.yaml"), kTriaxialSets, dir / "tx", mu_true) +
                           " & " +
                           labtest_line("torsional_shear", shipped("torsional_shear_sand.yaml"), kTorsionSets,
                                        dir / "tor", mu_true) +
                           "; wait";
  ASSERT_EQ(std::system(both.c_str()), 0);
  ASSERT_TRUE(fs::exists(dir / "tx/triaxial_properties.csv"));
  ASSERT_TRUE(fs::exists(dir / "tor/torsional_shear_properties.csv"));
  const double phi = csv_column((dir / "tx/triaxial_properties.csv").string(), "phi_peak_deg");
  const double damping = torsional_damping((dir / "tor/torsional_shear_properties.csv").string());
  std::string t = "tests:\n  - name: tx\n    kind: triaxial\n    scene: " + shipped("triaxial_sand.yaml") + "\n    set:\n";
  for (const auto& s : kTriaxialSets) t += "      - " + s + "\n";
  t += "  - name: torsion\n    kind: torsional_shear\n    scene: " + shipped("torsional_shear_sand.yaml") + "\n    set:\n";
  for (const auto& s : kTorsionSets) t += "      - " + s + "\n";
  t += "parameters: [{name: mu, key: interactions.0.friction, min: 0.2, max: 1.0}]\n";
  char targets[400];
  // 0.4 deg and 0.01 are a few percent of each figure's span over the bounds (about 10 deg and
  // 0.1 on these samples).
  std::snprintf(targets, sizeof targets,
                "targets:\n  - {test: tx, property: phi_peak_deg, value: %.6f, tolerance: 0.4}\n"
                "  - {test: torsion, property: damping_ratio, value: %.6f, tolerance: 0.01, shear_strain_amplitude: 3e-3}\n",
                phi, damping);
  t += targets;
  t += "optimiser: {max_evaluations: 8}\n";
  std::ofstream(dir / "targets.yaml") << t;
  const Cli r = cli("calibrate '" + (dir / "targets.yaml").string() + "' --jobs 2 --out '" + (dir / "cal").string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("reached after"));
  EXPECT_THAT(r.output, HasSubstr("targets.1 torsion damping_ratio"));
  std::ifstream res(dir / "cal/calibration_result.yaml");
  std::stringstream ss;
  ss << res.rdbuf();
  const std::string text = ss.str();
  const auto at = text.find("key: interactions.0.friction, value: ");
  ASSERT_NE(at, std::string::npos) << text;
  const double mu = std::stod(text.substr(at + 37));
  EXPECT_NEAR(mu, mu_true, 0.1 * mu_true) << r.output;
  // Each evaluation ran both tests, each in its own folder.
  EXPECT_TRUE(fs::exists(dir / "cal/runs/0/tx/100kPa/triaxial_properties.csv"));
  EXPECT_TRUE(fs::exists(dir / "cal/runs/0/torsion/torsional_shear_properties.csv"));
}

TEST(CalibrationCli, MixedTargetOutsideTheScenesConditionsIsNamedBeforeAnyRun) {
  const fs::path dir = test::fresh_test_folder("calibration_cli/mixed_bad");
  fs::create_directories(dir);
  std::string t = "tests:\n  - {name: tx, kind: triaxial, scene: " + shipped("triaxial_sand.yaml") +
                  "}\n  - {name: torsion, kind: torsional_shear, scene: " + shipped("triaxial_sand.yaml") + "}\n" +
                  "parameters: [{name: mu, key: interactions.0.friction, min: 0.2, max: 1.0}]\n"
                  "targets:\n  - {test: tx, property: phi_peak_deg, value: 35, tolerance: 0.4}\n"
                  "  - {test: torsion, property: damping_ratio, value: 0.1, tolerance: 0.01, shear_strain_amplitude: 3e-3}\n";
  std::ofstream(dir / "t.yaml") << t;
  Cli r = cli("calibrate '" + (dir / "t.yaml").string() + "' --out '" + (dir / "cal").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("t.yaml: tests.1.kind: the scene describes a triaxial test, not torsional_shear"));
  t.replace(t.rfind(shipped("triaxial_sand.yaml")), shipped("triaxial_sand.yaml").size(), shipped("torsional_shear_sand.yaml"));
  t.replace(t.find("3e-3"), 4, "2e-2");
  std::ofstream(dir / "t.yaml") << t;
  r = cli("calibrate '" + (dir / "t.yaml").string() + "' --out '" + (dir / "cal").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.output, HasSubstr("targets.1.shear_strain_amplitude: value 0.02 is outside the span of the scene's"
                                  " labtest.shear_strain_amplitudes (0.0001, 0.001, 0.005)"));
  EXPECT_FALSE(fs::exists(dir / "cal/runs"));
}

}  // namespace
}  // namespace soil_dem
