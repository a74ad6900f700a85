// Output writers: CSV time series and traces, HDF5 frames (layout, compression, determinism,
// readability from h5py, and files left behind by a run stopped by an error).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/hdf5_writer.h"
#include "soil_dem/io/output_set.h"
#include "soil_dem/io/timeseries_writer.h"
#include "soil_dem/io/trace_writer.h"
#include "soil_dem/io/xdmf_writer.h"

namespace fs = std::filesystem;
using namespace soil_dem;

namespace {

constexpr double kDt = 1e-5;  // s
constexpr double kRadius = 0.005;  // m

// Four spheres over a floor: 0 and 1 rest on it with a small overlap (contacts from the start),
// 2 falls from above, 3 touches 1 from the side.
scene::SceneConfig make_scene() {
  scene::SceneConfig sc;
  sc.source = "output_test (programmatic)";
  sc.name = "output_test";
  sc.materials.push_back({"sand", 2600.0, 1e7, 0.3});
  scene::InteractionConfig ia;
  ia.material_a = ia.material_b = "sand";
  ia.normal = scene::NormalLaw::hertz;
  ia.restitution = 0.5;
  ia.friction = 0.5;
  sc.interactions.push_back(ia);
  scene::ExplicitParticles ex;
  ex.material = "sand";
  auto sphere = [](double x, double y, double z, double vx = 0) {
    scene::ExplicitSphere s;
    s.position = {x, y, z};
    s.radius = kRadius;
    s.velocity = {vx, 0, 0};
    return s;
  };
  ex.spheres.push_back(sphere(0.0, 0.0, 0.00499));
  ex.spheres.push_back(sphere(0.03, 0.0, 0.00499, 0.05));
  ex.spheres.push_back(sphere(-0.02, 0.01, 0.03));
  ex.spheres.push_back(sphere(0.03999, 0.0, 0.00499));
  sc.particles.push_back(ex);
  scene::WallConfig floor;
  floor.name = "floor";
  floor.material = "sand";
  floor.geometry = scene::PlaneWall{{0, 0, 0}, {0, 0, 1}};
  floor.motion = scene::FixedMotion{};
  sc.walls.push_back(floor);
  sc.domain.min = {-0.1, -0.1, -0.05};
  sc.domain.max = {0.1, 0.1, 0.2};
  sc.simulation.time_step.dt = kDt;
  sc.simulation.duration = 200 * kDt;
  sc.simulation.threads = 1;
  return sc;
}

// A scratch folder per test, removed afterwards unless the test failed.
class OutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("soil_dem_output_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string dir(const std::string& sub = "") const { return (sub.empty() ? dir_ : dir_ / sub).string(); }
  fs::path dir_;
};

// Steps `steps` times with the outputs driven as the CLI does (on_step at t = 0 and after every
// step), then finish().
void run(Simulation& sim, io::OutputSet& out, long steps) {
  out.on_step(sim);
  for (long s = 0; s < steps; ++s) {
    sim.step();
    out.on_step(sim);
  }
  out.finish(sim);
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::vector<std::string> split(const std::string& s, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);) out.push_back(item);
  return out;
}

double num(const std::string& s) { return std::stod(s); }

void expect_rel(double expected, double actual, const std::string& what) {
  EXPECT_NEAR(expected, actual, 1e-9 * std::max(1e-30, std::abs(expected)) + 1e-300) << what;
}

// ---- HDF5 reading helpers (C API) -------------------------------------------------------

struct H {
  hid_t id;
  herr_t (*closer)(hid_t);
  H(hid_t i, herr_t (*c)(hid_t)) : id(i), closer(c) {}
  ~H() {
    if (id >= 0) closer(id);
  }
  H(const H&) = delete;
  H& operator=(const H&) = delete;
  operator hid_t() const { return id; }
};

hid_t open_file(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
}

std::int64_t attr_i64(hid_t loc, const char* obj, const char* name) {
  H a(H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  EXPECT_GE(a.id, 0) << obj << " @" << name;
  std::int64_t v = -12345;
  EXPECT_GE(H5Aread(a, H5T_NATIVE_INT64, &v), 0) << name;
  return v;
}

double attr_double(hid_t loc, const char* obj, const char* name) {
  H a(H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  EXPECT_GE(a.id, 0) << obj << " @" << name;
  double v = std::numeric_limits<double>::quiet_NaN();
  EXPECT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, &v), 0) << name;
  return v;
}

std::string attr_string(hid_t loc, const std::string& obj, const char* name) {
  H a(H5Aopen_by_name(loc, obj.c_str(), name, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a.id < 0) return "<missing attribute " + obj + " @" + name + ">";
  H t(H5Aget_type(a), H5Tclose);
  if (H5Tis_variable_str(t) <= 0) return "<not a variable-length string>";
  char* p = nullptr;
  H mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem, H5T_VARIABLE);
  H5Tset_cset(mem, H5Tget_cset(t));
  if (H5Aread(a, mem, &p) < 0 || !p) return "<unreadable>";
  std::string s(p);
  H5free_memory(p);
  return s;
}

std::vector<hsize_t> dims_of(hid_t file, const std::string& path) {
  H ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (ds.id < 0) return {};
  H sp(H5Dget_space(ds), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(sp);
  std::vector<hsize_t> d(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(sp, d.data(), nullptr);
  return d;
}

template <class T>
std::vector<T> read_all(hid_t file, const std::string& path, hid_t mem_type) {
  H ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  EXPECT_GE(ds.id, 0) << path;
  if (ds.id < 0) return {};
  H sp(H5Dget_space(ds), H5Sclose);
  std::vector<T> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
  if (!v.empty()) {
    EXPECT_GE(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << path;
  }
  return v;
}

// Every dataset of the file: path -> raw bytes in the file's own type.
herr_t collect(hid_t obj, const char* name, const H5O_info_t* info, void* data) {
  if (info->type != H5O_TYPE_DATASET) return 0;
  auto* out = static_cast<std::map<std::string, std::vector<unsigned char>>*>(data);
  H ds(H5Dopen2(obj, name, H5P_DEFAULT), H5Dclose);
  H t(H5Dget_type(ds), H5Tclose);
  H sp(H5Dget_space(ds), H5Sclose);
  const std::size_t n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)) * H5Tget_size(t);
  std::vector<unsigned char> bytes(n);
  if (n && H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0) return -1;
  (*out)[name] = std::move(bytes);
  return 0;
}

std::map<std::string, std::vector<unsigned char>> all_datasets(const std::string& path) {
  std::map<std::string, std::vector<unsigned char>> out;
  H f(open_file(path), H5Fclose);
  EXPECT_GE(f.id, 0) << path;
  if (f.id < 0) return out;
  EXPECT_GE(H5Ovisit(f, H5_INDEX_NAME, H5_ITER_INC, collect, &out), 0) << path;
  return out;
}

std::string run_command(const std::string& cmd, int* status) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    *status = -1;
    return out;
  }
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  *status = ::pclose(p);
  return out;
}

}  // namespace

// ---- time series -------------------------------------------------------------------------

TEST_F(OutputTest, TimeSeriesHeaderRowsAndValues) {
  scene::SceneConfig sc = make_scene();
  scene::TimeSeriesOutput ts;
  ts.interval = 20 * kDt;
  using Q = scene::SeriesQuantity;
  ts.quantities = {Q::time, Q::step, Q::kinetic_energy, Q::coordination_number, Q::wall_forces,
                   Q::contact_count, Q::particle_count, Q::energy_balance};
  sc.outputs.timeseries = ts;
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir(), sim);
  ASSERT_EQ(out.files().size(), 1u);
  EXPECT_EQ(out.files()[0], (dir_ / "timeseries.csv").lexically_normal().string());
  run(sim, out, 200);

  const auto lines = read_lines(out.files()[0]);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0],
            "time_s,step,kinetic_energy_J,coordination_number,wall.floor.fx_N,wall.floor.fy_N,"
            "wall.floor.fz_N,contact_count,particle_count,energy_balance_J");
  // Writes at steps 0, 20, ..., 200; finish() adds nothing (step 200 was just written).
  ASSERT_EQ(lines.size(), 1u + 11u);
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto cols = split(lines[r]);
    ASSERT_EQ(cols.size(), 10u) << lines[r];
    EXPECT_EQ(cols[1], std::to_string(20 * (r - 1))) << lines[r];
    EXPECT_NEAR(num(cols[0]), 20 * kDt * (r - 1), 1e-12) << lines[r];
    EXPECT_EQ(cols[8], "4") << lines[r];  // particle_count
  }
  const auto last = split(lines.back());
  const EnergyReport e = sim.energies();
  const ContactStats c = sim.contact_stats();
  expect_rel(sim.time(), num(last[0]), "time");
  EXPECT_EQ(last[1], std::to_string(sim.step_count()));
  expect_rel(e.kinetic(), num(last[2]), "kinetic energy");
  expect_rel(c.coordination, num(last[3]), "coordination");
  expect_rel(sim.walls()[0].force.z(), num(last[6]), "floor fz");
  EXPECT_LT(num(last[6]), 0.0) << "the spheres resting on the floor push it down";
  EXPECT_EQ(last[7], std::to_string(c.contacts));
  expect_rel(e.balance(), num(last[9]), "energy balance");
}

TEST_F(OutputTest, FinishWritesTheEndStateOnce) {
  scene::SceneConfig sc = make_scene();
  scene::TimeSeriesOutput ts;
  ts.interval = 20 * kDt;
  ts.quantities = {scene::SeriesQuantity::step, scene::SeriesQuantity::time};
  sc.outputs.timeseries = ts;
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir("nested/run"), sim);
  run(sim, out, 205);
  out.finish(sim);  // idempotent
  out.on_step(sim);  // ignored after finish
  const auto lines = read_lines(out.files()[0]);
  ASSERT_EQ(lines.size(), 1u + 11u + 1u);
  EXPECT_EQ(lines[0], "step,time_s");
  EXPECT_EQ(split(lines.back())[0], "205");
  EXPECT_EQ(split(lines[lines.size() - 2])[0], "200");
}

TEST_F(OutputTest, IntervalShorterThanTheStepWritesEveryStep) {
  scene::SceneConfig sc = make_scene();
  scene::TimeSeriesOutput ts;
  ts.interval = 0.3 * kDt;
  ts.quantities = {scene::SeriesQuantity::step};
  sc.outputs.timeseries = ts;
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir(), sim);
  run(sim, out, 10);
  const auto lines = read_lines(out.files()[0]);
  ASSERT_EQ(lines.size(), 1u + 11u);  // once per step, never twice for the same step
  for (std::size_t r = 1; r < lines.size(); ++r) EXPECT_EQ(lines[r], std::to_string(r - 1));
}

TEST_F(OutputTest, InvalidConfigurationsAreErrors) {
  scene::SceneConfig sc = make_scene();
  Simulation sim(sc);
  scene::OutputConfig cfg;
  cfg.timeseries = scene::TimeSeriesOutput{};
  cfg.timeseries->interval = 0;
  cfg.timeseries->quantities = {scene::SeriesQuantity::time};
  EXPECT_THROW(io::OutputSet(cfg, dir(), sim), Error);
  cfg.timeseries->interval = 1e-3;
  cfg.timeseries->quantities.clear();
  EXPECT_THROW(io::OutputSet(cfg, dir(), sim), Error);
  cfg.timeseries->quantities = {scene::SeriesQuantity::time};
  cfg.traces = scene::TraceOutput{};
  cfg.traces->interval = 1e-3;
  cfg.traces->file = "timeseries.csv";  // same file twice
  cfg.traces->ids = {0};
  EXPECT_THROW(io::OutputSet(cfg, dir(), sim), Error);
}

// ---- traces --------------------------------------------------------------------------------

TEST_F(OutputTest, TracesFollowTheRequestedIds) {
  scene::SceneConfig sc = make_scene();
  scene::TraceOutput tr;
  tr.interval = 20 * kDt;
  tr.ids = {2, 0};
  sc.outputs.traces = tr;
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir(), sim);
  run(sim, out, 200);

  const auto lines = read_lines(out.files()[0]);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,fx_N,fy_N,fz_N");
  ASSERT_EQ(lines.size(), 1u + 2u * 11u);
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto cols = split(lines[r]);
    ASSERT_EQ(cols.size(), 14u);
    EXPECT_EQ(cols[1], (r % 2 == 1) ? "2" : "0") << lines[r];
  }
  // The last rows hold the final state of ids 2 and 0 (found by id, not by index).
  const ParticleState& s = sim.particles();
  for (int back = 0; back < 2; ++back) {
    const auto cols = split(lines[lines.size() - 1 - back]);
    const std::int64_t id = std::stoll(cols[1]);
    std::size_t i = 0;
    while (i < s.size() && s.id[i] != id) ++i;
    ASSERT_LT(i, s.size());
    expect_rel(sim.time(), num(cols[0]), "time");
    for (int k = 0; k < 3; ++k) {
      expect_rel(s.position[i][k], num(cols[2 + k]), "x");
      expect_rel(s.velocity[i][k], num(cols[5 + k]), "v");
      expect_rel(s.angular_velocity[i][k], num(cols[8 + k]), "w");
      expect_rel(s.force[i][k], num(cols[11 + k]), "f");
    }
  }
  // Particle 2 was falling freely: its row shows it lower than it started, with a downward speed.
  const auto p2 = split(lines[lines.size() - 2]);
  EXPECT_LT(num(p2[4]), 0.03);
  EXPECT_LT(num(p2[7]), 0.0);
}

TEST_F(OutputTest, TracesSurviveReorderingAndSkipRemovedParticles) {
  scene::SceneConfig sc = make_scene();
  Simulation sim(sc);
  scene::TraceOutput tr;
  tr.ids = {1, 3};
  const std::string path = dir() + "/t.csv";
  fs::create_directories(dir());
  io::TraceWriter w(tr, path, sim);
  w.write(sim);
  // Swap storage slots 1 and 3 (what a spatial sort would do).
  ParticleState& s = sim.mutable_particles();
  auto swap_all = [&](std::size_t a, std::size_t b) {
    std::swap(s.position[a], s.position[b]);
    std::swap(s.velocity[a], s.velocity[b]);
    std::swap(s.angular_velocity[a], s.angular_velocity[b]);
    std::swap(s.force[a], s.force[b]);
    std::swap(s.torque[a], s.torque[b]);
    std::swap(s.radius[a], s.radius[b]);
    std::swap(s.mass[a], s.mass[b]);
    std::swap(s.inv_mass[a], s.inv_mass[b]);
    std::swap(s.inv_inertia[a], s.inv_inertia[b]);
    std::swap(s.material[a], s.material[b]);
    std::swap(s.flags[a], s.flags[b]);
    std::swap(s.id[a], s.id[b]);
  };
  swap_all(1, 3);
  w.write(sim);
  s.flags[1] |= kRemoved;  // storage slot 1 now holds id 3
  w.write(sim);
  w.close();
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 1u + 2u + 2u + 1u);
  EXPECT_EQ(split(lines[1])[1], "1");
  EXPECT_EQ(split(lines[2])[1], "3");
  // Same particle, same position, after the swap.
  EXPECT_EQ(split(lines[3])[1], "1");
  EXPECT_EQ(split(lines[3])[2], split(lines[1])[2]);
  EXPECT_EQ(split(lines[4])[1], "3");
  EXPECT_EQ(split(lines[4])[2], split(lines[2])[2]);
  EXPECT_EQ(split(lines[5])[1], "1");  // 3 is removed
}

TEST_F(OutputTest, UnknownTracedIdIsAnErrorNamingTheRange) {
  scene::SceneConfig sc = make_scene();
  scene::TraceOutput tr;
  tr.interval = 1e-4;
  tr.ids = {0, 99};
  sc.outputs.traces = tr;
  Simulation sim(sc);
  try {
    io::OutputSet out(sc.outputs, dir(), sim);
    FAIL() << "no error for id 99";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("99"), std::string::npos) << msg;
    EXPECT_NE(msg.find("0..3"), std::string::npos) << msg;
  }
}

// ---- HDF5 frames ---------------------------------------------------------------------------

namespace {

scene::SceneConfig frames_scene(int compression, bool contacts) {
  scene::SceneConfig sc = make_scene();
  scene::FrameOutput fr;
  fr.interval = 50 * kDt;
  fr.compression = compression;
  fr.contacts = contacts;
  sc.outputs.frames = fr;
  return sc;
}

void check_layout(hid_t file, const std::string& path, int compression, hsize_t expect_chunk_rows) {
  H ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  ASSERT_GE(ds.id, 0) << path;
  H dcpl(H5Dget_create_plist(ds), H5Pclose);
  EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED) << path;
  hsize_t chunk[2] = {0, 0};
  const int rank = H5Pget_chunk(dcpl, 2, chunk);
  EXPECT_GE(rank, 1) << path;
  EXPECT_EQ(chunk[0], expect_chunk_rows) << path;
  const int nf = H5Pget_nfilters(dcpl);
  if (compression == 0) {
    EXPECT_EQ(nf, 0) << path;
    return;
  }
  ASSERT_EQ(nf, 2) << path;
  unsigned flags = 0, cd[4] = {0, 0, 0, 0}, filter_config = 0;
  std::size_t ncd = 4;
  char name[64];
  EXPECT_EQ(H5Pget_filter2(dcpl, 0, &flags, &ncd, cd, sizeof name, name, &filter_config), H5Z_FILTER_SHUFFLE)
      << path;
  ncd = 4;
  EXPECT_EQ(H5Pget_filter2(dcpl, 1, &flags, &ncd, cd, sizeof name, name, &filter_config), H5Z_FILTER_DEFLATE)
      << path;
  ASSERT_GE(ncd, 1u);
  EXPECT_EQ(cd[0], static_cast<unsigned>(compression)) << path;
}

}  // namespace

TEST_F(OutputTest, FramesLayoutShapesUnitsAndCompression) {
  scene::SceneConfig sc = frames_scene(4, true);
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir(), sim);
  run(sim, out, 200);
  const std::string path = out.files()[0];

  H f(open_file(path), H5Fclose);
  ASSERT_GE(f.id, 0) << path;
  EXPECT_EQ(attr_string(f, ".", "format"), "soil_dem frames 1");
  EXPECT_EQ(attr_string(f, ".", "scene_name"), "output_test");
  EXPECT_EQ(attr_string(f, ".", "scene_source"), sc.source);
  EXPECT_FALSE(attr_string(f, ".", "units").empty());
  EXPECT_DOUBLE_EQ(attr_double(f, ".", "dt_s"), sim.dt());
  EXPECT_DOUBLE_EQ(attr_double(f, ".", "critical_dt_s"), sim.time_step().critical);
  EXPECT_EQ(attr_i64(f, ".", "particle_count_initial"), 4);
  EXPECT_EQ(attr_i64(f, ".", "seed"), 1);
  {
    H a(H5Aopen(f, "gravity_m_s2", H5P_DEFAULT), H5Aclose);
    ASSERT_GE(a.id, 0);
    std::array<double, 3> g{};
    ASSERT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, g.data()), 0);
    EXPECT_DOUBLE_EQ(g[2], -9.81);
    H a2(H5Aopen(f, "material_density_kg_m3", H5P_DEFAULT), H5Aclose);
    ASSERT_GE(a2.id, 0);
    double rho = 0;
    ASSERT_GE(H5Aread(a2, H5T_NATIVE_DOUBLE, &rho), 0);
    EXPECT_DOUBLE_EQ(rho, 2600.0);
  }

  // Frames at steps 0, 50, 100, 150, 200.
  ASSERT_EQ(attr_i64(f, "frames", "frame_count"), 5);
  H frames(H5Gopen2(f, "frames", H5P_DEFAULT), H5Gclose);
  H5G_info_t ginfo{};
  ASSERT_GE(H5Gget_info(frames, &ginfo), 0);
  EXPECT_EQ(ginfo.nlinks, 5u);
  for (int k = 0; k < 5; ++k) {
    char g[64];
    std::snprintf(g, sizeof g, "frames/%06d", k);
    const std::string fr = g;
    EXPECT_EQ(attr_i64(f, g, "step"), 50 * k) << fr;
    EXPECT_NEAR(attr_double(f, g, "time_s"), 50 * k * kDt, 1e-12) << fr;
    for (const char* v : {"position", "velocity", "angular_velocity", "force"}) {
      EXPECT_EQ(dims_of(f, fr + "/" + v), (std::vector<hsize_t>{4, 3})) << fr << "/" << v;
      check_layout(f, fr + "/" + v, 4, 4);
    }
    for (const char* v : {"radius", "material", "id", "flags"}) {
      EXPECT_EQ(dims_of(f, fr + "/" + v), (std::vector<hsize_t>{4})) << fr << "/" << v;
      check_layout(f, fr + "/" + v, 4, 4);
    }
    EXPECT_EQ(dims_of(f, fr + "/wall_force"), (std::vector<hsize_t>{1, 3})) << fr;
    EXPECT_EQ(attr_string(f, fr + "/position", "units"), "m");
    EXPECT_EQ(attr_string(f, fr + "/velocity", "units"), "m/s");
    EXPECT_EQ(attr_string(f, fr + "/angular_velocity", "units"), "rad/s");
    EXPECT_EQ(attr_string(f, fr + "/force", "units"), "N");
    EXPECT_EQ(attr_string(f, fr + "/radius", "units"), "m");
    EXPECT_EQ(attr_string(f, fr + "/contacts/point", "units"), "m");
    EXPECT_EQ(attr_string(f, fr + "/contacts/force", "units"), "N");
    EXPECT_EQ(attr_string(f, fr + "/contacts/overlap", "units"), "m");
    // Types as documented.
    H ds(H5Dopen2(f, (fr + "/material").c_str(), H5P_DEFAULT), H5Dclose);
    H t(H5Dget_type(ds), H5Tclose);
    EXPECT_EQ(H5Tget_size(t), 2u);
    EXPECT_EQ(H5Tget_sign(t), H5T_SGN_NONE);
  }

  // The last frame is the final state.
  const auto pos = read_all<double>(f, "frames/000004/position", H5T_NATIVE_DOUBLE);
  const auto ids = read_all<std::int64_t>(f, "frames/000004/id", H5T_NATIVE_INT64);
  const auto radius = read_all<double>(f, "frames/000004/radius", H5T_NATIVE_DOUBLE);
  const ParticleState& s = sim.particles();
  ASSERT_EQ(pos.size(), 3 * s.size());
  ASSERT_EQ(ids.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(ids[i], s.id[i]);
    EXPECT_EQ(radius[i], s.radius[i]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(pos[3 * i + c], s.position[i][c]);
  }
  EXPECT_EQ(attr_double(f, "frames/000004", "time_s"), sim.time());
  const auto wf = read_all<double>(f, "frames/000004/wall_force", H5T_NATIVE_DOUBLE);
  ASSERT_EQ(wf.size(), 3u);
  EXPECT_EQ(wf[2], sim.walls()[0].force.z());

  // Contacts: the resting spheres touch the floor (id_j = -1 for wall 0) from the first frame.
  const auto contacts = sim.contacts();
  const auto id_j = read_all<std::int64_t>(f, "frames/000004/contacts/id_j", H5T_NATIVE_INT64);
  EXPECT_EQ(id_j.size(), contacts.size());
  EXPECT_EQ(dims_of(f, "frames/000004/contacts/point"), (std::vector<hsize_t>{contacts.size(), 3}));
  const auto id_j0 = read_all<std::int64_t>(f, "frames/000000/contacts/id_j", H5T_NATIVE_INT64);
  EXPECT_NE(std::count(id_j0.begin(), id_j0.end(), -1), 0) << "no floor contact in frame 0";
  H wn(H5Aopen(f, "wall_names", H5P_DEFAULT), H5Aclose);
  EXPECT_GE(wn.id, 0);
}

TEST_F(OutputTest, FramesWithoutCompressionAreStillChunked) {
  scene::SceneConfig sc = frames_scene(0, false);
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir(), sim);
  run(sim, out, 60);  // frames at 0, 50, and the end state at 60
  H f(open_file(out.files()[0]), H5Fclose);
  ASSERT_GE(f.id, 0);
  ASSERT_EQ(attr_i64(f, "frames", "frame_count"), 3);
  EXPECT_EQ(attr_i64(f, "frames/000002", "step"), 60);
  check_layout(f, "frames/000001/position", 0, 4);
  check_layout(f, "frames/000001/id", 0, 4);
  H5E_BEGIN_TRY { EXPECT_LT(H5Gopen2(f, "frames/000000/contacts", H5P_DEFAULT), 0); }
  H5E_END_TRY;
}

TEST_F(OutputTest, FramesWithNoParticlesAndNoContacts) {
  scene::SceneConfig sc = frames_scene(6, true);
  Simulation sim(sc);
  ParticleState& s = sim.mutable_particles();
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.flags[i] |= kRemoved;
    s.refresh_inverse(i);
  }
  sim.invalidate_neighbors();
  sim.step();  // rebuilds the neighbour list without the removed spheres: no contacts
  ASSERT_TRUE(sim.contacts().empty());
  const std::string path = dir() + "/empty.h5";
  fs::create_directories(dir());
  {
    io::Hdf5FrameWriter w(*sc.outputs.frames, path, sim);
    w.write(sim);
    w.write(sim);
    EXPECT_EQ(w.frames(), 2);
  }
  H f(open_file(path), H5Fclose);
  ASSERT_GE(f.id, 0);
  EXPECT_EQ(attr_i64(f, "frames", "frame_count"), 2);
  EXPECT_EQ(dims_of(f, "frames/000001/position"), (std::vector<hsize_t>{0, 3}));
  EXPECT_EQ(dims_of(f, "frames/000001/id"), (std::vector<hsize_t>{0}));
  EXPECT_EQ(dims_of(f, "frames/000001/contacts/point"), (std::vector<hsize_t>{0, 3}));
  EXPECT_EQ(dims_of(f, "frames/000001/contacts/id_i"), (std::vector<hsize_t>{0}));
  check_layout(f, "frames/000001/position", 6, 1);
  check_layout(f, "frames/000001/contacts/overlap", 6, 1);
}

TEST_F(OutputTest, FramesAreBitIdenticalAcrossRuns) {
  std::map<std::string, std::vector<unsigned char>> data[2];
  for (int r = 0; r < 2; ++r) {
    scene::SceneConfig sc = frames_scene(4, true);
    sc.simulation.threads = 0;  // OpenMP default: the result must not depend on it
    Simulation sim(sc);
    io::OutputSet out(sc.outputs, dir("run" + std::to_string(r)), sim);
    run(sim, out, 200);
    data[r] = all_datasets(out.files()[0]);
  }
  ASSERT_EQ(data[0].size(), data[1].size());
  // 5 frames x (8 particle datasets + wall_force + 5 contact datasets)
  EXPECT_EQ(data[0].size(), 5u * 14u);
  for (const auto& [name, bytes] : data[0]) {
    const auto it = data[1].find(name);
    ASSERT_NE(it, data[1].end()) << name;
    ASSERT_EQ(bytes.size(), it->second.size()) << name;
    EXPECT_EQ(std::memcmp(bytes.data(), it->second.data(), bytes.size()), 0) << name << " differs";
  }
  // The comparison itself can see a difference: the spheres moved between the first and last frame.
  const auto& a = data[0].at("frames/000000/position");
  const auto& b = data[0].at("frames/000004/position");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_NE(std::memcmp(a.data(), b.data(), a.size()), 0);
}

TEST_F(OutputTest, H5pyReadsTheFrames) {
  scene::SceneConfig sc = frames_scene(4, true);
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir(), sim);
  run(sim, out, 200);
  const std::string path = out.files()[0];
  const std::string script =
      "import sys, h5py\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "print(int(f['frames'].attrs['frame_count']), f['frames/000004/position'].shape,"
      " f['frames/000000/position'].attrs['units'], f.attrs['format'])\n";
  int status = 0;
  const std::string got =
      run_command("/usr/bin/python3 -c \"" + script + "\" '" + path + "'", &status);
  ASSERT_EQ(status, 0) << "python3/h5py failed (scripts/setup.sh installs python3-h5py):\n" << got;
  EXPECT_EQ(got, "5 (4, 3) m soil_dem frames 1\n");
#ifdef SOIL_DEM_SOURCE_DIR
  const std::string summary = run_command(
      std::string("/usr/bin/python3 '") + SOIL_DEM_SOURCE_DIR + "/scripts/read_frames.py' '" + path + "'", &status);
  ASSERT_EQ(status, 0) << summary;
  EXPECT_NE(summary.find("frames:    5"), std::string::npos) << summary;
  EXPECT_NE(summary.find("4 initially"), std::string::npos) << summary;
#endif
}

TEST_F(OutputTest, RunStoppedByAnErrorLeavesReadableFiles) {
  scene::SceneConfig sc = frames_scene(4, true);
  scene::TimeSeriesOutput ts;
  ts.interval = 50 * kDt;
  ts.quantities = {scene::SeriesQuantity::step, scene::SeriesQuantity::kinetic_energy};
  sc.outputs.timeseries = ts;
  Simulation sim(sc);
  auto out = std::make_unique<io::OutputSet>(sc.outputs, dir(), sim);
  out->on_step(sim);
  for (int s = 0; s < 120; ++s) {
    sim.step();
    out->on_step(sim);
  }
  sim.mutable_particles().velocity[2].x() = std::numeric_limits<double>::quiet_NaN();
  bool threw = false;
  try {
    for (int s = 0; s < 10; ++s) {
      sim.step();
      out->on_step(sim);
    }
  } catch (const SimulationError&) {
    threw = true;
  }
  ASSERT_TRUE(threw) << "the NaN guard did not fire";

  const std::string frames = out->files()[1];
  const std::string csv = out->files()[0];
  // What is on disk now, with the writers still open (as after a crash): frames 0, 50, 100.
  const std::string copy = dir() + "/copy.h5";
  fs::copy_file(frames, copy);
  auto check_file = [&](const std::string& p) {
    H f(open_file(p), H5Fclose);
    ASSERT_GE(f.id, 0) << p;
    ASSERT_EQ(attr_i64(f, "frames", "frame_count"), 3) << p;
    for (int k = 0; k < 3; ++k) {
      char g[64];
      std::snprintf(g, sizeof g, "frames/%06d", k);
      EXPECT_EQ(attr_i64(f, g, "step"), 50 * k);
      const auto pos = read_all<double>(f, std::string(g) + "/position", H5T_NATIVE_DOUBLE);
      ASSERT_EQ(pos.size(), 12u) << g;
      for (double x : pos) EXPECT_TRUE(std::isfinite(x)) << g;
      EXPECT_EQ(dims_of(f, std::string(g) + "/contacts/force").size(), 2u) << g;
    }
  };
  check_file(copy);
  {
    const auto lines = read_lines(csv);
    ASSERT_EQ(lines.size(), 1u + 3u);
    EXPECT_EQ(lines.back().substr(0, 4), "100,");
  }
  // And after the stack unwound (the writers close in their destructors, no finish()).
  out.reset();
  check_file(frames);
  int status = 0;
  const std::string got = run_command(
      "/usr/bin/python3 -c \"import sys, h5py; f = h5py.File(sys.argv[1], 'r'); "
      "print(len(f['frames']), f['frames/000002/velocity'].shape)\" '" + copy + "'",
      &status);
  ASSERT_EQ(status, 0) << got;
  EXPECT_EQ(got, "3 (4, 3)\n");
}

// The XDMF sidecar lists every frame with its time, and every dataset it references exists in
// the HDF5 file with the row count it states (so ParaView can open the series).
TEST_F(OutputTest, XdmfSidecarReferencesEveryFrame) {
  scene::SceneConfig sc = frames_scene(4, false);
  Simulation sim(sc);
  io::OutputSet out(sc.outputs, dir("xdmf"), sim);
  run(sim, out, 200);
  const std::string h5 = out.files()[0];
  const std::string xmf = io::xdmf_path_for(h5);
  ASSERT_TRUE(fs::exists(xmf)) << xmf;
  std::ifstream in(xmf);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  H f(open_file(h5), H5Fclose);
  ASSERT_GE(f.id, 0);
  const std::int64_t frames = attr_i64(f, "frames", "frame_count");
  ASSERT_GT(frames, 1);
  std::size_t grids = 0, items = 0;
  for (std::size_t at = text.find("<Grid Name=\"/frames/"); at != std::string::npos;
       at = text.find("<Grid Name=\"/frames/", at + 1))
    ++grids;
  EXPECT_EQ(grids, static_cast<std::size_t>(frames));
  // Every DataItem: Dimensions="N[ 3]">file:/path</DataItem>
  const std::string file_name = fs::path(h5).filename().string();
  for (std::size_t at = text.find("Dimensions=\""); at != std::string::npos; at = text.find("Dimensions=\"", at + 1)) {
    const std::size_t q = text.find('"', at + 12);
    const std::string dims = text.substr(at + 12, q - at - 12);
    const std::size_t open = text.find('>', q) + 1, close = text.find("</DataItem>", open);
    const std::string ref = text.substr(open, close - open);
    ASSERT_EQ(ref.compare(0, file_name.size() + 1, file_name + ":"), 0) << ref;
    const std::string path = ref.substr(file_name.size() + 2);  // without the leading '/'
    const std::vector<hsize_t> d = dims_of(f, path.c_str());
    ASSERT_FALSE(d.empty()) << path;
    EXPECT_EQ(std::to_string(d[0]) + (d.size() > 1 ? " " + std::to_string(d[1]) : ""), dims) << path;
    ++items;
  }
  EXPECT_EQ(items, static_cast<std::size_t>(frames) * 7);  // geometry + 6 attributes per frame
  EXPECT_NE(text.find("<Time Value=\"0\"/>"), std::string::npos);
}

// The sidecar grows by appending in place (an hour-long log made the whole-file rewrite quadratic
// and grew the node's heap): frame by frame it ends as the file written whole with the same
// frames, every frame adds the same bytes whatever came before, and a resume that keeps fewer
// frames starts again from those.
TEST_F(OutputTest, XdmfSidecarGrowsByAppendingAndMatchesTheWholeFile) {
  const auto slurp = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  std::vector<io::XdmfFrame> frames;
  char name[32];
  for (int k = 0; k < 50; ++k) {
    std::snprintf(name, sizeof name, "/frames/%06d", k);
    frames.push_back({name, 10.0 + k, 1000u + static_cast<std::size_t>(k % 2)});  // texts of one length
  }
  fs::create_directories(dir("xdmf_append"));
  fs::create_directories(dir("xdmf_whole"));
  const std::string appended = dir("xdmf_append") + "/a.xmf", whole = dir("xdmf_whole") + "/a.xmf";
  std::vector<std::uintmax_t> sizes;
  {
    io::XdmfSidecar sidecar(appended, "a.h5");
    sizes.push_back(fs::file_size(appended));
    for (const io::XdmfFrame& f : frames) {
      sidecar.append(f);
      sizes.push_back(fs::file_size(appended));
      // complete after every frame: it ends with the closing tags
      const std::string text = slurp(appended);
      ASSERT_EQ(text.substr(text.size() - 8), "</Xdmf>\n") << f.group;
    }
    EXPECT_EQ(sidecar.frames(), 50);
  }
  { io::XdmfSidecar sidecar(whole, "a.h5", frames); }
  EXPECT_EQ(slurp(appended), slurp(whole));
  for (std::size_t k = 2; k < sizes.size(); ++k) EXPECT_EQ(sizes[k] - sizes[k - 1], sizes[1] - sizes[0]) << k;

  // A resume keeps the first 10 frames and appends from there.
  {
    io::XdmfSidecar sidecar(appended, "a.h5", {frames.begin(), frames.begin() + 10});
    for (int k = 10; k < 50; ++k) sidecar.append(frames[k]);
  }
  EXPECT_EQ(slurp(appended), slurp(whole));
  EXPECT_FALSE(fs::exists(appended + ".tmp"));
}
