// `soil_dem labtest repose SCENE.yaml` end to end on two small heaps: the report, the files and
// their columns (the summary row over the seeds first, as `soil_dem calibrate` reads it), the
// plot script, and the refusals (a dynamic lift with refuse_dynamic, a scene of another kind).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// 400 spheres of 8-12 mm in a tube 0.1 m across on a rough floor, lifted at 5 cm/s (inertial
// number about 0.1: above the default limit, so the run warns), two seeds, four sectors.
const char* kScene =
    "name: small_repose\n"
    "materials:\n"
    "  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
    "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
    "  - {name: base, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
    "interactions:\n"
    "  - {materials: [grain, grain], normal: linear, normal_stiffness: 3.0e3, restitution: 0.3, friction: 0.6,"
    " rolling_friction: 0.1}\n"
    "  - {materials: [grain, steel], normal: linear, normal_stiffness: 3.0e3, restitution: 0.3, friction: 0.2}\n"
    "  - {materials: [grain, base], normal: linear, normal_stiffness: 3.0e3, restitution: 0.3, friction: 0.6,"
    " rolling_friction: 0.3}\n"
    "domain: {min: [-0.25, -0.25, -0.01], max: [0.25, 0.25, 0.3]}\n"
    "particles:\n"
    "  - random: {material: grain, region: {cylinder: {base_center: [0, 0, 0.006], radius: 0.044, height: 0.19}},\n"
    "             grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}, count: 400}\n"
    "walls:\n"
    "  - {name: floor, material: base, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
    "simulation: {duration: 1, seed: 1, threads: 1}\n"
    "deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 2, check_interval: 0.02}\n"
    "labtest: {kind: repose, floor: floor, material: steel, radius: 0.05, height: 0.2, lift_speed: 0.05,\n"
    "          sectors: 4, seeds: [1, 2]}\n";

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

std::vector<std::string> lines(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(f, line);) out.push_back(line);
  return out;
}

TEST(LabtestReposeCli, WritesPropertiesProfileAndRefusesBadInput) {
  std::string dir = (fs::temp_directory_path() / "soil_dem_repose_XXXXXX").string();
  ASSERT_NE(mkdtemp(dir.data()), nullptr);
  const std::string scene = dir + "/repose.yaml";
  std::ofstream(scene) << kScene;
  std::string out;
  ASSERT_EQ(run_cli("labtest repose " + scene + " --out " + dir + "/out", out), 0) << out;
  EXPECT_THAT(out, HasSubstr("warning: labtest.lift_speed: the lift is dynamic: inertial number"));
  EXPECT_THAT(out, HasSubstr("seed 2: angle of repose"));
  EXPECT_THAT(out, HasSubstr("std over 2 seeds"));
  for (const char* f : {"repose_properties.csv", "repose_sectors.csv", "repose_profile.csv", "repose.h5"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  const std::vector<std::string> props = lines(dir + "/out/repose_properties.csv");
  ASSERT_EQ(props.size(), 4u);
  EXPECT_EQ(props[0].rfind("seed,heaps,repose_angle_deg,seed_std_deg,sector_std_deg,", 0), 0u) << props[0];
  EXPECT_EQ(props[1].rfind("-1,2,", 0), 0u) << props[1];
  // The summary's angle is the mean of the two heaps' and lies between them.
  auto angle = [](const std::string& row) {
    std::stringstream s(row);
    std::string cell;
    for (int k = 0; k < 3; ++k) std::getline(s, cell, ',');
    return std::stod(cell);
  };
  EXPECT_NEAR(angle(props[1]), (angle(props[2]) + angle(props[3])) / 2, 1e-6);
  EXPECT_GT(angle(props[1]), 5.0);
  EXPECT_EQ(lines(dir + "/out/repose_sectors.csv").size(), 1u + 2 * 4);
  EXPECT_EQ(lines(dir + "/out/repose_profile.csv")[0], "seed,sector,bin,radius_m,height_m,grains,fitted");
  // Every dataset of the HDF5 file names its units (skipped where h5py is missing).
  if (std::system("/usr/bin/python3 -c 'import h5py' 2>/dev/null") == 0) {
    const std::string check = "/usr/bin/python3 -c \"import h5py, sys\n"
                              "bad = []\n"
                              "def visit(name, obj):\n"
                              "    if isinstance(obj, h5py.Dataset) and 'units' not in obj.attrs: bad.append(name)\n"
                              "f = h5py.File(sys.argv[1], 'r'); f.visititems(visit)\n"
                              "print(bad); sys.exit(1 if bad or 'heaps/seed_2/profile_height_m' not in f else 0)\n\" '" +
                              dir + "/out/repose.h5'";
    EXPECT_EQ(std::system(check.c_str()), 0);
  }
  // The plot script reads what the run wrote (skipped where matplotlib is missing).
  const std::string plot =
      std::string("/usr/bin/python3 '") + SOIL_DEM_SOURCE_DIR + "/scripts/plot_repose.py' '" + dir + "/out' > /dev/null";
  if (std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") == 0) {
    EXPECT_EQ(std::system(plot.c_str()), 0);
    EXPECT_TRUE(fs::exists(dir + "/out/repose_profile.png"));
    EXPECT_TRUE(fs::exists(dir + "/out/repose_sectors.png"));
  }

  // The same lift refused: after the first fill, before any lift.
  out.clear();
  EXPECT_EQ(run_cli("labtest repose " + scene + " --set labtest.refuse_dynamic=true", out), 2) << out;
  EXPECT_THAT(out, HasSubstr("labtest.lift_speed: the lift is dynamic: inertial number"));
  EXPECT_THAT(out, HasSubstr("exceeds labtest.inertial_number_limit 0.05 (quasi-static below a lift speed of"));
  out.clear();
  EXPECT_EQ(run_cli("labtest triaxial " + scene, out), 2) << out;
  EXPECT_THAT(out, HasSubstr("labtest.kind: the scene describes a repose test, not triaxial"));
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace soil_dem
