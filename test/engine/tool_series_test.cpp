// Tool series in the run outputs: per-interval mean wrench (world and tool frame) in the CSV
// timeseries and the tool series group of the HDF5 frames file (io/tool_series_writer.h), read
// back with the HDF5 C API.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/output_set.h"

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using scene::SeriesQuantity;

constexpr double kR = 0.005, kRs = 0.01, kG = 9.81, kOmega = 2.0;

scene::SceneConfig resting_scene() {
  scene::SceneConfig s;
  s.source = "tool_series_test";
  s.materials.push_back({"sand", 2600.0, 1e7, 0.3});
  s.materials.push_back({"steel", 7800.0, 2e11, 0.3});
  for (const char* other : {"sand", "steel"}) {
    scene::InteractionConfig ic;
    ic.material_a = "sand";
    ic.material_b = other;
    ic.normal = scene::NormalLaw::hertz;
    ic.friction = 0.3;
    ic.restitution = 0.5;
    s.interactions.push_back(ic);
  }
  s.domain.min = {-1, -1, -1};
  s.domain.max = {1, 1, 1};
  s.simulation.gravity = {0, 0, -kG};
  s.simulation.time_step.fraction_of_critical = 0.1;
  s.simulation.duration = 1;
  scene::ExplicitParticles ex;
  ex.material = "sand";
  scene::ExplicitSphere sp;
  sp.position = {0.02, -0.06, kRs + kR - 5.5e-6};  // near the Hertz equilibrium overlap
  sp.radius = kR;
  ex.spheres.push_back(sp);
  s.particles.push_back(ex);
  return s;
}

tool::TriangleMesh plate(double L) {
  tool::TriangleMesh m;
  m.vertices = {Vec3(-L, -L, 0), Vec3(L, -L, 0), Vec3(L, L, 0), Vec3(-L, L, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

// The plate turns about the world z axis: body and world frames differ more and more.
ToolState turning(double t) {
  ToolState s;
  s.T_world_body.linear() = Eigen::AngleAxisd(kOmega * t, Vec3::UnitZ()).toRotationMatrix();
  s.w_world = Vec3(0, 0, kOmega);
  return s;
}

struct Step {
  double t, dt;
  Vec3 f, tau;
  Eigen::Matrix3d R;
};

std::vector<double> read_doubles(hid_t file, const std::string& name, std::vector<hsize_t>* dims = nullptr,
                                 std::string* units = nullptr) {
  std::vector<double> out;
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) return out;
  const hid_t sp = H5Dget_space(d);
  std::vector<hsize_t> dd(H5Sget_simple_extent_ndims(sp));
  H5Sget_simple_extent_dims(sp, dd.data(), nullptr);
  hsize_t n = 1;
  for (hsize_t x : dd) n *= x;
  out.resize(n);
  if (n) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  if (dims) *dims = dd;
  if (units && H5Aexists(d, "units") > 0) {
    const hid_t a = H5Aopen(d, "units", H5P_DEFAULT);
    // Variable-length UTF-8, as every string the engine writes (src/engine/io/h5.h).
    const hid_t t = H5Aget_type(a);
    EXPECT_GT(H5Tis_variable_str(t), 0);
    char* p = nullptr;
    H5Aread(a, t, &p);
    *units = p ? p : "";
    if (p) H5free_memory(p);
    H5Tclose(t);
    H5Aclose(a);
  }
  H5Sclose(sp);
  H5Dclose(d);
  return out;
}

class ToolSeries : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("soil_dem_series_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ToolSeries, MeanWrenchInCsvAndHdf5) {
  scene::SceneConfig sc = resting_scene();
  scene::TimeSeriesOutput ts;
  ts.interval = 2e-3;
  ts.quantities = {SeriesQuantity::time, SeriesQuantity::tool_forces, SeriesQuantity::tool_wrench_mean,
                   SeriesQuantity::tool_torques_body, SeriesQuantity::tool_pose, SeriesQuantity::tool_fill,
                   SeriesQuantity::tool_energy_per_volume};
  sc.outputs.timeseries = ts;
  scene::FrameOutput fr;
  fr.interval = 5e-3;
  sc.outputs.frames = fr;
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(sc, opt);
  sim.add_tool(ToolBody("plate", plate(0.1), kRs, 1), turning);
  const double mass = sim.particles().mass[0];
  std::vector<Step> steps;
  {
    io::OutputSet out(sc.outputs, dir_.string(), sim);
    out.on_step(sim);
    double t_prev = sim.time();
    while (sim.time() < 0.02 - 0.5 * sim.dt()) {
      sim.step();
      const ToolBody& tool = sim.tools()[0];
      steps.push_back({sim.time(), sim.time() - t_prev, tool.force_world, tool.torque_world,
                       tool.state().T_world_body.linear()});
      t_prev = sim.time();
      out.on_step(sim);
    }
    out.finish(sim);
  }
  ASSERT_GT(steps.size(), 100u);
  // Expected mean over (t0, t1]: the steps ending in that range, each held over its dt.
  auto mean_over = [&](double t0, double t1, bool body, bool torque) {
    Vec3 sum = Vec3::Zero();
    double T = 0;
    for (const Step& s : steps) {
      if (s.t <= t0 + 1e-12 || s.t > t1 + 1e-12) continue;
      const Vec3 v = torque ? s.tau : s.f;
      sum += (body ? Vec3(s.R.transpose() * v) : v) * s.dt;
      T += s.dt;
    }
    return T > 0 ? Vec3(sum / T) : Vec3::Zero();
  };

  // HDF5: /tools/plate/series, one row per timeseries row.
  const std::string h5 = (dir_ / "frames.h5").string();
  const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const std::string g = "/tools/plate/series/";
  std::vector<hsize_t> dims;
  std::string units;
  const auto time = read_doubles(f, g + "time", &dims, &units);
  EXPECT_EQ(units, "s");
  const std::size_t rows = time.size();
  EXPECT_EQ(rows, 11u);  // t = 0, 0.002, ..., 0.02
  for (const char* n : {"force", "force_body", "mean_force", "mean_force_body"}) {
    read_doubles(f, g + n, &dims, &units);
    EXPECT_EQ(dims, (std::vector<hsize_t>{rows, 3})) << n;
    EXPECT_EQ(units, "N") << n;
  }
  for (const char* n : {"torque", "torque_body", "mean_torque", "mean_torque_body"}) {
    read_doubles(f, g + n, &dims, &units);
    EXPECT_EQ(dims, (std::vector<hsize_t>{rows, 3})) << n;
    EXPECT_EQ(units, "N m") << n;
  }
  const auto quat = read_doubles(f, g + "orientation", &dims, &units);
  EXPECT_EQ(dims, (std::vector<hsize_t>{rows, 4}));
  const auto pos = read_doubles(f, g + "position", &dims, &units);
  EXPECT_EQ(units, "m");
  for (const char* n : {"fill_bulk_volume", "fill_solid_volume"}) {
    read_doubles(f, g + n, &dims, &units);
    EXPECT_EQ(units, "m^3") << n;
  }
  read_doubles(f, g + "energy_per_bulk_volume", &dims, &units);
  EXPECT_EQ(units, "J/m^3");
  const auto mf = read_doubles(f, g + "mean_force");
  const auto mfb = read_doubles(f, g + "mean_force_body");
  const auto mtb = read_doubles(f, g + "mean_torque_body");
  const auto dur = read_doubles(f, g + "mean_duration");
  const auto work = read_doubles(f, g + "work");
  ASSERT_EQ(mf.size(), 3 * rows);
  EXPECT_EQ(dur[0], 0.0);  // the row of time 0 averages nothing
  double weight_impulse = 0, span = 0;
  for (std::size_t r = 1; r < rows; ++r) {
    EXPECT_NEAR(dur[r], time[r] - time[r - 1], 1e-12) << r;
    const Vec3 e = mean_over(time[r - 1], time[r], false, false);
    const Vec3 eb = mean_over(time[r - 1], time[r], true, false);
    const Vec3 etb = mean_over(time[r - 1], time[r], true, true);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(mf[3 * r + k], e[k], 1e-9 * mass * kG) << r;
      EXPECT_NEAR(mfb[3 * r + k], eb[k], 1e-9 * mass * kG) << r;
      EXPECT_NEAR(mtb[3 * r + k], etb[k], 1e-9 * mass * kG * 0.1) << r;
    }
    weight_impulse += mf[3 * r + 2] * dur[r];
    span += dur[r];
    // Orientation: the turning plate's quaternion (w, 0, 0, z) at the row's time.
    const Eigen::Quaterniond q(Eigen::AngleAxisd(kOmega * time[r], Vec3::UnitZ()));
    const double sign = quat[4 * r] * q.w() < 0 ? -1 : 1;
    EXPECT_NEAR(sign * quat[4 * r], q.w(), 1e-12);
    EXPECT_NEAR(sign * quat[4 * r + 3], q.z(), 1e-12);
    EXPECT_NEAR(pos[3 * r], 0.0, 1e-15);
  }
  // The sphere rests on the plate: over the run the plate carries its weight.
  EXPECT_NEAR(weight_impulse / span, -mass * kG, 0.02 * mass * kG);
  // The body-frame mean differs from the world mean once the plate has turned (0.04 rad).
  EXPECT_GT(std::abs(mfb[3 * (rows - 1)] - mf[3 * (rows - 1)]) + std::abs(mfb[3 * (rows - 1) + 1] - mf[3 * (rows - 1) + 1]), 0.0);
  EXPECT_EQ(work.size(), rows);
  std::int64_t row_count = -1;
  const hid_t grp = H5Gopen2(f, "/tools/plate/series", H5P_DEFAULT);
  const hid_t a = H5Aopen(grp, "row_count", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT64, &row_count);
  H5Aclose(a);
  H5Gclose(grp);
  EXPECT_EQ(row_count, static_cast<std::int64_t>(rows));
  // The surface loads still go into the same file at the end.
  EXPECT_GT(H5Lexists(f, "/tools/plate/surface", H5P_DEFAULT), 0);
  H5Fclose(f);

  // CSV: the same means (printed with 10 digits).
  std::ifstream in(dir_ / "timeseries.csv");
  std::string header;
  std::getline(in, header);
  std::vector<std::string> cols;
  {
    std::istringstream hs(header);
    std::string c;
    while (std::getline(hs, c, ',')) cols.push_back(c);
  }
  auto col = [&](const std::string& n) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == n) return static_cast<int>(i);
    return -1;
  };
  const int cz = col("tool.plate.mean_fz_N"), cbx = col("tool.plate.mean_body_fx_N"), cqw = col("tool.plate.qw");
  ASSERT_GE(cz, 0);
  ASSERT_GE(cbx, 0);
  ASSERT_GE(cqw, 0);
  EXPECT_GE(col("tool.plate.body_tz_Nm"), 0);
  EXPECT_GE(col("tool.plate.energy_per_bulk_volume_J_m3"), 0);
  EXPECT_GE(col("tool.plate.mean_body_tz_Nm"), 0);
  std::string line;
  std::size_t r = 0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) v.push_back(std::stod(c));
    ASSERT_EQ(v.size(), cols.size());
    ASSERT_LT(r, rows);
    EXPECT_NEAR(v[cz], mf[3 * r + 2], 1e-8 * mass * kG) << r;
    EXPECT_NEAR(v[cbx], mfb[3 * r], 1e-8 * mass * kG) << r;
    EXPECT_NEAR(std::abs(v[cqw]), std::abs(quat[4 * r]), 1e-9) << r;
    ++r;
  }
  EXPECT_EQ(r, rows);
}

// Frames without a timeseries: the tool series follows the frames interval.
TEST_F(ToolSeries, FramesIntervalWithoutTimeseries) {
  scene::SceneConfig sc = resting_scene();
  scene::FrameOutput fr;
  fr.interval = 5e-3;
  sc.outputs.frames = fr;
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(sc, opt);
  sim.add_tool(ToolBody("plate", plate(0.1), kRs, 1), turning);
  {
    io::OutputSet out(sc.outputs, dir_.string(), sim);
    out.on_step(sim);
    while (sim.time() < 0.02 - 0.5 * sim.dt()) {
      sim.step();
      out.on_step(sim);
    }
    out.finish(sim);
  }
  const hid_t f = H5Fopen((dir_ / "frames.h5").string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const auto time = read_doubles(f, "/tools/plate/series/time");
  H5Fclose(f);
  ASSERT_EQ(time.size(), 5u);  // 0, 0.005, ..., 0.02
  EXPECT_NEAR(time[2], 0.01, 1e-5);
}

}  // namespace
}  // namespace soil_dem
