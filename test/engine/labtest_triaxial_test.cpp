// A small triaxial test through run_element_test and analyse (labtest/): a frictional dense
// sample has a deviatoric peak and a friction angle in the band of sphere packings, a
// frictionless one is far weaker (the 5-10 degrees of frictionless spheres), the lateral
// stress is held while the axial one rises, and the same scene runs bit-identically twice.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "soil_dem/labtest/element_test.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/labtest/results.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

namespace soil_dem {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// 350 spheres of 1.6-2.4 mm loose in a 20 mm cell, E / p = 500 at 40 kPa. The axial rate gives an
// inertial number of 1.5e-3 at 40 kPa: a fast test, beyond the 1e-3 of the CLI's warning, but
// inside the quasi-static regime for the strength (GDR MiDi 2004: the friction coefficient rises
// by about 0.01 per 0.01 of I).
std::string sample(double friction, const std::string& kind = "triaxial") {
  return "name: small_triaxial\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: " + std::to_string(friction) + "}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.02, -0.02, -0.02], max: [0.04, 0.04, 0.04]}\n"
         "particles:\n"
         "  - random: {material: g, region: {box: {min: [0.0012, 0.0012, 0.0012], max: [0.0188, 0.0188, 0.0188]}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 350}\n"
         "walls: [{name: cell, material: s, box: {min: [0, 0, 0], max: [0.02, 0.02, 0.02]}}]\n"
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 2, global_damping: 0.1}\n"
         "labtest: {kind: " + kind + ", cell: cell, confining_pressures: [40e3], axial_strain_rate: 3,\n"
         "          max_axial_strain: 0.08, record_strain_interval: 0.002, dilatancy_window: 0.01,\n"
         "          servo: {max_speed: 0.2},\n"
         "          consolidation: {friction: 0, global_damping: 0.5, tolerance: 0.01}}\n";
}

labtest::LabtestResult run(double friction) {
  const auto cfg = scene::parse_scene_text(sample(friction), "small_triaxial.yaml");
  Simulation sim(cfg);
  std::vector<labtest::TestRun> runs;
  runs.push_back(labtest::run_element_test(sim, *cfg.labtest, cfg.labtest->confining_pressures[0]));
  return labtest::analyse(*cfg.labtest, std::move(runs));
}

TEST(LabtestTriaxial, FrictionalSampleHasAPeakAndASaneFrictionAngle) {
  const labtest::LabtestResult r = run(0.5);
  const labtest::CurveProperties& p = r.properties.at(0);
  RecordProperty("phi_peak_deg", std::to_string(p.phi_peak * kDeg));
  RecordProperty("phi_residual_deg", std::to_string(p.phi_residual * kDeg));
  RecordProperty("psi_deg", std::to_string(p.psi * kDeg));
  RecordProperty("e50_MPa", std::to_string(p.e50 * 1e-6));
  RecordProperty("max_inertial_number", std::to_string(r.max_inertial_number));
  EXPECT_GT(p.q_peak, 0.5 * 40e3);
  // Spheres with mu = 0.5 and no rolling resistance: 20-35 degrees at the peak (e.g. Thornton
  // 2000), a dense sample dilates, and the peak comes before the end of the loading.
  EXPECT_GT(p.phi_peak * kDeg, 18);
  EXPECT_LT(p.phi_peak * kDeg, 40);
  EXPECT_GT(p.psi, 0);
  EXPECT_LT(p.e1_peak, 0.07);
  EXPECT_GT(p.e50, 0);
  // The lateral faces held the confining stress while the axial one rose: within 5 % while their
  // integral action catches up with the sample's lateral expansion (labtest/servo.h), 2 % after.
  for (const labtest::TestRow& row : r.runs[0].rows)
    EXPECT_NEAR(row.s3 / 40e3, 1.0, row.axial_strain < 0.03 ? 0.05 : 0.02) << "at e1 " << row.axial_strain;
  EXPECT_LT(r.max_inertial_number, 2e-3);
  // The faces' stresses are those of the contacts inside (Love-Weber): the sample is in
  // equilibrium when consolidated and still close to it while loaded.
  const labtest::TestRun& run0 = r.runs[0];
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(run0.consolidation.contact_stress[a] / run0.consolidation.stress[a], 1.0, 0.01) << "axis " << a;
    EXPECT_NEAR(run0.final_contact_stress[a] / run0.final_face_stress[a], 1.0, 0.03) << "axis " << a;
  }
}

TEST(LabtestTriaxial, FrictionlessSampleIsFarWeaker) {
  const labtest::LabtestResult r = run(0.0);
  const labtest::CurveProperties& p = r.properties.at(0);
  RecordProperty("phi_peak_deg", std::to_string(p.phi_peak * kDeg));
  RecordProperty("phi_residual_deg", std::to_string(p.phi_residual * kDeg));
  EXPECT_GT(p.phi_residual * kDeg, 2);
  EXPECT_LT(p.phi_residual * kDeg, 13);
  EXPECT_LT(p.phi_peak * kDeg, 15);
}

TEST(LabtestBiaxial, PlaneStrainLoadingKeepsTheYFacesAndCarriesAnIntermediateStress) {
  // Only the x faces give way to the dilating sample, twice as fast as in the triaxial test: at
  // half the triaxial test's rate they trail as little.
  const auto cfg = scene::parse_scene_text(sample(0.5, "biaxial"), "small_biaxial.yaml", {"labtest.axial_strain_rate=1.5"});
  Simulation sim(cfg);
  const auto faces = labtest::find_cell_faces(sim.walls(), "cell");
  double ly = 0;  // the consolidated width, seen with row 0
  std::vector<labtest::TestRun> runs;
  runs.push_back(labtest::run_element_test(sim, *cfg.labtest, 40e3, [&](const labtest::TestRow& row) {
    if (row.axial_strain == 0) ly = labtest::measure_cell(sim.walls(), faces).length.y();
  }));
  const labtest::LabtestResult r = labtest::analyse(*cfg.labtest, std::move(runs));
  const labtest::CurveProperties& p = r.properties.at(0);
  RecordProperty("phi_peak_deg", std::to_string(p.phi_peak * kDeg));
  RecordProperty("phi_residual_deg", std::to_string(p.phi_residual * kDeg));
  RecordProperty("psi_deg", std::to_string(p.psi * kDeg));
  EXPECT_EQ(labtest::measure_cell(sim.walls(), faces).length.y(), ly);  // e2 = 0 exactly
  EXPECT_GT(p.phi_peak * kDeg, 18);
  EXPECT_LT(p.phi_peak * kDeg, 45);
  // Its lateral expansion keeps accelerating while it dilates, which integral action follows
  // with a lag (labtest/servo.h): 3 % after the start.
  for (const labtest::TestRow& row : r.runs[0].rows) {
    EXPECT_NEAR(row.s3 / 40e3, 1.0, row.axial_strain < 0.03 ? 0.05 : 0.03) << "at e1 " << row.axial_strain;
    // The restrained direction carries a stress between the other two once the sample is loaded.
    if (row.axial_strain > 0.01) {
      EXPECT_GT(row.s2, row.s3 * 1.02) << "at e1 " << row.axial_strain;
      EXPECT_LT(row.s2, row.s1) << "at e1 " << row.axial_strain;
    }
  }
}

TEST(LabtestBiaxial, PlaneStrainDiscsConsolidateInPlaneAndShear) {
  // 180 discs (spheres on y = 0) in a 40 mm square cell 2.5 mm thick: the y faces never touch.
  const std::string text =
      "name: discs\n"
      "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
      "interactions:\n"
      "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5}\n"
      "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
      "domain: {min: [-0.02, -0.02, -0.02], max: [0.06, 0.02, 0.06]}\n"
      "particles:\n"
      "  - random: {material: g, region: {box: {min: [0.0012, -0.001, 0.0012], max: [0.0388, 0.001, 0.0388]}},\n"
      "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 180}\n"
      "walls: [{name: cell, material: s, box: {min: [0, -0.00125, 0], max: [0.04, 0.00125, 0.04]}}]\n"
      "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 2, global_damping: 0.1, plane_strain: true}\n"
      "labtest: {kind: biaxial, cell: cell, confining_pressures: [40e3], axial_strain_rate: 2,\n"
      "          max_axial_strain: 0.08, record_strain_interval: 0.002, servo: {max_speed: 0.2},\n"
      "          consolidation: {friction: 0, global_damping: 0.5}}\n";
  const auto cfg = scene::parse_scene_text(text, "discs.yaml");
  Simulation sim(cfg);
  const auto faces = labtest::find_cell_faces(sim.walls(), "cell");
  std::vector<labtest::TestRun> runs;
  runs.push_back(labtest::run_element_test(sim, *cfg.labtest, 40e3));
  const labtest::LabtestResult r = labtest::analyse(*cfg.labtest, std::move(runs));
  const labtest::CurveProperties& p = r.properties.at(0);
  RecordProperty("phi_peak_deg", std::to_string(p.phi_peak * kDeg));
  RecordProperty("porosity", std::to_string(r.runs[0].consolidation.porosity));
  EXPECT_EQ(labtest::measure_cell(sim.walls(), faces).length.y(), 0.0025);  // never moved
  // Dense discs: an area porosity well below the 0.25 of the loosest random packings of discs.
  EXPECT_LT(r.runs[0].consolidation.porosity, 0.22);
  EXPECT_NEAR(r.runs[0].consolidation.stress.x() / 40e3, 1.0, 0.01);
  EXPECT_NEAR(r.runs[0].consolidation.stress.z() / 40e3, 1.0, 0.01);
  EXPECT_GT(p.phi_peak * kDeg, 15);
  EXPECT_LT(p.phi_peak * kDeg, 40);
  for (const labtest::TestRow& row : r.runs[0].rows) {
    EXPECT_EQ(row.s2, 0.0);
    EXPECT_DOUBLE_EQ(row.p, 0.5 * (row.s1 + row.s3));
  }
}

TEST(LabtestTriaxial, SameSceneGivesTheSameCurve) {
  const auto cfg = scene::parse_scene_text(sample(0.5), "small_triaxial.yaml");
  labtest::LabtestConfig lt = *cfg.labtest;
  lt.max_axial_strain = 0.01;
  std::vector<labtest::TestRow> rows[2];
  for (auto& out : rows) {
    Simulation sim(cfg);
    out = labtest::run_element_test(sim, lt, 40e3).rows;
  }
  ASSERT_EQ(rows[0].size(), rows[1].size());
  for (std::size_t i = 0; i < rows[0].size(); ++i) {
    EXPECT_EQ(rows[0][i].s1, rows[1][i].s1);
    EXPECT_EQ(rows[0][i].volumetric_strain, rows[1][i].volumetric_strain);
  }
}

}  // namespace
}  // namespace soil_dem
