// The command-line tool end to end: `check` and `run` on small scenes written to a scratch folder,
// the exit codes of src/cli/commands.h (0 ok, 1 usage, 2 bad input, 3 stopped by a guard), the
// messages for bad scenes (naming the file and the key), and `bench settle`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/scene/scene_loader.h"

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct CliResult {
  int code = -1;      // exit status, -1 if the tool did not exit normally
  std::string output;  // stdout and stderr together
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

// A scratch folder per test, removed at the end.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "soil_dem_cli_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  fs::path dir_;
};

// Sections of a small valid scene: 125 spheres on a lattice in an open box.
struct Scene {
  std::string head = "name: cli_small\n";
  std::string materials =
      "materials:\n"
      "  - {name: sand, density: 2600, youngs_modulus: 1.0e7, poisson_ratio: 0.3}\n";
  std::string interactions =
      "interactions:\n"
      "  - {materials: [sand, sand], normal: hertz, restitution: 0.5, friction: 0.5}\n";
  std::string domain = "domain: {min: [-0.01, -0.01, -0.01], max: [0.06, 0.06, 0.12]}\n";
  std::string particles =
      "particles:\n"
      "  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.05, 0.05, 0.05]},"
      " radius: 0.004, spacing: 0.01, jitter: 0.0005}\n";
  std::string walls =
      "walls:\n"
      "  - {name: box, material: sand, box: {min: [0, 0, 0], max: [0.05, 0.05, 0.1],"
      " faces: [xmin, xmax, ymin, ymax, zmin]}}\n";
  std::string simulation =
      "simulation:\n"
      "  time_step: {fraction_of_critical: 0.2}\n"
      "  duration: 0.01\n"
      "  threads: 1\n";
  std::string outputs =
      "outputs:\n"
      "  timeseries: {file: timeseries.csv, interval: 0.001,"
      " quantities: [time, step, kinetic_energy, contact_count, wall_forces]}\n"
      "  traces: {file: traces.csv, interval: 0.002, ids: [0, 7]}\n";
  std::string str() const {
    return head + materials + interactions + domain + particles + walls + simulation + outputs;
  }
};

std::vector<std::string> read_lines(const fs::path& p, bool* ends_with_newline = nullptr) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (ends_with_newline) *ends_with_newline = !text.empty() && text.back() == '\n';
  std::vector<std::string> lines;
  std::string line;
  std::istringstream is(text);
  while (std::getline(is, line)) lines.push_back(line);
  return lines;
}

std::size_t count_char(const std::string& s, char c) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), c));
}

// Every row has as many fields as the header, and every field of a data row is a number.
void expect_complete_csv(const fs::path& p, std::size_t min_rows) {
  bool newline = false;
  const auto lines = read_lines(p, &newline);
  ASSERT_GE(lines.size(), min_rows + 1) << p;
  EXPECT_TRUE(newline) << p << ": last line is cut";
  const std::size_t commas = count_char(lines[0], ',');
  for (std::size_t k = 1; k < lines.size(); ++k) {
    EXPECT_EQ(count_char(lines[k], ','), commas) << p << " line " << k + 1 << ": " << lines[k];
    std::istringstream fields(lines[k]);
    std::string f;
    while (std::getline(fields, f, ',')) {
      char* end = nullptr;
      std::strtod(f.c_str(), &end);
      EXPECT_TRUE(end != f.c_str() && *end == '\0') << p << " line " << k + 1 << ": field '" << f << "'";
    }
  }
}

TEST_F(Cli, CheckPrintsParticleCountAndCriticalStep) {
  const Scene s;
  const std::string path = write("small.yaml", s.str());
  const CliResult r = run_cli("check '" + path + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("valid"));
  EXPECT_THAT(r.output, ::testing::ContainsRegex("particles +125,"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("critical dt +([0-9.eE+-]+) s"))) << r.output;
  // The printed critical step is the engine's.
  const scene::SceneConfig cfg = scene::parse_scene_text(s.str(), path);
  RunOptions opt;
  opt.threads = 1;
  const Simulation sim(cfg, opt);
  const double printed = std::stod(m[1].str());
  EXPECT_NEAR(printed, sim.time_step().critical, 1e-3 * sim.time_step().critical);
  EXPECT_THAT(r.output, HasSubstr(sim.time_step().critical_source));
  EXPECT_FALSE(fs::exists(dir_ / "out")) << "check must not write outputs";
  // Sleeping grains are named when on, with their thresholds, and not when off.
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("sleeping grains")));
  const CliResult sleepy = run_cli("check '" + path + "' --set simulation.sleep.speed=0.002");
  ASSERT_EQ(sleepy.code, 0) << sleepy.output;
  EXPECT_THAT(sleepy.output, HasSubstr("sleeping grains  in the dig: at rest below 0.002 m/s for 0.05 s"));
}

TEST_F(Cli, SaveBedThenContinueFromIt) {
  const Scene s;
  const std::string path = write("small.yaml", s.str());
  const std::string bed = (dir_ / "bed.h5").string();
  const CliResult r = run_cli("run '" + path + "' --out '" + (dir_ / "a").string() + "' --save-bed '" + bed + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("saved bed        " + bed + " (125 particles)"));
  Scene from_bed = s;
  from_bed.particles = "particles: {from_file: bed.h5}\n";  // relative to the scene file
  const std::string path2 = write("continue.yaml", from_bed.str());
  const CliResult r2 = run_cli("run '" + path2 + "' --out '" + (dir_ / "b").string() + "'");
  ASSERT_EQ(r2.code, 0) << r2.output;
  EXPECT_THAT(r2.output, ::testing::ContainsRegex("particles +125 "));
  const CliResult bad = run_cli("run '" + path + "' --save-bed");
  EXPECT_EQ(bad.code, 1) << bad.output;
}

TEST_F(Cli, RunWritesOutputsAndPrintsASummary) {
  const Scene s;
  const std::string path = write("small.yaml", s.str());
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli("run '" + path + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("summary:"));
  EXPECT_THAT(r.output, ::testing::ContainsRegex("particles +125 "));
  EXPECT_THAT(r.output, ::testing::ContainsRegex("simulated +0.01[0-9]* s in [0-9]+ steps"));
  EXPECT_THAT(r.output, HasSubstr((out / "timeseries.csv").string()));
  EXPECT_THAT(r.output, HasSubstr((out / "traces.csv").string()));
  ASSERT_TRUE(fs::exists(out / "timeseries.csv"));
  ASSERT_TRUE(fs::exists(out / "traces.csv"));
  // 0, 1, ..., 10 ms: 11 rows, plus the header; 2 + 3 x 5 wall columns + 3 scalars.
  const auto ts = read_lines(out / "timeseries.csv");
  EXPECT_EQ(ts.size(), 12u);
  ASSERT_FALSE(ts.empty());
  EXPECT_THAT(ts[0], HasSubstr("time_s"));
  EXPECT_EQ(count_char(ts[0], ','), 4u + 15u - 1u);
  expect_complete_csv(out / "timeseries.csv", 11);
  expect_complete_csv(out / "traces.csv", 6);
}

TEST_F(Cli, RunShowsTheDepositionsProgress) {
  Scene s;
  s.outputs = "deposition: {kinetic_energy_per_particle: 1.0e-30, max_time: 0.02, check_interval: 0.005}\n";
  const std::string path = write("deposit.yaml", s.str());
  const CliResult r = run_cli("run '" + path + "' --out '" + (dir_ / "out").string() + "'");
  ASSERT_EQ(r.code, 0) << r.output;
  // Shown as the phase starts (then every 5 s off a terminal): the limits it runs against.
  EXPECT_THAT(r.output, HasSubstr("deposition: t = 0/0.02 s (max_time)")) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ends when KE < 1e-30 J/particle")) << r.output;
}

struct BadCase {
  const char* label;
  std::string yaml;
  std::vector<std::string> expected;  // substrings of the message besides the file name
};

TEST_F(Cli, BadScenesExitWithCode2NamingTheFileAndTheKey) {
  std::vector<BadCase> cases;
  {
    Scene s;
    s.materials = "materials:\n  - {name: sand, density: 2600\n";  // unclosed flow map
    cases.push_back({"malformed", s.str(), {"malformed YAML", "line "}});
  }
  {
    Scene s;
    s.simulation = "simulation:\n  gravty: [0, 0, -9.81]\n  duration: 0.01\n";
    cases.push_back({"unknown_key", s.str(), {"simulation.gravty", "unknown key"}});
  }
  {
    Scene s;
    s.particles =
        "particles:\n"
        "  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.05, 0.05, 0.05]},"
        " radius: -0.004, spacing: 0.01}\n";
    cases.push_back({"negative_radius", s.str(), {"particles.0.lattice.radius", "-0.004"}});
  }
  {
    Scene s;
    s.materials = "materials:\n  - {name: sand, density: 2600, youngs_modulus: 1.0e7, poisson_ratio: 0.5}\n";
    cases.push_back({"poisson", s.str(), {"materials.0.poisson_ratio", "0.5", "[0, 0.5)"}});
  }
  {
    Scene s;
    s.interactions =
        "interactions:\n  - {materials: [sand, sand], normal: hertz, restitution: 0, friction: 0.5}\n";
    cases.push_back({"restitution", s.str(), {"interactions.0.restitution", "(0, 1]"}});
  }
  {
    Scene s;
    s.particles =
        "particles:\n"
        "  - explicit: {material: sand, spheres: [{position: [0.02, 0.02, 0.02], radius: 0.005},"
        " {position: [0.027, 0.02, 0.02], radius: 0.005}]}\n";
    cases.push_back({"overlap", s.str(), {"particles.0.explicit.spheres.1", "overlaps", "spheres.0"}});
  }
  {
    Scene s;
    s.particles =
        "particles:\n"
        "  - explicit: {material: sand, spheres: [{position: [0.02, 0.02, 0.02], radius: 0.005},"
        " {position: [0.02, 0.02, 0.118], radius: 0.005}]}\n";
    cases.push_back({"outside", s.str(), {"particles.0.explicit.spheres.1", "domain"}});
  }
  {
    Scene s;
    s.particles = "particles: []\n";
    cases.push_back({"empty_particles", s.str(), {"particles", "no particles"}});
  }
  {
    Scene s;
    s.simulation = "simulation:\n  time_step: {dt: 0.01}\n  duration: 0.01\n";
    cases.push_back({"dt_too_large", s.str(), {"simulation.time_step", "critical", "0.01"}});
  }
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.label);
    const std::string path = write(std::string(c.label) + ".yaml", c.yaml);
    for (const char* cmd : {"check", "run"}) {
      const CliResult r = run_cli(std::string(cmd) + " '" + path + "' --out '" + (dir_ / "o").string() + "'");
      if (std::string(cmd) == "check") {
        // check takes no --out: that is a usage error, exit 1.
        EXPECT_EQ(r.code, 1) << r.output;
        const CliResult rc = run_cli("check '" + path + "'");
        EXPECT_EQ(rc.code, 2) << "check " << c.label << ": " << rc.output;
        EXPECT_THAT(rc.output, HasSubstr(path));
        for (const auto& e : c.expected) EXPECT_THAT(rc.output, HasSubstr(e));
        continue;
      }
      EXPECT_EQ(r.code, 2) << "run " << c.label << ": " << r.output;
      EXPECT_THAT(r.output, HasSubstr(path));
      for (const auto& e : c.expected) EXPECT_THAT(r.output, HasSubstr(e));
    }
  }
  // A scene file that does not exist.
  const std::string missing = (dir_ / "missing.yaml").string();
  const CliResult r = run_cli("check '" + missing + "'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(missing));
}

// A stiff lattice resting on the floor of a box (E = 1 GPa; its critical step is ~3.6e-5 s).
Scene stiff_lattice(const std::string& dt) {
  Scene s;
  s.materials = "materials:\n  - {name: sand, density: 2600, youngs_modulus: 1.0e9, poisson_ratio: 0.3}\n";
  s.particles =
      "particles:\n"
      "  - lattice: {material: sand, region: {min: [0, 0, 0], max: [0.05, 0.05, 0.05]},"
      " radius: 0.005, spacing: 0.01}\n";
  s.simulation =
      "simulation:\n"
      "  time_step: {dt: " + dt + ", allow_unstable: true}\n"
      "  duration: 0.2\n"
      "  threads: 1\n";
  s.outputs =
      "outputs:\n"
      "  timeseries: {file: timeseries.csv, interval: 2.0e-4,"
      " quantities: [time, step, kinetic_energy, total_energy, particle_count]}\n";
  return s;
}

// The run stopped by a guard exits 3, prints why, and leaves a complete CSV behind.
void expect_stopped_run(const CliResult& r, const fs::path& out) {
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("stopped"));
  EXPECT_THAT(r.output, ::testing::ContainsRegex("energy|non-finite"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("summary:")));
  ASSERT_TRUE(fs::exists(out / "timeseries.csv"));
  expect_complete_csv(out / "timeseries.csv", 1);
  const auto lines = read_lines(out / "timeseries.csv");
  ASSERT_GE(lines.size(), 2u);
  std::printf("[cli unstable] exit %d; %zu rows; last row: %s\n", r.code, lines.size() - 1,
              lines.back().c_str());
}

TEST_F(Cli, RunStoppedByAGuardExitsWith3AndLeavesCompleteOutputs) {
  // dt ~8.7 x critical: the instability grows over a few steps. (Near 3 x critical the
  // conservative limit -- it includes the tangential mode through rotation -- may still run.)
  const std::string path = write("unstable.yaml", stiff_lattice("3.0e-4").str());
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli("run '" + path + "' --out '" + out.string() + "'");
  expect_stopped_run(r, out);
}

TEST_F(Cli, RunWithHugeTimeStepExitsWith3) {
  // dt ~28 x critical: the first steps blow the packing apart. The run must stop on a guard; it
  // must not end "successfully" after every particle was thrown out of the domain.
  const std::string path = write("unstable.yaml", stiff_lattice("1.0e-3").str());
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli("run '" + path + "' --out '" + out.string() + "'");
  expect_stopped_run(r, out);
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("particles        0 ")));
}

TEST_F(Cli, BenchSettlePrintsThroughput) {
  const CliResult r = run_cli("bench settle --particles 500 --steps 50 --window 50 --threads 1");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::ContainsRegex("bench=settle N=[0-9]+ "));
  EXPECT_THAT(r.output, ::testing::ContainsRegex("pss_win=[0-9.e+]+"));
  EXPECT_THAT(r.output, HasSubstr("steps=50 window=50"));
}

// --shuffle stores the same lattice in random order: the same physics (bed height and contacts to
// round-off), another memory order.
TEST_F(Cli, BenchSettleShuffleSettlesTheSameBed) {
  const auto field = [](const std::string& out, const std::string& key) {
    const std::size_t at = out.find(" " + key + "=");
    return at == std::string::npos ? -1.0 : std::stod(out.substr(at + key.size() + 2));
  };
  const std::string base = "bench settle --particles 500 --steps 300 --window 20 --threads 1";
  const CliResult a = run_cli(base), b = run_cli(base + " --shuffle 7");
  ASSERT_EQ(a.code, 0) << a.output;
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_EQ(field(a.output, "N"), field(b.output, "N"));
  EXPECT_NEAR(field(b.output, "h_bed_m"), field(a.output, "h_bed_m"), 1e-6);
  EXPECT_GT(field(a.output, "h_bed_m"), 0.0);
}

TEST_F(Cli, UnknownCommandOrOptionIsAUsageError) {
  CliResult r = run_cli("frobnicate");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("unknown command 'frobnicate'"));
  EXPECT_THAT(r.output, HasSubstr("usage:"));

  const std::string path = write("small.yaml", Scene().str());
  r = run_cli("check '" + path + "' --bogus 3");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--bogus"));

  r = run_cli("run '" + path + "' --threads");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--threads"));

  r = run_cli("bench settle --particles many");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--particles"));

  r = run_cli("bench sprint");
  EXPECT_EQ(r.code, 1) << r.output;

  r = run_cli("");
  EXPECT_EQ(r.code, 1) << r.output;

  r = run_cli("--help");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("exit codes"));
}

}  // namespace
}  // namespace soil_dem
