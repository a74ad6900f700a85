// The direct shear test (labtest/direct_shear.h, seed 004): the scene section's messages (file,
// key, allowed range), the strength fits against closed forms, the run's refusals of a box too
// small for its grains and of a gap the grains pass, a sheared dense sample whose cap holds the
// normal stress and whose residual stress ratio settles (the CI criterion), the trend of
// the peak with the grains' friction, and the same through `soil_dem labtest direct_shear`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "soil_dem/labtest/direct_shear.h"
#include "soil_dem/labtest/direct_shear_results.h"
#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/labtest/shear_box.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

// 1380 spheres of 1.6-2.4 mm in a 21 x 42 mm box (10.5 x 21 mean diameters), about 6 diameters
// high once consolidated, E / sigma_n = 200: soft grains and a fast shear keep it under 30 s.
std::string scene_with(const std::string& labtest, double friction = 0.2) {
  return "name: ds\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e7}, {name: s, density: 7800, youngs_modulus: 2e7}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: " +
         std::to_string(friction) +
         "}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.025, -0.03, -0.01], max: [0.025, 0.03, 0.035]}\n"
         "particles:\n"
         "  - random: {material: g, region: {box: {min: [-0.0105, -0.021, 0], max: [0.0105, 0.021, 0.024]}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 1380}\n"
         "walls:\n"
         "  - {name: cap, material: s, plane: {point: [0, 0, 0.0245], normal: [0, 0, -1]}}\n"
         "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 3, global_damping: 0.1,\n"
         "             time_step: {fraction_of_critical: 0.3}}\n" +
         labtest;
}

const std::string kHead =
    "labtest: {kind: direct_shear, top: cap, box: {length: 0.021, width: 0.042, lower_height: 0.006, upper_height: 0.019},\n"
    "  servo: {max_speed: 0.5},\n"
    "  consolidation: {friction: 0.1, global_damping: 0.5, tolerance: 0.05, kinetic_ratio: 1e-2, check_interval: 2e-4},\n  ";

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "ds.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestDirectShearScene, SectionWithDefaults) {
  const auto cfg = scene::parse_scene_text(scene_with(kHead + "normal_stresses: [1e5, 2e5], shear_speed: 0.05}\n"), "ds.yaml");
  ASSERT_TRUE(cfg.labtest);
  const labtest::LabtestConfig& c = *cfg.labtest;
  EXPECT_EQ(c.kind, labtest::LabtestKind::direct_shear);
  EXPECT_STREQ(labtest::kind_name(c.kind), "direct_shear");
  const labtest::DirectShearConfig& d = c.direct_shear;
  EXPECT_EQ(d.top, "cap");
  EXPECT_EQ(d.box.width, 0.042);
  EXPECT_EQ(d.gap, 0);
  EXPECT_EQ(d.normal_stresses, (std::vector<double>{1e5, 2e5}));
  EXPECT_DOUBLE_EQ(d.max_displacement, 0.1 * 0.021);
  EXPECT_DOUBLE_EQ(d.record_interval, 0.1 * 0.021 / 100);
  EXPECT_EQ(d.shear_band_thickness, 10);
  EXPECT_EQ(c.residual_fraction, 0.2);
}

TEST(LabtestDirectShearScene, BadValuesNameFileKeyAndRange) {
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [0], shear_speed: 0.05}\n")),
              HasSubstr("ds.yaml: labtest.normal_stresses.0: value 0 is out of range (0, inf)"));
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [-5e4], shear_speed: 0.05}\n")),
              HasSubstr("ds.yaml: labtest.normal_stresses.0: value -50000 is out of range (0, inf)"));
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [2e5, 1e5], shear_speed: 0.05}\n")),
              HasSubstr("labtest.normal_stresses.1: value 100000 must be above the previous stress"));
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [1e5]}\n")), HasSubstr("labtest.shear_speed: missing"));
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.05, max_displacement: 0.02}\n")),
              HasSubstr("labtest.max_displacement: value 0.02 is out of range (0, 0.0105]"));
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.05, record_interval: 0.001}\n")),
              HasSubstr("labtest.record_interval: value 0.001 is out of range (0, 0.00021]"));
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.05, gap: -1e-4}\n")),
              HasSubstr("labtest.gap: value -0.0001 is out of range [0, inf)"));
  EXPECT_THAT(load_error(scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.05, cell: x}\n")),
              HasSubstr("labtest.cell: unknown key"));
  EXPECT_THAT(load_error(scene_with("labtest: {kind: direct_shear, top: lid, box: {length: 0.021, width: 0.042, "
                                    "lower_height: 0.006, upper_height: 0.019}, normal_stresses: [1e5], shear_speed: 0.05}\n")),
              HasSubstr("ds.yaml: labtest.top: unknown wall 'lid' (defined: 'cap')"));
  EXPECT_THAT(load_error(scene_with("labtest: {kind: direct_shear, top: cap, box: {length: 0.021, width: 0.042, "
                                    "lower_height: 0.006, upper_height: 0.01}, normal_stresses: [1e5], shear_speed: 0.05}\n")),
              HasSubstr("labtest.top: plane 'cap' at z = 0.0245 m must lie inside the upper half, above the shear plane "
                        "and below its rim (allowed: (0.006, 0.016) m)"));
  EXPECT_THAT(load_error(scene_with("labtest: {kind: direct_shear, top: cap, box: {length: 0.021, width: 0.042, "
                                    "lower_height: 0.006}, normal_stresses: [1e5], shear_speed: 0.05}\n")),
              HasSubstr("labtest.box.upper_height: missing required key"));
}

// A curve with a known peak and a known residual mean.
TEST(LabtestDirectShearFit, PeakResidualAndEnvelopeOfKnownPoints) {
  labtest::DirectShearRun run;
  run.normal_stress = 1e5;
  for (int k = 0; k <= 100; ++k) {
    labtest::DirectShearRow r;
    r.displacement = 1e-5 * k;
    r.normal_stress = 1e5;
    // Up to 0.8 at k = 30, down to 0.5 at k = 60, then alternating 0.5 +- 0.02.
    r.stress_ratio = k <= 30 ? 0.8 * k / 30.0 : k <= 60 ? 0.8 - 0.3 * (k - 30) / 30.0 : 0.5 + (k % 2 ? 0.02 : -0.02);
    r.shear_stress = r.stress_ratio * r.normal_stress;
    r.dilation = 1e-6 * k;
    run.rows.push_back(r);
  }
  const labtest::DirectShearStrength s = labtest::fit_direct_shear_curve(run, 0.3);
  EXPECT_DOUBLE_EQ(s.tau_peak, 0.8e5);
  EXPECT_DOUBLE_EQ(s.u_peak, 3e-4);
  EXPECT_DOUBLE_EQ(s.ratio_peak, 0.8);
  // Rows 70..100: 16 even (0.48) and 15 odd (0.52).
  EXPECT_NEAR(s.ratio_residual, (16 * 0.48 + 15 * 0.52) / 31, 1e-12);
  EXPECT_DOUBLE_EQ(s.dilation_end, 1e-4);
  // The drift compares the window's halves: rows 70..84 (8 even, 7 odd) against 85..100 (8 and 8).
  const double first = (8 * 0.48 + 7 * 0.52) / 15, second = 0.5;
  EXPECT_NEAR(s.residual_drift, (second - first) / (0.5 * (first + second)), 1e-12);
  EXPECT_LT(std::abs(s.residual_drift), 0.01);
  // A residual still falling from 0.6 to 0.5 across its window drifts by about -9 %.
  labtest::DirectShearRun falling = run;
  for (std::size_t k = 70; k <= 100; ++k) falling.rows[k].stress_ratio = 0.6 - 0.1 * (k - 70) / 30.0;
  const double drift = labtest::fit_direct_shear_curve(falling, 0.3).residual_drift;
  EXPECT_LT(drift, -0.05);
  EXPECT_GT(drift, -0.1);

  // tau = 10 kPa + sigma tan 30 deg.
  const std::vector<double> sigma{5e4, 1e5, 2e5};
  std::vector<double> tau;
  for (double x : sigma) tau.push_back(1e4 + x * std::tan(M_PI / 6));
  const labtest::CoulombEnvelope e = labtest::fit_coulomb_envelope(sigma, tau);
  EXPECT_TRUE(e.has_cohesion);
  EXPECT_NEAR(e.phi, M_PI / 6, 1e-12);
  EXPECT_NEAR(e.cohesion, 1e4, 1e-6);
  const labtest::CoulombEnvelope one = labtest::fit_coulomb_envelope({1e5}, {0.5e5});
  EXPECT_FALSE(one.has_cohesion);
  EXPECT_NEAR(one.phi, std::atan(0.5), 1e-12);
}

// The halves' core meshes sit one sphero-radius behind the box's faces, the frames reach out
// by their width, and every face's normal points into the box (or, for a frame, to the other
// half).
TEST(LabtestDirectShearBox, HalvesLieWhereTheBoxSays) {
  labtest::ShearBoxConfig box{0.02, 0.03, 0.006, 0.01};
  const double rs = 2e-4, frame = 3e-3, gap = 1e-4;
  const tool::TriangleMesh lower = labtest::lower_half_mesh(box, rs, frame);
  const tool::TriangleMesh upper = labtest::upper_half_mesh(box, gap, rs, frame);
  EXPECT_EQ(lower.num_triangles(), 18u);  // 4 sides, floor, frame: 2 + 8 + 8
  EXPECT_EQ(upper.num_triangles(), 16u);
  EXPECT_NEAR(lower.bbox_min().x(), -(0.01 + rs + frame), 1e-15);
  EXPECT_NEAR(lower.bbox_max().y(), 0.015 + rs + frame, 1e-15);
  EXPECT_NEAR(lower.bbox_min().z(), -rs, 1e-15);
  EXPECT_NEAR(lower.bbox_max().z(), 0.006 - rs, 1e-15);
  EXPECT_NEAR(upper.bbox_min().z(), 0.006 + gap + rs, 1e-15);
  EXPECT_NEAR(upper.bbox_max().z(), 0.006 + gap + 0.01 - rs, 1e-15);
  for (const auto* m : {&lower, &upper})
    for (std::size_t t = 0; t < m->num_triangles(); ++t) {
      const Vec3 n = m->area_normal(t).normalized();
      Vec3 centre = Vec3::Zero();
      for (auto v : m->triangles[t]) centre += m->vertices[v] / 3.0;
      if (std::abs(n.z()) > 0.5) {
        // Floor and lower frame up, upper frame down.
        EXPECT_NEAR(n.z(), m == &lower ? 1.0 : -1.0, 1e-12) << t;
      } else {
        EXPECT_LT(n.dot(Vec3(centre.x(), centre.y(), 0)), 0) << t;  // a side faces the axis
      }
    }
  EXPECT_NEAR(lower.total_area(), 2 * (0.02 + 2 * rs + 0.03 + 2 * rs) * 0.006 +
                                      (0.02 + 2 * rs) * (0.03 + 2 * rs) +
                                      ((0.02 + 2 * rs + 2 * frame) * (0.03 + 2 * rs + 2 * frame) -
                                       (0.02 + 2 * rs) * (0.03 + 2 * rs)),
              1e-12);
}

RunOptions shear_options(const scene::SceneConfig& cfg) {
  RunOptions o;
  o.threads = 1;
  o.tool_speed_bound = cfg.labtest->direct_shear.shear_speed;
  return o;
}

std::string run_error(const scene::SceneConfig& cfg) {
  Simulation sim(cfg, shear_options(cfg));
  try {
    labtest::run_direct_shear(sim, *cfg.labtest, cfg.labtest->direct_shear.normal_stresses.front());
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestDirectShear, RefusesABoxTooSmallAndAGapTheGrainsPass) {
  // 9 mean diameters along x (the grains fit: the region shrinks with the box).
  std::string small = scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.05}\n");
  small.replace(small.find("length: 0.021"), 13, "length: 0.018");
  const std::string region = "min: [-0.0105, -0.021, 0], max: [0.0105, 0.021, 0.024]";
  small.replace(small.find(region), region.size(), "min: [-0.009, -0.021, 0], max: [0.009, 0.021, 0.024]");
  const std::string e = run_error(scene::parse_scene_text(small, "ds.yaml"));
  EXPECT_THAT(e, HasSubstr("labtest.box.length: the box is "));
  EXPECT_THAT(e, HasSubstr(" mean grain diameters ("));
  EXPECT_THAT(e, HasSubstr("at least 10 are needed"));
  EXPECT_THAT(run_error(scene::parse_scene_text(scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.05, gap: 0.001}\n"), "ds.yaml")),
              HasSubstr("labtest.gap: 0.001 m lets the smallest grains"));
}

// The CI criterion on a dense sample of low-friction grains (mu = 0.2, which reaches its
// residual state within the travel of this small box): the mean tau / sigma_n of the two halves
// of the last third of the displacement differ by less than 5 %. The cap holds the normal load
// within a few percent throughout, and the restraint of the upper half carries the shear force
// of the lower one (equilibrium).
TEST(LabtestDirectShear, ServoHoldsTheNormalStressAndTheResidualSettles) {
  const auto cfg = scene::parse_scene_text(
      scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.08, max_displacement: 0.0084, record_interval: 8.4e-5}\n"),
      "ds.yaml");
  Simulation sim(cfg, shear_options(cfg));
  const labtest::DirectShearRun run = labtest::run_direct_shear(sim, *cfg.labtest, 1e5);
  const auto& rows = run.rows;
  ASSERT_GT(rows.size(), 60u);
  double mean_error = 0, rms = 0, max_error = 0, balance = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double e = rows[k].normal_force / run.area0 / 1e5 - 1;
    mean_error += e;
    rms += e * e;
    max_error = std::max(max_error, std::abs(e));
    balance = std::max(balance, std::abs(rows[k].restraint_force - rows[k].shear_force) / rows[k].normal_force);
  }
  const double n = static_cast<double>(rows.size() - 1);
  mean_error /= n;
  rms = std::sqrt(rms / n);
  RecordProperty("normal_mean_error", std::to_string(mean_error));
  RecordProperty("normal_rms_error", std::to_string(rms));
  RecordProperty("normal_max_error", std::to_string(max_error));
  EXPECT_LT(std::abs(mean_error), 0.01);
  EXPECT_LT(rms, 0.03);
  EXPECT_LT(max_error, 0.1);
  EXPECT_LT(balance, 0.02);
  EXPECT_NEAR(run.max_normal_error, max_error, 1e-12);

  const std::size_t third = (rows.size() - 1) / 3, from = rows.size() - third, mid = from + third / 2;
  double a = 0, b = 0;
  for (std::size_t k = from; k < mid; ++k) a += rows[k].stress_ratio / static_cast<double>(mid - from);
  for (std::size_t k = mid; k < rows.size(); ++k) b += rows[k].stress_ratio / static_cast<double>(rows.size() - mid);
  RecordProperty("residual_ratio_first_half", std::to_string(a));
  RecordProperty("residual_ratio_second_half", std::to_string(b));
  EXPECT_LT(std::abs(a - b) / (0.5 * (a + b)), 0.05) << a << " vs " << b;
  // The fit reports the same figure over a residual window of the last third.
  const double drift = labtest::fit_direct_shear_curve(run, 1.0 / 3).residual_drift;
  EXPECT_LT(std::abs(drift), 0.05);
  EXPECT_NEAR(drift, (b - a) / (0.5 * (a + b)), 0.01);
  // A sand-like residual ratio (tan 20-30 degrees for mu = 0.2 spheres).
  EXPECT_GT(0.5 * (a + b), 0.3);
  EXPECT_LT(0.5 * (a + b), 0.65);
  // The corrected area: the rows' stresses are the forces over width (length - u).
  const auto& last = rows.back();
  EXPECT_NEAR(last.area, 0.042 * (0.021 - last.displacement), 1e-15);
  EXPECT_NEAR(last.shear_stress * last.area, last.shear_force, 1e-9 * std::abs(last.shear_force));
}

double peak_ratio(double friction) {
  const auto cfg = scene::parse_scene_text(
      scene_with(kHead + "normal_stresses: [1e5], shear_speed: 0.08, max_displacement: 0.0021, record_interval: 2.1e-5}\n",
                 friction),
      "ds.yaml");
  Simulation sim(cfg, shear_options(cfg));
  return labtest::fit_direct_shear_curve(labtest::run_direct_shear(sim, *cfg.labtest, 1e5), 0.2).ratio_peak;
}

// Rougher grains, a stronger dense sample (at 10 % of the box length the peak has passed).
TEST(LabtestDirectShear, HigherGrainFrictionGivesAHigherPeak) {
  const double low = peak_ratio(0.1), high = peak_ratio(0.5);
  RecordProperty("peak_ratio_mu_0.1", std::to_string(low));
  RecordProperty("peak_ratio_mu_0.5", std::to_string(high));
  EXPECT_GT(high, 1.15 * low) << low << " vs " << high;
}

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

TEST(LabtestDirectShearCli, WritesTheCurvesAndRefusesADynamicSpeed) {
  namespace fs = std::filesystem;
  std::string dir = (fs::temp_directory_path() / "soil_dem_direct_shear_XXXXXX").string();
  ASSERT_NE(mkdtemp(dir.data()), nullptr);
  std::ofstream(dir + "/ds.yaml") << scene_with(
      kHead + "normal_stresses: [5e4, 1e5], shear_speed: 0.08, max_displacement: 0.001, record_interval: 2e-5}\n");
  std::string out;
  ASSERT_EQ(run_cli("labtest direct_shear " + dir + "/ds.yaml --out " + dir + "/out", out), 0) << out;
  EXPECT_THAT(out, HasSubstr("sigma_n 50 kPa: peak tau"));
  EXPECT_THAT(out, HasSubstr("Mohr-Coulomb (peak): phi = "));
  EXPECT_THAT(out, HasSubstr("Mohr-Coulomb (residual): phi = "));
  for (const char* f : {"direct_shear_1.csv", "direct_shear_2.csv", "direct_shear_properties.csv", "direct_shear_envelope.csv",
                        "direct_shear.h5"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  std::ifstream csv(dir + "/out/direct_shear_2.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "displacement_m,shear_force_N,restraint_force_N,normal_force_N,area_m2,shear_stress_Pa,normal_stress_Pa,"
            "stress_ratio,dilation_m,porosity,inertial_number,time_s");
  // 0.08 m/s gives I = 1.8e-3 at 50 kPa (warned above); refused when asked.
  out.clear();
  EXPECT_EQ(run_cli("labtest direct_shear " + dir + "/ds.yaml --set labtest.refuse_dynamic=true", out), 2) << out;
  EXPECT_THAT(out, HasSubstr("labtest.shear_speed: the shearing is dynamic: inertial number"));
  EXPECT_THAT(out, HasSubstr("quasi-static below a shear speed of"));
  out.clear();
  EXPECT_EQ(run_cli("labtest oedometer " + dir + "/ds.yaml", out), 2) << out;
  EXPECT_THAT(out, HasSubstr("labtest.kind: the scene describes a direct_shear test, not oedometer"));
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace soil_dem
