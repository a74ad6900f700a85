// Checkpoints and `soil_dem run --resume` end to end: a run resumed from its last checkpoint
// writes the same outputs, bit for bit, as the run that went straight through (a resume cuts what
// was written after the checkpoint, as a run killed there would have left it), and a resume is
// refused when the scene, its overrides or the checkpoint do not fit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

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

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every dataset of an HDF5 file by path: its shape and raw bytes (frames, contacts, tool series).
std::map<std::string, std::string> datasets(const fs::path& p) {
  std::map<std::string, std::string> out;
  const hid_t file = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return out;
  struct Visit {
    hid_t file;
    std::map<std::string, std::string>* out;
  } visit{file, &out};
  H5Lvisit(
      file, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
        auto& v = *static_cast<Visit*>(data);
        H5O_info_t info;
        if (H5Oget_info_by_name(v.file, name, &info, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_DATASET) return 0;
        const hid_t ds = H5Dopen2(v.file, name, H5P_DEFAULT);
        const hid_t type = H5Dget_type(ds), space = H5Dget_space(ds);
        hsize_t dims[2] = {0, 0};
        const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
        const std::size_t bytes = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)) * H5Tget_size(type);
        std::string value = std::to_string(rank) + ":" + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + ":";
        std::string raw(bytes, '\0');
        if (bytes > 0) H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
        (*v.out)[name] = value + raw;
        H5Sclose(space);
        H5Tclose(type);
        H5Dclose(ds);
        return 0;
      },
      &visit);
  H5Fclose(file);
  return out;
}

// A blade (a vertical plate, two triangles) ploughs through 125 spheres that settle under
// gravity on a turning floor: tool contacts with history, wall contacts, neighbour rebuilds, all
// four outputs.
class Checkpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "soil_dem_checkpoint_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    std::ofstream(dir_ / "blade.obj") << "v 0 -0.001 0.002\nv 0 0.051 0.002\nv 0 0.051 0.06\nv 0 -0.001 0.06\n"
                                         "f 1 2 3\nf 1 3 4\n";
    write_scene("");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void write_scene(const std::string& extra) {
    std::ofstream(dir_ / "scene.yaml")
        << "name: checkpoint_dig\n"
           "materials:\n"
           "  - {name: sand, density: 2600, youngs_modulus: 1.0e7, poisson_ratio: 0.3}\n"
           "  - {name: steel, density: 7800, youngs_modulus: 1.0e8, poisson_ratio: 0.3}\n"
           "interactions:\n"
           "  - {materials: [sand, sand], normal: hertz, restitution: 0.5, friction: 0.5, rolling_friction: 0.1}\n"
           "  - {materials: [sand, steel], normal: hertz, restitution: 0.5, friction: 0.4}\n"
           "domain: {min: [-0.03, -0.01, -0.01], max: [0.08, 0.06, 0.12]}\n"
           "particles:\n"
           "  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.05, 0.05, 0.05]},"
           " radius: 0.004, spacing: 0.01, jitter: 0.0005}\n"
           "walls:\n"
           "  - {name: box, material: steel, box: {min: [0, 0, 0], max: [0.05, 0.05, 0.1],"
           " faces: [ymin, ymax]}}\n"
           // A turntable floor: a spinning wall's spin, rotation and torque are in the checkpoint.
           "  - {name: floor, material: steel, plane: {point: [0.025, 0.025, 0], normal: [0, 0, 1]},"
           " motion: {angular_velocity: [0, 0, 3]}}\n"
           "tools:\n"
           "  - name: blade\n"
           "    material: steel\n"
           "    sphero_radius: 0.001\n"
           "    mesh: {file: blade.obj, motion: {velocity: [0.6, 0, 0], origin: [-0.006, 0, 0]}}\n"
           "simulation:\n"
           "  gravity: [0, 0, -9.81]\n"
           "  time_step: {fraction_of_critical: 0.2}\n"
           "  duration: 0.05\n"
           "  threads: 1\n"
           "deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 0.03, check_interval: 0.005}\n"
           "outputs:\n"
           "  timeseries: {file: timeseries.csv, interval: 0.002, quantities: [time, step, kinetic_energy,"
           " energy_balance, contact_count, wall_forces, tool_forces, tool_work, tool_wrench_mean, tool_fill]}\n"
           "  traces: {file: traces.csv, interval: 0.004, ids: [0, 62]}\n"
           "  frames: {file: frames.h5, interval: 0.01, contacts: true}\n"
           "  checkpoint: {file: checkpoint.h5, interval: 0.02}\n"
        << extra;
  }
  std::string scene() const { return (dir_ / "scene.yaml").string(); }
  CliResult run(const fs::path& out, const std::string& more = "") {
    return run_cli("run '" + scene() + "' --out '" + out.string() + "' " + more);
  }
  fs::path dir_;
};

TEST_F(Checkpoint, ResumedRunWritesTheSameOutputsBitForBit) {
  const fs::path out = dir_ / "out";
  // Long enough for the blade to push some grains out of the domain (removed particles are in the
  // bed) while the others still touch it, the floor and each other after the last checkpoint.
  const std::string longer = "--set simulation.duration=0.11";
  const CliResult straight = run(out, longer);
  ASSERT_EQ(straight.code, 0) << straight.output;
  ASSERT_TRUE(fs::exists(out / "checkpoint.h5")) << straight.output;
  EXPECT_FALSE(fs::exists(out / "checkpoint.h5.part"));
  const std::string files[] = {"timeseries.csv", "traces.csv", "dig_summary.yaml", "frames.xmf"};
  std::map<std::string, std::string> before;
  for (const auto& f : files) before[f] = slurp(out / f);
  const auto frames_before = datasets(out / "frames.h5");
  ASSERT_GT(frames_before.size(), 20u);
  // The blade reached the grains and pushed some out: the dig is not trivially empty.
  EXPECT_THAT(before["dig_summary.yaml"], Not(HasSubstr("draft_peak_step_N: 0\n")));
  EXPECT_THAT(straight.output, Not(HasSubstr("removed after leaving the domain: 0)")));

  // The last checkpoint is at 0.10 s: the resume cuts the 10 ms written after it and runs them again.
  const CliResult resumed = run(out, longer + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr("resumed from"));
  EXPECT_THAT(resumed.output, ::testing::ContainsRegex("at t = 0\\.(0999|100)"));
  EXPECT_THAT(resumed.output, Not(HasSubstr("  particles        0 ")));
  for (const auto& f : files) EXPECT_EQ(slurp(out / f), before[f]) << f << " differs after the resume";
  const auto frames_after = datasets(out / "frames.h5");
  EXPECT_EQ(frames_after.size(), frames_before.size());
  for (const auto& [name, value] : frames_before) {
    const auto it = frames_after.find(name);
    ASSERT_NE(it, frames_after.end()) << name << " is missing after the resume";
    EXPECT_TRUE(it->second == value) << name << " differs after the resume";
  }

  // A checkpoint is also a bed: a new scene starts from it.
  const std::string from = slurp(dir_ / "scene.yaml");
  std::ofstream(dir_ / "from_checkpoint.yaml")
      << std::regex_replace(from, std::regex("particles:\n  - lattice:[^\n]*\n"),
                            "particles: {from_file: out/checkpoint.h5}\n");
  const CliResult check = run_cli("check '" + (dir_ / "from_checkpoint.yaml").string() + "'");
  EXPECT_EQ(check.code, 0) << check.output;
}

TEST_F(Checkpoint, ResumeIsRefusedWhenItCannotContinueTheRun) {
  const fs::path out = dir_ / "out";
  // Nothing to resume from yet: the error names the file.
  CliResult r = run(out, "--resume");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("checkpoint.h5"));

  ASSERT_EQ(run(out).code, 0);
  r = run(out, "--resume --set simulation.duration=0.06");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("other overrides"));

  write_scene("# edited\n");
  r = run(out, "--resume");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("another version of the scene file"));

  // A scene without outputs.checkpoint has nothing to resume.
  std::string text = slurp(dir_ / "scene.yaml");
  text = text.substr(0, text.find("  checkpoint:"));
  std::ofstream(dir_ / "scene.yaml") << text;
  r = run(out, "--resume");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--resume needs outputs.checkpoint"));

  // A bed saved with --save-bed is not a checkpoint.
  write_scene("");
  ASSERT_EQ(run(dir_ / "other", "--save-bed '" + (dir_ / "other" / "checkpoint.h5").string() + "'").code, 0);
  r = run(dir_ / "other", "--resume");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not a checkpoint"));

  // A checkpoint of an older layout is refused by its format, not by a missing dataset.
  ASSERT_EQ(run(dir_ / "old").code, 0);
  const std::string old_file = (dir_ / "old" / "checkpoint.h5").string();
  {
    const hid_t f = H5Fopen(old_file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Adelete(f, "checkpoint_format");
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);  // as the writer's strings
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(f, "checkpoint_format", t, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* older = "soil_dem checkpoint 1";
    H5Awrite(a, t, &older);
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(t);
    H5Fclose(f);
  }
  r = run(dir_ / "old", "--resume");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("written as 'soil_dem checkpoint 1', and this soil_dem resumes only"
                                  " 'soil_dem checkpoint 3'"));
}

TEST_F(Checkpoint, OutputsKeyIsValidated) {
  write_scene("");
  std::string text = slurp(dir_ / "scene.yaml");
  const std::string good = "checkpoint: {file: checkpoint.h5, interval: 0.02}";
  text.replace(text.find(good), good.size(), "checkpoint: {file: checkpoint.h5, interval: 0}");
  std::ofstream(dir_ / "scene.yaml") << text;
  CliResult r = run_cli("check '" + scene() + "'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("outputs.checkpoint.interval"));
  text.replace(text.find("interval: 0}"), 12, "interval: 0.02, every: 3}");
  std::ofstream(dir_ / "scene.yaml") << text;
  r = run_cli("check '" + scene() + "'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("every"));
}

}  // namespace
}  // namespace soil_dem
