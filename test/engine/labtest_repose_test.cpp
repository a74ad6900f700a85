// The angle of repose (labtest/repose.h): the surface fit recovers a synthetic cone's slope
// exactly, the scene section's messages name the key and the range, a tube too narrow is refused
// by name, and small lifted-tube heaps show the trends of Zhou et al. (Physica A 269 (1999)
// 536-553; Powder Technol. 125 (2002) 45-54): the angle grows with the sliding friction and with
// the rolling friction, and frictionless spheres barely form a heap.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "soil_dem/labtest/repose.h"
#include "soil_dem/labtest/repose_profile.h"
#include "soil_dem/labtest/repose_results.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = 180.0 / M_PI;

// 1000 spheres of 8-12 mm rained into a tube 0.1 m across (10 mean diameters) on a rough floor
// (friction 0.6, rolling friction 0.3), a column about 0.13 m high, lifted at 2 cm/s (inertial
// number about 0.025: at 5 cm/s, 0.06, the heaps came out 4 to 6 degrees flatter). Soft
// contacts (overlap under the column's weight below 1 % of a diameter) for a long time step.
std::string repose_scene(double mu, double mu_r, const std::string& extra = "", const std::string& floor_geometry =
                                                                                  "plane: {point: [0, 0, 0], normal: [0, 0, 1]}") {
  char pair[256];
  std::snprintf(pair, sizeof pair,
                "  - {materials: [grain, grain], normal: linear, normal_stiffness: 3.0e3, restitution: 0.3,"
                " friction: %g, rolling_friction: %g}\n",
                mu, mu_r);
  return std::string("name: repose\n"
                     "materials:\n"
                     "  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
                     "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
                     "  - {name: base, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
                     "interactions:\n") +
         pair +
         "  - {materials: [grain, steel], normal: linear, normal_stiffness: 3.0e3, restitution: 0.3, friction: 0.2}\n"
         "  - {materials: [grain, base], normal: linear, normal_stiffness: 3.0e3, restitution: 0.3, friction: 0.6,"
         " rolling_friction: 0.3}\n"
         "domain: {min: [-0.25, -0.25, -0.01], max: [0.25, 0.25, 0.4]}\n"
         "particles:\n"
         "  - random: {material: grain, region: {cylinder: {base_center: [0, 0, 0.006], radius: 0.044, height: 0.3}},\n"
         "             grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}, count: 1000}\n"
         "walls:\n"
         "  - {name: floor, material: base, " + floor_geometry + "}\n"
         "simulation: {duration: 1, seed: 1, threads: 1}\n"
         "deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 2, check_interval: 0.02}\n"
         "labtest: {kind: repose, floor: floor, material: steel, radius: 0.05, height: 0.3, lift_speed: 0.02" +
         extra + "}\n";
}

std::string load_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    scene::parse_scene_text(text, "repose.yaml", sets);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestRepose, ProfileFitRecoversASyntheticConeExactly) {
  // A cone of 30 degrees, 60 mm high, about (0.01, -0.02) on a floor at z = 0.005, sampled by
  // grains of 1 mm radius whose tops lie on it, with buried grains under them that must not count,
  // and a lone grain far out on the floor beyond the toe.
  const double theta = 30 / kDeg, h0 = 0.06, cx = 0.01, cy = -0.02, floor = 0.005, rad = 0.001;
  std::vector<Vec3> centres;
  std::vector<double> radii;
  for (int a = 0; a < 180; ++a) {
    const double phi = 2 * M_PI * (a + 0.37) / 180;
    for (int k = 0; k < 100; ++k) {
      const double r = 0.0011 * k + 0.0003;
      const double top = h0 - r * std::tan(theta);
      if (top < 0.002) break;
      const Vec3 p(cx + r * std::cos(phi), cy + r * std::sin(phi), floor + top - rad);
      centres.push_back(p);
      radii.push_back(rad);
      centres.push_back(p - Vec3(0, 0, 0.004));
      radii.push_back(rad);
    }
  }
  centres.emplace_back(cx + 0.2, cy, floor + rad);
  radii.push_back(rad);
  labtest::ProfileSettings s;
  s.centre_x = cx;
  s.centre_y = cy;
  s.floor = floor;
  s.sectors = 6;
  s.bin_width = 0.002;
  s.toe_height = 0.003;
  s.fit_from = 0.2;
  s.fit_to = 0.8;
  const labtest::HeapProfile p = labtest::heap_profile(centres, radii, s);
  ASSERT_EQ(p.fitted, 6);
  EXPECT_NEAR(p.height, h0 - 0.0003 * std::tan(theta), 1e-12);
  for (const labtest::SectorProfile& sec : p.sectors) {
    EXPECT_TRUE(sec.ok);
    EXPECT_NEAR(sec.slope, -std::tan(theta), 1e-9);
    EXPECT_NEAR(sec.intercept, h0, 1e-9);
    EXPECT_NEAR(sec.angle, theta, 1e-9);
    // The toe: the cone is below 3 mm beyond (0.06 - 0.003) / tan 30 deg = 98.7 mm, so the bin from
    // 98 mm (its grain at 98.2 mm) still reaches 3.3 mm and the next is the first one lower; the
    // lone grain at 0.2 m lies beyond a gap and is left out.
    EXPECT_NEAR(sec.foot_radius, 0.1, 1e-12);
    EXPECT_GE(sec.points, 20);
    for (const labtest::ProfileBin& b : sec.bins)
      if (b.fitted) EXPECT_TRUE(b.radius >= 0.2 * 0.1 && b.radius <= 0.8 * 0.1);
  }
  EXPECT_NEAR(p.mean_angle, theta, 1e-9);
  EXPECT_NEAR(p.std_angle, 0, 1e-9);
  // Steeper in one half: the sectors' scatter shows it.
  std::vector<Vec3> steep = centres;
  for (Vec3& c : steep)
    if (c.y() > cy && std::hypot(c.x() - cx, c.y() - cy) < 0.15) c.z() = floor + (c.z() - floor) * 1.2;
  const labtest::HeapProfile q = labtest::heap_profile(steep, radii, s);
  EXPECT_GT(q.std_angle, 2 / kDeg);
  EXPECT_GT(q.mean_angle, theta);
}

TEST(LabtestRepose, ProfileFitRecoversARoughConeWithinHalfADegree) {
  // A heap as a packing leaves it: a 33 degree cone 80 mm high with a rounded crest (a parabola
  // out to 20 mm), grains of 3.2-4.8 mm whose tops lie up to 0.4 d under the surface, and a
  // layer of grains on the floor out to 1.3 times the foot. The fit must skip the crest and the
  // toe layer and find the flank's angle from the highest tops alone.
  const double theta = 33 / kDeg, h0 = 0.08, rc = 0.02, d = 0.004;
  const double foot = (h0 - 1.5 * d) / std::tan(theta);
  auto surface = [&](double r) {
    // Tangent to the cone at rc, flat at the axis.
    if (r < rc) return h0 - std::tan(theta) * (rc / 2 + r * r / (2 * rc));
    return h0 - std::tan(theta) * r;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vec3> centres;
  std::vector<double> radii;
  for (int i = 0; i < 40000; ++i) {
    const double r = 1.3 * foot * std::sqrt(u(rng)), phi = 2 * M_PI * u(rng);
    const double rad = d * (0.4 + 0.2 * u(rng));
    // On the floor beyond the heap; under the surface inside it.
    const double top = std::max(surface(r) - 0.4 * d * u(rng), 2 * rad);
    centres.emplace_back(r * std::cos(phi), r * std::sin(phi), top - rad);
    radii.push_back(rad);
  }
  labtest::ProfileSettings s;
  s.sectors = 8;
  s.bin_width = d;
  s.toe_height = 1.5 * d;
  const labtest::HeapProfile p = labtest::heap_profile(centres, radii, s);
  ASSERT_EQ(p.fitted, 8);
  EXPECT_NEAR(p.mean_angle * kDeg, 33, 0.5);
  for (const labtest::SectorProfile& sec : p.sectors) {
    EXPECT_NEAR(sec.angle * kDeg, 33, 1.5);
    EXPECT_NEAR(sec.foot_radius, foot, 2 * d);
  }
  EXPECT_LT(p.std_angle * kDeg, 1.0);
  // Fitting over the whole radius instead takes in the crest and the toe layer and misses.
  labtest::ProfileSettings all = s;
  all.fit_from = 0;
  all.fit_to = 1;
  all.toe_height = 0.5 * d;
  EXPECT_GT(std::abs(labtest::heap_profile(centres, radii, all).mean_angle * kDeg - 33), 1.0);
}

TEST(LabtestRepose, SceneSectionNamesKeyAndRange) {
  EXPECT_EQ(load_error(repose_scene(0.5, 0.1)), "(no error)");
  const auto cfg = scene::parse_scene_text(repose_scene(0.5, 0.1, ", seeds: [4, 9]"), "repose.yaml");
  EXPECT_EQ(cfg.labtest->kind, labtest::LabtestKind::repose);
  const labtest::ReposeConfig& r = cfg.labtest->repose;
  EXPECT_DOUBLE_EQ(r.radius, 0.05);
  EXPECT_EQ(r.sectors, 8);
  EXPECT_DOUBLE_EQ(r.fit_from, 0.2);
  EXPECT_DOUBLE_EQ(cfg.labtest->inertial_number_limit, 0.05);
  EXPECT_EQ(r.seeds, (std::vector<unsigned long>{4, 9}));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1), {"labtest.lift_speed=0"}),
              HasSubstr("repose.yaml: labtest.lift_speed: value 0 is out of range (0, inf)"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1), {"labtest.radius=-0.01"}),
              HasSubstr("labtest.radius: value -0.01 is out of range (0, inf)"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1, ", fit_from: 0.5, fit_to: 0.4")),
              HasSubstr("labtest.fit_to: value 0.4 is out of range (0.5, 1]"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1, ", sectors: 0")), HasSubstr("labtest.sectors: value 0 is out of range [1, 72]"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1, ", seeds: [3, 3]")), HasSubstr("labtest.seeds.1: seed 3 is listed twice"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1, ", cell: box")), HasSubstr("labtest.cell: unknown key (allowed: kind, floor"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1), {"labtest.floor=wall"}), HasSubstr("labtest.floor: unknown wall 'wall' (defined: 'floor')"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1, "", "plane: {point: [0, 0, 0.3], normal: [0, 0, -1]}")),
              HasSubstr("labtest.floor: plane 'floor' must face up (normal (0, 0, 1))"));
  EXPECT_THAT(load_error(repose_scene(0.5, 0.1, "", "box: {min: [-0.2, -0.2, 0], max: [0.2, 0.2, 0.3]}")),
              HasSubstr("labtest.floor: wall 'floor' must be a plane"));
}

TEST(LabtestRepose, NarrowTubeAndGrainsOutsideItAreRefusedByKey) {
  {
    // 0.05 m across is five mean diameters.
    auto cfg = scene::parse_scene_text(repose_scene(0.5, 0.1), "repose.yaml", {"labtest.radius=0.025"});
    Simulation sim(cfg);
    try {
      labtest::run_repose(sim, *cfg.labtest);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("labtest.radius: the tube is 5."));
      EXPECT_THAT(e.what(), HasSubstr("fewer than labtest.min_particles_across = 10"));
    }
  }
  {
    auto cfg = scene::parse_scene_text(repose_scene(0.5, 0.1), "repose.yaml", {"labtest.radius=0.04", "labtest.min_particles_across=7"});
    Simulation sim(cfg);
    try {
      labtest::run_repose(sim, *cfg.labtest);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("lies outside the tube of radius 0.04 m"));
    }
  }
}

// One heap per friction pair, kept for the tests that compare them.
const labtest::ReposeRun& heap(double mu, double mu_r) {
  static std::map<std::pair<double, double>, labtest::ReposeRun> done;
  const auto key = std::make_pair(mu, mu_r);
  auto it = done.find(key);
  if (it == done.end()) {
    auto cfg = scene::parse_scene_text(repose_scene(mu, mu_r), "repose.yaml");
    RunOptions opt;
    opt.tool_speed_bound = cfg.labtest->repose.lift_speed;
    Simulation sim(cfg, opt);
    it = done.emplace(key, labtest::run_repose(sim, *cfg.labtest)).first;
    const labtest::ReposeRun& r = it->second;
    std::printf("mu %g mu_r %g: angle %.2f deg (std %.2f over %d sectors), heap %.1f mm, foot %.1f mm, %ld steps\n", mu,
                mu_r, r.profile.mean_angle * kDeg, r.profile.std_angle * kDeg, r.profile.fitted, r.profile.height * 1e3,
                r.profile.mean_foot_radius * 1e3, r.steps);
  }
  return it->second;
}

// Measured 2026-12-22 on this 2-core machine (one seed, 8 sectors each with a scatter of 2.5 to
// 4 degrees, a standard error of their mean of about 1.3): 17.7 degrees at mu 0.1 and 25.1 at
// mu 0.6 with mu_r 0.1; 20.1 at mu 0.6 without rolling friction; 8.2 without any friction (the
// rough floor still holds the lowest layer). The bounds leave about half of those differences.
TEST(LabtestRepose, AngleGrowsWithSlidingFriction) {
  const double low = heap(0.1, 0.1).profile.mean_angle, high = heap(0.6, 0.1).profile.mean_angle;
  EXPECT_GT(high, low + 3 / kDeg);
  EXPECT_GT(low, 10 / kDeg);
  EXPECT_LT(high, 40 / kDeg);
}

TEST(LabtestRepose, RollingResistanceRaisesTheAngle) {
  const double none = heap(0.6, 0.0).profile.mean_angle, rolling = heap(0.6, 0.1).profile.mean_angle;
  EXPECT_GT(rolling, none + 2 / kDeg);
}

TEST(LabtestRepose, FrictionlessSpheresBarelyFormAHeap) {
  const labtest::ReposeRun& r = heap(0.0, 0.0);
  EXPECT_LT(r.profile.mean_angle, 12 / kDeg);
  EXPECT_LT(r.profile.mean_angle, heap(0.6, 0.1).profile.mean_angle - 10 / kDeg);
}

}  // namespace
}  // namespace soil_dem
