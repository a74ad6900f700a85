// The triaxial test in a cylindrical cell whose radius is servo-controlled (labtest.cell.shape:
// cylinder): the radial servo consolidates a loose sample to its target without overshoot, the
// radial stress from the wall's push over 2 pi R H is the stress of the contacts inside
// (Love-Weber), the lateral stress is held while loading, and the peak friction angle lies in
// the band of sphere packings and rises with the grains' friction.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <string>

#include "soil_dem/labtest/cylinder_cell.h"
#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/labtest/results.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = 180.0 / M_PI;
constexpr double kSigma3 = 40e3;  // Pa

// The small sample of labtest_triaxial_test.cpp (350 spheres of 1.6-2.4 mm, E / p = 500 at
// 40 kPa, the same loading) in a cylinder of the cube's 8 cm^3: radius 11.3 mm, height 20 mm,
// 11 mean diameters across.
std::string cylinder_sample(double friction) {
  return "name: small_cylinder\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: " + std::to_string(friction) + "}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.03, -0.03, -0.02], max: [0.03, 0.03, 0.04]}\n"
         "particles:\n"
         "  - random: {material: g, region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0101, height: 0.0176}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 350}\n"
         "walls:\n"
         "  - {name: side, material: s, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.0113}}\n"
         "  - {name: base, material: s, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
         "  - {name: cap, material: s, plane: {point: [0, 0, 0.02], normal: [0, 0, -1]}}\n"
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 2, global_damping: 0.1}\n"
         "labtest: {kind: triaxial, cell: {shape: cylinder, cylinder: side, bottom: base, top: cap},\n"
         "          confining_pressures: [40e3], axial_strain_rate: 3,\n"
         "          max_axial_strain: 0.08, record_strain_interval: 0.002, dilatancy_window: 0.01,\n"
         "          servo: {max_speed: 0.2},\n"
         "          consolidation: {friction: 0, global_damping: 0.5, tolerance: 0.01}}\n";
}

std::size_t wall_index(const Simulation& sim, const std::string& name) {
  for (std::size_t w = 0; w < sim.walls().size(); ++w)
    if (sim.walls()[w].name == name) return w;
  ADD_FAILURE() << "no wall " << name;
  return 0;
}

// One full test per friction, shared by the tests that need it (gtest runs them in one process).
const labtest::LabtestResult& result(double friction) {
  static std::map<double, labtest::LabtestResult> cache;
  auto it = cache.find(friction);
  if (it != cache.end()) return it->second;
  const auto cfg = scene::parse_scene_text(cylinder_sample(friction), "small_cylinder.yaml");
  Simulation sim(cfg);
  std::vector<labtest::TestRun> runs;
  runs.push_back(labtest::run_element_test(sim, *cfg.labtest, kSigma3));
  return cache.emplace(friction, labtest::analyse(*cfg.labtest, std::move(runs))).first->second;
}

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "c.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) ADD_FAILURE() << "no '" << from << "' in the scene";
  return text.replace(at, from.size(), to);
}

TEST(LabtestCylinder, CellKeysAreValidated) {
  const std::string ok = cylinder_sample(0.5);
  const auto cfg = scene::parse_scene_text(ok, "c.yaml");
  EXPECT_EQ(cfg.labtest->cell_shape, labtest::CellShape::cylinder);
  EXPECT_EQ(cfg.labtest->cylinder_cell.cylinder, "side");
  EXPECT_EQ(cfg.labtest->cylinder_cell.min_particles_across, 6);
  // The map's box form names the box wall as `cell: NAME` does, and is checked alike.
  EXPECT_THAT(load_error(with(ok, "{shape: cylinder, cylinder: side, bottom: base, top: cap}", "{shape: box, wall: side}")),
              HasSubstr("labtest.cell: wall 'side' must be a box with all six faces"));
  EXPECT_THAT(load_error(with(ok, "shape: cylinder", "shape: tube")),
              HasSubstr("c.yaml: labtest.cell.shape: unknown value 'tube' (allowed: box, cylinder)"));
  EXPECT_THAT(load_error(with(ok, "top: cap}", "top: cap, min_particles_across: 0.5}")),
              HasSubstr("labtest.cell.min_particles_across: value 0.5 is out of range [1, inf)"));
  EXPECT_THAT(load_error(with(ok, "top: cap}", "top: cap, radius: 0.01}")),
              HasSubstr("labtest.cell.radius: unknown key"));
  EXPECT_THAT(load_error(with(ok, "cylinder: side,", "cylinder: base,")),
              HasSubstr("labtest.cell.cylinder: wall 'base' must be a cylinder"));
  // A cell turned onto x, platens and all: the axial stress and strain are z's.
  const std::string along_x =
      with(with(with(ok, "axis_direction: [0, 0, 1]", "axis_direction: [1, 0, 0]"),
                "plane: {point: [0, 0, 0], normal: [0, 0, 1]}", "plane: {point: [0, 0, 0], normal: [1, 0, 0]}"),
           "plane: {point: [0, 0, 0.02], normal: [0, 0, -1]}", "plane: {point: [0.02, 0, 0], normal: [-1, 0, 0]}");
  EXPECT_THAT(load_error(along_x), HasSubstr("labtest.cell.cylinder: cylinder 'side' must have its axis along z"));
  EXPECT_THAT(load_error(with(ok, "point: [0, 0, 0.02]", "point: [0, 0, 0.08]")),
              HasSubstr("labtest.cell.top: the cell's height over diameter, 3.5398"));
  EXPECT_THAT(load_error(with(ok, "kind: triaxial", "kind: biaxial")),
              HasSubstr("labtest.cell.shape: a cylinder cell is for kind triaxial only"));
  // Too narrow for its grains: refused when the test starts (9.4 largest grains across when
  // generated), or once consolidated (6.6), naming the key.
  for (const auto& [across, state] : {std::pair<const char*, const char*>{"10", "generated"}, {"8", "consolidated"}}) {
    const auto narrow = scene::parse_scene_text(
        with(ok, "top: cap}", std::string("top: cap, min_particles_across: ") + across + "}"), "c.yaml");
    Simulation sim(narrow);
    try {
      labtest::consolidate(sim, *narrow.labtest, kSigma3);
      ADD_FAILURE() << "passed min_particles_across " << across;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(std::string("labtest.cell.min_particles_across: the ") + state +
                                      " sample in cylinder 'side'"));
    }
  }
}

TEST(LabtestCylinder, RadialServoConsolidatesToTheTargetWithoutOvershoot) {
  const auto cfg = scene::parse_scene_text(cylinder_sample(0.5), "small_cylinder.yaml");
  Simulation sim(cfg);
  const std::size_t side = wall_index(sim, "side");
  const double r0 = sim.walls()[side].radius;
  const labtest::ConsolidationReport rep = labtest::consolidate(sim, *cfg.labtest, kSigma3);
  RecordProperty("porosity", std::to_string(rep.porosity));
  RecordProperty("radius_mm", std::to_string(sim.walls()[side].radius * 1e3));
  RecordProperty("peak_radial_over_target", std::to_string(rep.peak_stress.x() / kSigma3));
  RecordProperty("peak_axial_over_target", std::to_string(rep.peak_stress.z() / kSigma3));
  // The loose sample (solid fraction 0.2) was squeezed radially: the radius shrank.
  EXPECT_LT(sim.walls()[side].radius, 0.97 * r0);
  EXPECT_EQ(sim.walls()[side].radial_velocity, 0.0);  // the cell let go of the radius
  for (int a : {0, 2}) {
    EXPECT_NEAR(rep.stress[a] / kSigma3, 1.0, 0.02) << "axis " << a;
    EXPECT_LT(rep.peak_stress[a] / kSigma3, 1.05) << "axis " << a;
  }
  EXPECT_EQ(rep.stress.x(), rep.stress.y());
  // The radial stress of the wall is that of the contacts in pi R^2 H (the sample is in
  // equilibrium): the check that the push over the lateral area is the stress.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(rep.contact_stress[a] / rep.stress[a], 1.0, 0.02) << "axis " << a;
  // Cylinder or cube, a frictionless consolidation packs spheres densely: porosity below the
  // 0.42 of a loose random packing (with the looser layer along the wall of a narrow cell).
  EXPECT_LT(rep.porosity, 0.42);
}

TEST(LabtestCylinder, FrictionalSampleHasAPeakAndHoldsTheLateralStress) {
  const labtest::LabtestResult& r = result(0.5);
  const labtest::CurveProperties& p = r.properties.at(0);
  RecordProperty("phi_peak_deg", std::to_string(p.phi_peak * kDeg));
  RecordProperty("e50_MPa", std::to_string(p.e50 * 1e-6));
  RecordProperty("psi_deg", std::to_string(p.psi * kDeg));
  // The band of spheres with mu = 0.5 and no rolling resistance (Thornton 2000), as in the cube.
  EXPECT_GT(p.phi_peak * kDeg, 18);
  EXPECT_LT(p.phi_peak * kDeg, 40);
  EXPECT_GT(p.psi, 0);
  EXPECT_LT(p.e1_peak, 0.07);
  EXPECT_GT(p.e50, 0);
  // The radius trails the sample's accelerating lateral expansion (its integral action, as the
  // cube's faces: docs/lab-tests.md, "Limits"): measured 5.6 % above sigma_3 at e1 = 1.7 %, 2.6 %
  // after 3 % (2026-12-22).
  double lag = 0;
  for (const labtest::TestRow& row : r.runs[0].rows) {
    EXPECT_NEAR(row.s3 / kSigma3, 1.0, row.axial_strain < 0.03 ? 0.07 : 0.04) << "at e1 " << row.axial_strain;
    EXPECT_EQ(row.s2, row.s3);
    lag = std::max(lag, std::abs(row.s3 / kSigma3 - 1));
  }
  RecordProperty("largest_lateral_error", std::to_string(lag));
  // The push on the cylinder is the mean radial stress, (s_xx + s_yy) / 2 of the contacts inside
  // (which a shear band makes unequal: 11 % apart at the end), and the platens carry s_zz.
  const labtest::TestRun& run = r.runs[0];
  const Vec3& c = run.final_contact_stress;
  EXPECT_NEAR(0.5 * (c.x() + c.y()) / run.final_face_stress.x(), 1.0, 0.03);
  EXPECT_NEAR(c.z() / run.final_face_stress.z(), 1.0, 0.03);
}

TEST(LabtestCylinder, PeakFrictionAngleRisesWithGrainFriction) {
  const double phi_low = result(0.1).properties.at(0).phi_peak * kDeg;
  const double phi_high = result(0.5).properties.at(0).phi_peak * kDeg;
  RecordProperty("phi_peak_mu01_deg", std::to_string(phi_low));
  RecordProperty("phi_peak_mu05_deg", std::to_string(phi_high));
  // mu = 0.1 sits between frictionless spheres (about 10 degrees) and mu = 0.5.
  EXPECT_GT(phi_low, 8);
  EXPECT_GT(phi_high, phi_low + 5);
}

}  // namespace
}  // namespace soil_dem
