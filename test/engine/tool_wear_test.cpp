// Surface loading and wear of a tool ("Excavator buckets" n.d., sec. 4.5; docs/references.md):
// per-triangle impulses, stresses, frictional work at the Coulomb limit, time at the limit, Archard
// wear, and their export to HDF5 (/tools/<name>/surface) and PLY.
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
#include "soil_dem/io/ply_writer.h"
#include "soil_dem/io/surface_writer.h"
#include "soil_dem/tool/tool_body.h"

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using scene::SceneConfig;

constexpr double kMu = 0.1, kGt = 5.0, kGz = 9.81, kR = 0.005, kRs = 0.01;

SceneConfig sliding_scene() {
  SceneConfig s;
  s.source = "tool_wear_test";
  s.materials.push_back({"sand", 2600.0, 1e7, 0.3});
  s.materials.push_back({"steel", 7800.0, 2e11, 0.3});
  for (const char* other : {"sand", "steel"}) {
    scene::InteractionConfig ic;
    ic.material_a = "sand";
    ic.material_b = other;
    ic.normal = scene::NormalLaw::hertz;
    ic.friction = kMu;
    ic.restitution = 0.5;
    s.interactions.push_back(ic);
  }
  s.domain.min = {-1, -1, -1};
  s.domain.max = {1, 1, 1};
  // Tangential gravity with tan = 0.51 > 3.5 mu: a sphere cannot roll without slip, it slides.
  s.simulation.gravity = {kGt, 0, -kGz};
  s.simulation.time_step.fraction_of_critical = 0.1;
  s.simulation.duration = 1;
  scene::ExplicitParticles ex;
  ex.material = "sand";
  scene::ExplicitSphere sp;
  // On triangle 0 (y < x) of the plate, near the Hertz equilibrium overlap (~5.5 um), moving +x.
  sp.position = {0.02, -0.06, kRs + kR - 5.5e-6};
  sp.radius = kR;
  sp.velocity = {0.02, 0, 0};
  ex.spheres.push_back(sp);
  s.particles.push_back(ex);
  return s;
}

// Two coplanar triangles forming the square [-L, L]^2 at z = 0, shared edge along x = y.
tool::TriangleMesh plate(double L) {
  tool::TriangleMesh m;
  m.vertices = {Vec3(-L, -L, 0), Vec3(L, -L, 0), Vec3(L, L, 0), Vec3(-L, L, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

ToolDriver still() {
  return [](double) { return ToolState{}; };
}

RunOptions one_thread() {
  RunOptions o;
  o.threads = 1;
  return o;
}

struct SlideRun {
  double contact_time = 0;  // s, steps with a contact
  double slip = 0;          // m, slip distance of the contact point
  int not_sliding = 0;      // contact steps not at the Coulomb limit
  double mass = 0;
};

SlideRun slide(Simulation& sim, double duration) {
  SlideRun r;
  r.mass = sim.particles().mass[0];
  const double x0 = sim.particles().position[0].x();
  double spin_angle = 0;  // integral of omega_y
  while (sim.time() < duration) {
    sim.step();
    const auto& tool = sim.tools()[0];
    spin_angle += sim.particles().angular_velocity[0].y() * sim.dt();
    if (tool.contacts.empty()) continue;
    r.contact_time += sim.dt();
    if (!tool.contacts[0].sliding) ++r.not_sliding;
  }
  // Contact point velocity along x: v_x - arm omega_y, arm ~ r (overlap ~ 1e-3 r).
  r.slip = (sim.particles().position[0].x() - x0) - kR * spin_angle;
  return r;
}

TEST(ToolWear, SlidingSphereLoadsTheTriangleItCrosses) {
  Simulation sim(sliding_scene(), one_thread());
  ToolBody body("plate", plate(0.1), kRs, 1);
  body.wear = {3e-4, 1.5e9};
  sim.add_tool(std::move(body), still());
  const double duration = 0.03;
  const SlideRun r = slide(sim, duration);
  const ToolBody& tool = sim.tools()[0];
  const SurfaceLoad& L = tool.surface_load;
  ASSERT_EQ(L.friction_work.size(), 2u);
  EXPECT_NEAR(r.contact_time, sim.time(), 1e-9);  // never lost contact
  EXPECT_EQ(r.not_sliding, 0);
  EXPECT_NEAR(L.elapsed, sim.time(), 1e-12);
  // Time at the Coulomb limit: the contact time (the spring reaches the limit in the first step).
  EXPECT_LE(L.time_at_limit[0], r.contact_time + 1e-12);
  EXPECT_NEAR(L.time_at_limit[0], r.contact_time, 1e-9 * r.contact_time);
  // Frictional work: mu f_n x slip distance, f_n = m g_z.
  // Slip distance against the analytic one: slip acceleration g_t - 3.5 mu g_z for a sphere.
  const double t = sim.time();
  const double analytic_slip = 0.02 * t + 0.5 * (kGt - 3.5 * kMu * kGz) * t * t;
  EXPECT_NEAR(r.slip, analytic_slip, 0.01 * analytic_slip);
  const double expected_work = kMu * r.mass * kGz * r.slip;
  EXPECT_NEAR(L.friction_work[0], expected_work, 0.01 * expected_work);
  // Archard: k W / H exactly.
  const auto wear = L.wear_volume(tool.wear);
  EXPECT_EQ(wear[0], 3e-4 * L.friction_work[0] / 1.5e9);
  // Stresses: impulse / (area x elapsed); weight and friction over the triangle's area.
  const auto sn = L.normal_stress(tool.mesh()), st = L.tangential_stress(tool.mesh());
  const double area = tool.mesh().area(0);
  EXPECT_NEAR(sn[0], r.mass * kGz / area, 0.01 * r.mass * kGz / area);
  EXPECT_NEAR(st[0], kMu * r.mass * kGz / area, 0.02 * kMu * r.mass * kGz / area);
  // Nothing on the triangle the sphere never touched.
  EXPECT_EQ(L.normal_impulse[1], 0.0);
  EXPECT_EQ(L.tangential_impulse[1], 0.0);
  EXPECT_EQ(L.friction_work[1], 0.0);
  EXPECT_EQ(L.time_at_limit[1], 0.0);
  EXPECT_EQ(wear[1], 0.0);
  EXPECT_EQ(sn[1], 0.0);
}

// The sphere slides in +x across the shared (diagonal) edge of the plate's two triangles, from
// triangle 1 (y > x) onto triangle 0: one contact per step throughout, so the frictional work
// grows smoothly across the edge (no step books it twice or not at all), its total is still
// mu f_n x slip, and each triangle gets the part slid over it.
TEST(ToolWear, FrictionalWorkIsContinuousAcrossTheSharedEdge) {
  SceneConfig sc = sliding_scene();
  auto& ex = std::get<scene::ExplicitParticles>(sc.particles[0]);
  ex.spheres[0].position.x = -0.0007;  // the slip in 0.03 s is ~1.3 mm: crosses x = y = 0 midway
  ex.spheres[0].position.y = 0.0;
  Simulation sim(sc, one_thread());
  sim.add_tool(ToolBody("plate", plate(0.1), kRs, 1), still());
  const double mass = sim.particles().mass[0];
  const double x0 = sim.particles().position[0].x();
  double spin_angle = 0, prev_total = 0, prev_increment = -1, worst = 0;
  long steps = 0, on_first = 0;
  bool crossed = false;
  while (sim.time() < 0.03) {
    sim.step();
    ++steps;
    spin_angle += sim.particles().angular_velocity[0].y() * sim.dt();
    const ToolBody& tool = sim.tools()[0];
    ASSERT_EQ(tool.contacts.size(), 1u) << "step " << steps;
    ASSERT_TRUE(tool.contacts[0].sliding) << "step " << steps;
    if (sim.particles().position[0].x() < sim.particles().position[0].y()) ++on_first;
    else crossed = true;
    const auto& W = tool.surface_load.friction_work;
    const double total = W[0] + W[1];
    const double increment = total - prev_total;
    // The slip speed grows steadily (1.6 m/s^2 from 0.02 m/s): consecutive increments agree to
    // far better than 1 %; a double count or a lost step would double or zero one.
    if (prev_increment > 0 && steps > 5) worst = std::max(worst, std::abs(increment / prev_increment - 1));
    prev_increment = increment;
    prev_total = total;
  }
  ASSERT_TRUE(crossed);
  ASSERT_GT(on_first, 10);
  EXPECT_LT(worst, 0.01);
  const ToolBody& tool = sim.tools()[0];
  const SurfaceLoad& L = tool.surface_load;
  EXPECT_GT(L.friction_work[0], 0.2 * (L.friction_work[0] + L.friction_work[1]));
  EXPECT_GT(L.friction_work[1], 0.2 * (L.friction_work[0] + L.friction_work[1]));
  const double slip = (sim.particles().position[0].x() - x0) - kR * spin_angle;
  const double expected = kMu * mass * kGz * slip;
  EXPECT_NEAR(L.friction_work[0] + L.friction_work[1], expected, 0.01 * expected);
  EXPECT_NEAR(L.time_at_limit[0] + L.time_at_limit[1], sim.time(), 1e-9);
}

class ToolWearExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("soil_dem_wear_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

void check_ply(const std::string& path) {
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << path;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "ply");
  long vertices = -1, faces = -1;
  std::vector<std::string> face_props;
  bool in_face = false;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string w, a, b;
    ls >> w >> a >> b;
    if (w == "element") {
      in_face = a == "face";
      (a == "vertex" ? vertices : faces) = std::stol(b);
    } else if (w == "property" && in_face && a == "float") {
      face_props.push_back(b);
    }
  }
  EXPECT_EQ(vertices, 4);
  EXPECT_EQ(faces, 2);
  EXPECT_EQ(face_props, (std::vector<std::string>{"normal_stress_Pa", "tangential_stress_Pa", "friction_work_J",
                                                  "time_at_limit_s", "wear_volume_m3"}));
  long v_rows = 0, f_rows = 0;
  for (long k = 0; k < vertices && std::getline(in, line); ++k) {
    std::istringstream ls(line);
    double x, y, z;
    if (ls >> x >> y >> z) ++v_rows;
  }
  for (long k = 0; k < faces && std::getline(in, line); ++k) {
    std::istringstream ls(line);
    int n;
    long i0, i1, i2;
    double f[5];
    if (ls >> n >> i0 >> i1 >> i2 >> f[0] >> f[1] >> f[2] >> f[3] >> f[4] && n == 3) ++f_rows;
  }
  EXPECT_EQ(v_rows, 4);
  EXPECT_EQ(f_rows, 2);
}

std::vector<hsize_t> dims_of(hid_t file, const std::string& name) {
  std::vector<hsize_t> out;
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) return out;
  const hid_t sp = H5Dget_space(d);
  out.resize(H5Sget_simple_extent_ndims(sp));
  H5Sget_simple_extent_dims(sp, out.data(), nullptr);
  H5Sclose(sp);
  H5Dclose(d);
  return out;
}

void check_hdf5(const std::string& path, const std::string& tool) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << path;
  const std::string g = "/tools/" + tool + "/surface/";
  EXPECT_EQ(dims_of(f, g + "vertices"), (std::vector<hsize_t>{4, 3}));
  EXPECT_EQ(dims_of(f, g + "triangles"), (std::vector<hsize_t>{2, 3}));
  for (const char* n : {"normal_stress_Pa", "tangential_stress_Pa", "friction_work_J", "time_at_limit_s",
                        "wear_volume_m3"}) {
    EXPECT_EQ(dims_of(f, g + n), (std::vector<hsize_t>{2})) << n;
    const hid_t d = H5Dopen2(f, (g + n).c_str(), H5P_DEFAULT);
    EXPECT_GT(H5Aexists(d, "units"), 0) << n;
    H5Dclose(d);
  }
  const hid_t d = H5Dopen2(f, (g + "triangles").c_str(), H5P_DEFAULT);
  const hid_t t = H5Dget_type(d);
  EXPECT_GT(H5Tequal(t, H5T_STD_U32LE), 0);
  H5Tclose(t);
  H5Dclose(d);
  H5Fclose(f);
}

TEST_F(ToolWearExport, WritersAndOutputSet) {
  SceneConfig sc = sliding_scene();
  scene::FrameOutput fr;
  fr.file = "frames.h5";
  fr.interval = 0.001;
  sc.outputs.frames = fr;
  Simulation sim(sc, one_thread());
  sim.add_tool(ToolBody("plate", plate(0.1), kRs, 1), still());
  {
    io::OutputSet out(sc.outputs, dir_.string(), sim);
    out.on_step(sim);
    while (sim.time() < 0.003) {
      sim.step();
      out.on_step(sim);
    }
    out.finish(sim);
    const auto files = out.files();
    ASSERT_EQ(files.size(), 2u);
    EXPECT_EQ(fs::path(files[1]).filename().string(), "plate_surface.ply");
  }
  EXPECT_GT(sim.tools()[0].surface_load.friction_work[0], 0);
  check_hdf5((dir_ / "frames.h5").string(), "plate");
  check_ply((dir_ / "plate_surface.ply").string());
  // The stand-alone writers: a fresh HDF5 file, and a rewrite of an existing group.
  const std::string h5 = (dir_ / "surface.h5").string();
  io::write_tool_surface_hdf5(h5, sim.tools()[0]);
  io::write_tool_surface_hdf5(h5, sim.tools()[0]);
  check_hdf5(h5, "plate");
  const std::string ply = (dir_ / "p.ply").string();
  io::write_tool_surface_ply(ply, sim.tools()[0]);
  check_ply(ply);
  EXPECT_THROW(io::write_tool_surface_ply((dir_ / "no/such/dir/p.ply").string(), sim.tools()[0]), Error);
}

}  // namespace
}  // namespace soil_dem
