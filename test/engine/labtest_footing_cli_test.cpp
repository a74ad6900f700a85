// `soil_dem labtest footing SCENE.yaml` end to end on a small plane-strain bed: the report, the
// files and their columns, the mechanism's HDF5 group, and the refusals (a dynamic speed with
// refuse_dynamic, a footing too wide for its bin, a scene of another kind).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// 300 discs of 8-12 mm deposited into a bin 0.24 m wide (about 0.1 m deep), a footing of 0.06 m.
const char* kScene =
    "name: small_footing\n"
    "materials:\n"
    "  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
    "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
    "interactions:\n"
    "  - {materials: [grain, grain], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5,"
    " rolling_friction: 0.1}\n"
    "  - {materials: [grain, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5}\n"
    "domain: {min: [-0.01, -0.05, -0.01], max: [0.25, 0.05, 0.5]}\n"
    "particles:\n"
    "  - random: {material: grain, region: {box: {min: [0, -0.01, 0], max: [0.24, 0.01, 0.4]}},\n"
    "             grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}, count: 300}\n"
    "walls:\n"
    "  - {name: bin, material: steel, box: {min: [0, -1, 0], max: [0.24, 1, 2], faces: [xmin, xmax, zmin]}}\n"
    "simulation: {duration: 1, plane_strain: true, seed: 3, threads: 1, global_damping: 0.1}\n"
    "deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 3, check_interval: 0.02, friction: 0.1}\n"
    "labtest: {kind: footing, bin: bin, material: steel, width: 0.06, speed: 0.01, max_settlement: 0.1,\n"
    "          record_interval: 0.005, ultimate_settlement: 0.08, friction_angle: 30}\n";

int run_cli(const std::string& args, std::string& output) {
  const std::string cmd = std::string("'") + SOIL_DEM_CLI + "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) output.append(buf, n);
  const int status = pclose(pipe);
  return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(LabtestFootingCli, WritesCurveAndMechanismAndRefusesBadInput) {
  std::string dir = (fs::temp_directory_path() / "soil_dem_footing_XXXXXX").string();
  ASSERT_NE(mkdtemp(dir.data()), nullptr);
  const std::string scene = dir + "/footing.yaml";
  std::ofstream(scene) << kScene;
  std::string out;
  ASSERT_EQ(run_cli("labtest footing " + scene + " --out " + dir + "/out", out), 0) << out;
  EXPECT_THAT(out, HasSubstr("deposition: settled in"));
  EXPECT_THAT(out, HasSubstr("q_u/(gamma B)"));
  EXPECT_THAT(out, HasSubstr("N_gamma measured 2 q_u/(gamma B) = "));
  EXPECT_THAT(out, HasSubstr("at phi = 30.00 deg (labtest.friction_angle): meyerhof N_gamma 15.67"));
  for (const char* f : {"footing.csv", "footing_properties.csv", "footing.h5"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  std::ifstream csv(dir + "/out/footing.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header, "settlement_m,settlement_over_B,force_N,horizontal_force_N,q_Pa,q_over_gamma_B,time_s");
  EXPECT_EQ(first, "0,0,0,0,0,0,0");  // the step before the first contact: no load
  // The plot script reads what the run wrote (skipped where matplotlib or h5py is missing).
  const std::string plot = std::string("/usr/bin/python3 '") + SOIL_DEM_SOURCE_DIR + "/scripts/plot_footing.py' '" + dir + "/out' > /dev/null";
  if (std::system("/usr/bin/python3 -c 'import h5py, matplotlib' 2>/dev/null") == 0) {
    EXPECT_EQ(std::system(plot.c_str()), 0);
    EXPECT_TRUE(fs::exists(dir + "/out/footing_mechanism.png"));
  }

  // 100 times the speed: refused before the bed is prepared.
  out.clear();
  EXPECT_EQ(run_cli("labtest footing " + scene + " --set labtest.speed=1 --set labtest.refuse_dynamic=true", out), 2)
      << out;
  EXPECT_THAT(out, HasSubstr("labtest.speed: the loading is dynamic: inertial number"));
  EXPECT_THAT(out, HasSubstr("v/sqrt(gB) = 1.3"));
  EXPECT_THAT(out, HasSubstr("quasi-static below a speed of"));
  out.clear();
  EXPECT_EQ(run_cli("labtest footing " + scene + " --set labtest.width=0.3", out), 2) << out;
  EXPECT_THAT(out, HasSubstr("labtest.width: footing width 0.3 m leaves -0.03 m to each wall of bin 'bin'"));
  out.clear();
  EXPECT_EQ(run_cli("labtest biaxial " + scene, out), 2) << out;
  EXPECT_THAT(out, HasSubstr("labtest.kind: the scene describes a footing test, not biaxial"));
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace soil_dem
