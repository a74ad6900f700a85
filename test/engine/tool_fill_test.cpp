// Fill of the bucket cavity (tool/fill.h) and the weight a still bucket carries.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "soil_dem/core/rng.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/clump_template.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/tool/fill.h"
#include "soil_dem/tool/mesh.h"
#include "soil_dem/tool/tool_setup.h"

namespace soil_dem {
namespace {

const std::string kStl = std::string(SOIL_DEM_SOURCE_DIR) + "/urdf/meshes/bucket_plain.stl";
const std::string kTeethStl = std::string(SOIL_DEM_SOURCE_DIR) + "/urdf/meshes/bucket_teeth.stl";

// Strike coordinates of scripts/generate_bucket.py (s along the strike line from the lip, n the
// depth below it, y across) -> bucket frame, as sn_to_bucket() there.
Vec3 sn_to_bucket(double s, double n, double y) {
  const double a = tool::kBucketPivotAngle;
  const double px = tool::kBucketTipRadius * std::cos(a), pn = tool::kBucketTipRadius * std::sin(a);
  const double dx = s - px, dn = n - pn;
  // ex = (-cos a, -sin a), ez = (-sin a, cos a) in (s, n).
  return Vec3(-dx * std::cos(a) - dn * std::sin(a), y, -dx * std::sin(a) + dn * std::cos(a));
}

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(-1.1, Vec3::UnitY()) * Eigen::AngleAxisd(0.3, Vec3::UnitZ())).toRotationMatrix();
  T.translation() = Vec3(6.2, 0.4, -0.3);
  return T;
}

TEST(ToolFill, StrikePlaneClosesTheBucketRim) {
  for (const std::string& file : {kStl, kTeethStl}) {
    const tool::TriangleMesh mesh = tool::load_mesh_file(file);
    const tool::CavityTest cavity(mesh, tool::bucket_strike_point(), tool::bucket_strike_normal());
    EXPECT_EQ(cavity.cap_triangles(), 92u) << file;  // the 92 open edges of docs/bucket.md
    // The generator's back edge lies in the plane.
    EXPECT_NEAR(tool::bucket_strike_normal().dot(Vec3(0.2284, 0, -0.2703) - tool::bucket_strike_point()), 0, 1e-4);
    EXPECT_NEAR(cavity.winding_number(sn_to_bucket(0.8, 0.4, 0.0)), 1.0, 1e-9) << file;
    EXPECT_NEAR(cavity.winding_number(sn_to_bucket(0.8, -0.4, 0.0)), 0.0, 1e-9) << file;
  }
}

// The fast inside test (ray parity) agrees with the generalized winding number everywhere.
TEST(ToolFill, RayParityMatchesWindingNumber) {
  for (const std::string& file : {kStl, kTeethStl}) {
    const tool::TriangleMesh mesh = tool::load_mesh_file(file);
    const tool::CavityTest cavity(mesh, tool::bucket_strike_point(), tool::bucket_strike_normal());
    const Vec3 lo = mesh.bbox_min() - Vec3::Constant(0.05), hi = mesh.bbox_max() + Vec3::Constant(0.05);
    std::uint64_t state = 12345;
    auto uniform = [&] {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>(state >> 11) / 9007199254740992.0;
    };
    int inside = 0;
    for (int k = 0; k < 3000; ++k) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = lo[a] + (hi[a] - lo[a]) * uniform();
      if (k % 3 == 0) p.y() = std::round(p.y() * 20) / 20;  // on the mesh's vertex lines
      const bool by_winding = tool::bucket_strike_normal().dot(p - tool::bucket_strike_point()) < 0 &&
                              std::abs(cavity.winding_number(p)) > 0.5;
      EXPECT_EQ(cavity.inside(p), by_winding) << file << " p " << p.transpose();
      inside += by_winding ? 1 : 0;
    }
    EXPECT_GT(inside, 500) << file;
  }
}

TEST(ToolFill, ExplicitParticlesCountedExactly) {
  const tool::TriangleMesh mesh = tool::load_mesh_file(kStl);
  const Eigen::Isometry3d T = some_pose();
  ParticleState s;
  long id = 0;
  long count = 0;
  double mass = 0, volume = 0;
  auto add = [&](double sc, double n, double y, bool inside, std::uint8_t flag = 0) {
    const double r = 0.01 + 0.002 * (id % 5);
    const double rho = 2000 + 100 * (id % 3);
    s.add(T * sn_to_bucket(sc, n, y), r, rho, 0, id++, Vec3::Zero(), Vec3::Zero(), flag);
    if (inside && flag == 0) {
      ++count;
      mass += s.mass.back();
      volume += 4.0 / 3.0 * M_PI * r * r * r;
    }
  };
  // Inside: a grid in the cavity, including centres on vertex lines of the mesh (y = 0, +-0.25).
  for (double sc : {0.6, 0.8, 1.0, 1.2})
    for (double n : {0.05, 0.2, 0.4, 0.6})
      for (double y : {-0.45, -0.25, 0.0, 0.25, 0.45}) add(sc, n, y, true);
  for (double y : {-0.45, -0.25, 0.0, 0.25, 0.45}) add(0.8, 0.75, y, true);  // just above the bottom
  add(0.3, 0.1, 0.0, true);    // near the lip, above the bottom plate
  add(1.28, 0.05, 0.1, true);  // near the back edge
  // Outside: above the strike plane, beyond the side plates, under the bottom plate, behind the
  // back wall, past the top plate, far away.
  for (double y : {-0.3, 0.3}) add(0.8, -0.05, y, false);
  add(0.8, -0.6, 0.0, false);
  add(0.8, 0.4, 0.55, false);
  add(0.8, 0.4, -0.6, false);
  add(0.2, 0.5, 0.0, false);
  add(1.4, 0.3, 0.0, false);
  add(0.8, 0.9, 0.0, false);
  add(1.2, 0.75, 0.0, false);  // cut off by the rounded corner (radius 0.30 m) at the back wall
  add(-0.5, 0.2, 0.0, false);
  add(0.9, 0.3, 0.0, true, kFixed);  // fixed particles are not soil in the bucket
  const tool::FillResult f =
      tool::fill_inside(mesh, tool::bucket_strike_point(), tool::bucket_strike_normal(), T, s);
  EXPECT_EQ(f.count, count);
  EXPECT_EQ(count, 4 * 4 * 5 + 5 + 2);
  EXPECT_NEAR(f.mass, mass, 1e-12 * mass);
  EXPECT_NEAR(f.solid_volume, volume, 1e-12 * volume);
}

// An open box [0, lx] x [0, ly] x [0, lz], mouth up (strike plane z = lz), wound outward.
tool::TriangleMesh open_box(double lx, double ly, double lz) {
  tool::TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0),  Vec3(lx, 0, 0),  Vec3(lx, ly, 0),  Vec3(0, ly, 0),
                Vec3(0, 0, lz), Vec3(lx, 0, lz), Vec3(lx, ly, lz), Vec3(0, ly, lz)};
  m.triangles = {{0, 2, 1}, {0, 3, 2}, {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                 {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  return m;
}

// Hip roof of the SAE J296 1:1 heap on an l x w opening (l >= w).
double hip_roof(double l, double w) { return w * w * l / 4 - w * w * w / 12; }

TEST(ToolFill, CapacitiesFromTheGeometry) {
  const tool::CavityTest box(open_box(0.6, 0.4, 0.32), Vec3(0, 0, 0.32), Vec3::UnitZ());
  EXPECT_NEAR(box.struck_capacity(), 0.6 * 0.4 * 0.32, 1e-12);
  EXPECT_NEAR(box.heap_capacity(), hip_roof(0.6, 0.4), 2e-3 * hip_roof(0.6, 0.4));
  // The buckets: docs/bucket.md (scripts/generate_bucket.py): struck 0.7709 m3, heap on the
  // 1.30 m x 1.00 m mouth 0.2417 m3; the teeth do not count.
  double struck_plain = 0;
  for (const std::string& file : {kStl, kTeethStl}) {
    const tool::CavityTest c(tool::load_mesh_file(file), tool::bucket_strike_point(), tool::bucket_strike_normal());
    EXPECT_NEAR(c.struck_capacity(), 0.7709, 5e-5) << file;
    EXPECT_NEAR(c.heap_capacity(), hip_roof(1.30, 1.00), 2e-3 * hip_roof(1.30, 1.00)) << file;
    EXPECT_NEAR(c.heaped_capacity(), 1.0125, 2e-3) << file;
    if (file == kStl) struck_plain = c.struck_capacity();
    else EXPECT_NEAR(c.struck_capacity(), struck_plain, 1e-9);
  }
  // Heap envelope: over the middle of the box mouth up to w/2 = 0.2 m, over a point 0.05 m from
  // the rim up to 0.05 m.
  EXPECT_TRUE(box.in_heap(Vec3(0.3, 0.2, 0.32 + 0.19)));
  EXPECT_FALSE(box.in_heap(Vec3(0.3, 0.2, 0.32 + 0.21)));
  EXPECT_TRUE(box.in_heap(Vec3(0.3, 0.05, 0.32 + 0.045)));
  EXPECT_FALSE(box.in_heap(Vec3(0.3, 0.05, 0.32 + 0.055)));
  EXPECT_FALSE(box.in_heap(Vec3(0.3, 0.2, 0.31)));  // below the plane: the cavity, not the heap
  EXPECT_FALSE(box.in_heap(Vec3(0.7, 0.2, 0.33)));  // beside the mouth
}

// A simple cubic lattice (spacing a = 2r, porosity 1 - pi/6) of `layers` layers standing on the
// floor of the box and touching its walls: its bulk volume is lx ly layers a, up to the free
// surface, where the closing (a rolling ball of radius r) leaves out the dimples between the top
// grains: at most (1 - (sqrt 2 - 1)) r deep, over the hollows of the square lattice.
ParticleState lattice(double lx, double ly, int layers, double r, double density) {
  ParticleState s;
  const double a = 2 * r;
  long id = 0;
  for (int k = 0; k < layers; ++k)
    for (double y = r; y < ly; y += a)
      for (double x = r; x < lx; x += a)
        s.add(Vec3(x, y, r + k * a), r, density, 0, id++, Vec3::Zero(), Vec3::Zero(), 0);
  return s;
}

TEST(ToolFill, BulkVolumeOfALatticePacking) {
  const double lx = 0.6, ly = 0.4, lz = 0.32, r = 0.02, a = 2 * r;
  const double voxel = a / 8;
  const tool::TriangleMesh mesh = open_box(lx, ly, lz);
  const tool::CavityTest box(mesh, Vec3(0, 0, lz), Vec3::UnitZ(), 1e-6, voxel);
  ASSERT_DOUBLE_EQ(box.voxel_size(), voxel);
  const double dimple = (2 - std::sqrt(2.0)) * r * lx * ly;
  for (int layers : {3, 5, 8}) {
    const ParticleState s = lattice(lx, ly, layers, r, 2650);
    const tool::FillResult f = tool::fill_inside(box, Eigen::Isometry3d::Identity(), s);
    const double nominal = lx * ly * layers * a;
    EXPECT_EQ(f.count, static_cast<long>(s.size())) << layers;
    EXPECT_NEAR(f.solid_volume / nominal, M_PI / 6, 1e-12) << layers;
    // Voxel tolerance: half a voxel over the free surface.
    EXPECT_LE(f.bulk_volume, nominal + 0.5 * voxel * lx * ly) << layers;
    EXPECT_GE(f.bulk_volume, nominal - dimple - 0.5 * voxel * lx * ly) << layers;
    // The measured figure, for docs/bucket.md (--gtest_output=xml).
    RecordProperty("bulk_over_nominal_" + std::to_string(layers), std::to_string(f.bulk_volume / nominal));
    EXPECT_NEAR(f.ratio_struck, f.bulk_volume / (lx * ly * lz), 1e-12);
    EXPECT_NEAR(f.ratio_heaped, f.bulk_volume / box.heaped_capacity(), 1e-12);
  }
  // The same packing placed anywhere with the box gives the same figures (to the voxels: the
  // grid moves with the box).
  const ParticleState s5 = lattice(lx, ly, 5, r, 2650);
  const tool::FillResult f5 = tool::fill_inside(box, Eigen::Isometry3d::Identity(), s5);
  Eigen::Isometry3d T = some_pose();
  ParticleState moved;
  for (std::size_t i = 0; i < s5.size(); ++i)
    moved.add(T * s5.position[i], r, 2650, 0, static_cast<long>(i), Vec3::Zero(), Vec3::Zero(), 0);
  const tool::FillResult g = tool::fill_inside(box, T, moved);
  EXPECT_EQ(g.count, f5.count);
  EXPECT_NEAR(g.bulk_volume, f5.bulk_volume, 1e-3 * f5.bulk_volume);
  // A heap: the lattice continued above the full box where the centres lie in the J296
  // envelope. Its cells count, up to where the slopes clip them.
  ParticleState heaped = lattice(lx, ly, 8, r, 2650);
  const tool::FillResult full = tool::fill_inside(box, Eigen::Isometry3d::Identity(), heaped);
  long extra = 0;
  for (int k = 8; k < 14; ++k)
    for (double y = r; y < ly; y += a)
      for (double x = r; x < lx; x += a) {
        const Vec3 p(x, y, r + k * a);
        if (!box.in_heap(p)) continue;
        heaped.add(p, r, 2650, 0, 100000 + extra++, Vec3::Zero(), Vec3::Zero(), 0);
      }
  ASSERT_GT(extra, 50);
  const tool::FillResult h = tool::fill_inside(box, Eigen::Isometry3d::Identity(), heaped);
  EXPECT_EQ(h.count, full.count);  // heap grains are not in the struck cavity
  const double added = h.bulk_volume - full.bulk_volume;
  RecordProperty("heap_added_over_cells", std::to_string(added / (extra * a * a * a)));
  EXPECT_GT(added, 0.5 * extra * a * a * a);
  EXPECT_LT(added, 1.0 * extra * a * a * a + dimple);
  EXPECT_GT(h.ratio_struck, 1.0);
  EXPECT_LT(h.ratio_heaped, 1.0);
  // Nothing in the box: nothing measured.
  const tool::FillResult none = tool::fill_inside(box, Eigen::Isometry3d::Identity(), ParticleState{});
  EXPECT_EQ(none.bulk_volume, 0.0);
  EXPECT_EQ(none.ratio_heaped, 0.0);
}

// The distance transform on the marked voxels' bounding box gives the closing's definition,
// voxel for voxel: random loose heaps (grains inside, above and beside the box), several closing
// radii, a voxel grid that does not divide the grains.
TEST(ToolFill, BulkVolumeIsTheClosingByDefinition) {
  const double lx = 0.3, ly = 0.2, lz = 0.16;
  const tool::CavityTest box(open_box(lx, ly, lz), Vec3(0, 0, lz), Vec3::UnitZ(), 1e-6, 0.0047);
  Rng rng(20261217);
  for (int round = 0; round < 4; ++round) {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    const int n = 20 + 60 * round;
    for (int k = 0; k < n; ++k) {
      centres.emplace_back(rng.uniform(-0.02, lx + 0.02), rng.uniform(-0.02, ly + 0.02),
                           rng.uniform(0.0, lz * (0.3 + 0.3 * round)));
      radii.push_back(rng.uniform(0.006, 0.015));
    }
    for (double closing : {0.003, 0.0094, 0.012}) {
      const double fast = box.bulk_volume(centres, radii, closing);
      EXPECT_GT(fast, 0.0);
      EXPECT_EQ(fast, box.bulk_volume_by_definition(centres, radii, closing))
          << "round " << round << ", closing radius " << closing;
    }
  }
}

// A small (0.1 scale) plain bucket, mouth up, held still, filled with settled spheres: the soil
// pushes it down with the weight of the fill.
TEST(ToolFill, StillBucketCarriesTheFillWeight) {
  const double scale = 0.1, r = 0.005, sphero = 0.001;
  tool::TriangleMesh mesh = tool::load_mesh_file(kStl);
  mesh.scale(Vec3::Constant(scale));
  const Vec3 plane_point = scale * tool::bucket_strike_point();
  const Vec3 plane_normal = tool::bucket_strike_normal();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond::FromTwoVectors(plane_normal, Vec3::UnitZ()).toRotationMatrix();
  const tool::CavityTest cavity(mesh, plane_point, plane_normal);

  scene::SceneConfig sc;
  sc.source = "tool_fill_test";
  sc.materials.push_back({"gravel", 2600.0, 1e7, 0.3});
  sc.materials.push_back({"steel", 7800.0, 2e11, 0.3});
  for (const char* other : {"gravel", "steel"}) {
    scene::InteractionConfig ic;
    ic.material_a = "gravel";
    ic.material_b = other;
    ic.normal = scene::NormalLaw::linear;
    ic.normal_stiffness = 2e4;
    ic.tangential_stiffness = 0.6e4;
    ic.friction = 0.4;
    ic.restitution = 0.2;
    sc.interactions.push_back(ic);
  }
  sc.domain.min = {-1, -1, -1};
  sc.domain.max = {1, 1, 1};
  sc.simulation.gravity = {0, 0, -9.81};
  sc.simulation.time_step.fraction_of_critical = 0.2;
  sc.simulation.global_damping = 0.3;
  sc.simulation.duration = 1;
  // Spheres on a grid inside the cavity, clear of the dilated mesh, in its deeper part.
  ToolBody probe("probe", mesh, sphero, 1);
  std::vector<ToolBody::Candidate> hits;
  scene::ExplicitParticles ex;
  ex.material = "gravel";
  const Vec3 lo = mesh.bbox_min(), hi = mesh.bbox_max();
  const double h = 2 * r + 0.001;
  for (double x = lo.x(); x <= hi.x(); x += h)
    for (double y = lo.y(); y <= hi.y(); y += h)
      for (double z = lo.z(); z <= hi.z(); z += h) {
        const Vec3 p(x, y, z);
        if (!cavity.inside(p)) continue;
        if (plane_normal.dot(p - plane_point) > -0.03) continue;  // keep 3 cm below the rim
        probe.sphere_contacts(p, r + 0.001, hits);
        if (!hits.empty()) continue;
        const Vec3 w = T * p;
        scene::ExplicitSphere sp;
        sp.position = {w.x(), w.y(), w.z()};
        sp.radius = r;
        ex.spheres.push_back(sp);
      }
  ASSERT_GT(ex.spheres.size(), 100u);
  sc.particles.push_back(ex);
  RunOptions opt;
  opt.threads = 1;
  Simulation sim(sc, opt);
  sim.add_tool(ToolBody("bucket", mesh, sphero, 1),
               [T](double) {
                 ToolState st;
                 st.T_world_body = T;
                 return st;
               },
               cavity);
  const long n = static_cast<long>(sim.particles().size());
  EXPECT_EQ(sim.tool_fill(0).count, n);
  double ke = 1;
  while (sim.time() < 1.5) {
    sim.run_until(sim.time() + 0.05);
    ke = sim.energies().kinetic();
    if (sim.time() > 0.3 && ke < 1e-7 * n) break;
  }
  EXPECT_LT(ke, 1e-6 * n);
  const tool::FillResult f = sim.tool_fill(0);
  EXPECT_EQ(f.count, n);
  EXPECT_EQ(sim.removed_particles(), 0);
  const double weight = f.mass * 9.81;
  const Vec3 F = sim.tools()[0].force_world;
  EXPECT_NEAR(-F.z(), weight, 0.02 * weight) << "F = " << F.transpose() << ", fill " << f.count;
  EXPECT_LT(std::hypot(F.x(), F.y()), 0.02 * weight);
}

// A clump is one grain of the fill: counted once, inside when its centre of mass is, with its
// mass and its union volume (its members, which carry the body's mass for the contacts, do not
// count on their own).
TEST(ToolFill, ClumpsCountAsWholeGrains) {
  const double lx = 0.6, ly = 0.4, lz = 0.32, scale = 0.06, density = 2650;
  Simulation sim(scene::parse_scene_text(
      "materials: [{name: gravel, density: 2650, youngs_modulus: 1e8, poisson_ratio: 0.25},\n"
      "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
      "interactions:\n"
      "  - {materials: [gravel, gravel], normal: linear, normal_stiffness: 1e5, restitution: 0.5, friction: 0.5}\n"
      "  - {materials: [gravel, steel], normal: linear, normal_stiffness: 1e5, restitution: 0.5, friction: 0.5}\n"
      "domain: {min: [-1, -1, -1], max: [2, 2, 2]}\n"
      "particles: [{clumps: {material: gravel, template: equant, scale: 0.06,"
      " region: {min: [0.03, 0.03, 0.03], max: [0.57, 0.37, 0.29]}, count: 40}}]\n"
      "simulation: {duration: 1, threads: 1, gravity: [0, 0, 0], time_step: {fraction_of_critical: 0.2}}\n",
      "clump_fill.yaml"));
  const tool::TriangleMesh mesh = open_box(lx, ly, lz);
  const tool::CavityTest box(mesh, Vec3(0, 0, lz), Vec3::UnitZ());
  sim.add_tool(ToolBody("box", mesh, 0.001, 1), [](double) { return ToolState{}; }, box);
  std::vector<ClumpSphere> tmpl = builtin_clump_template("equant").spheres;
  for (auto& sp : tmpl) {
    sp.centre *= scale;
    sp.radius *= scale;
  }
  const UnionMassProperties mp = union_mass_properties(tmpl);
  const ClumpState& c = sim.clumps();
  ASSERT_EQ(c.size(), 40u);
  ASSERT_EQ(sim.particles().size(), 40u * tmpl.size());
  const tool::FillResult all = sim.tool_fill(0);
  EXPECT_EQ(all.count, 40);
  EXPECT_NEAR(all.mass, 40 * density * mp.volume, 1e-12 * all.mass);
  EXPECT_NEAR(all.solid_volume, 40 * mp.volume, 1e-12 * all.solid_volume);
  double sphere_sum = 0;
  for (const auto& sp : tmpl) sphere_sum += 4.0 / 3.0 * M_PI * std::pow(sp.radius, 3);
  EXPECT_LT(all.solid_volume, 40 * sphere_sum) << "the union, not the sum of the overlapping members";
  EXPECT_GT(all.bulk_volume, all.solid_volume);
  // The box shifted by half its length: the clumps whose centre of mass stays inside (the same
  // function the simulation calls, with the volumes it derives from mass and density).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Vec3(0.5 * lx, 0, 0);
  long expected = 0;
  for (std::size_t b = 0; b < c.size(); ++b) expected += box.inside(pose.inverse() * c.position[b]) ? 1 : 0;
  ASSERT_GT(expected, 5);
  ASSERT_LT(expected, 35);
  const std::vector<double> volume(c.size(), mp.volume);
  const tool::FillResult half = tool::fill_inside(box, pose, sim.particles(), tool::ClumpGrains{&c, &volume});
  EXPECT_EQ(half.count, expected);
  EXPECT_NEAR(half.mass, expected * density * mp.volume, 1e-12 * all.mass);
}

}  // namespace
}  // namespace soil_dem
