// Confined (oedometric) compression (labtest/oedometer.h): the scene section's messages (file,
// key, allowed range), the fit against a synthetic curve whose moduli, K0 and residual strain are
// known, a small run that loads to the target force, unloads to near zero, and shows the
// granular hysteresis (stiffer on unloading than the loading secant) with K0 in (0, 1), and the
// same through `soil_dem labtest oedometer` (files, report, the dynamic-rate refusal).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "soil_dem/labtest/labtest_config.h"
#include "soil_dem/labtest/oedometer.h"
#include "soil_dem/labtest/oedometer_fit.h"
#include "soil_dem/labtest/oedometer_results.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

// 180 spheres of 1.6-2.4 mm in a cylinder of 14 mm diameter, E / s_target of about 400.
const char* kWalls =
    "walls:\n"
    "  - {name: ring, material: s, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.007}}\n"
    "  - {name: base, material: s, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
    "  - {name: plate, material: s, plane: {point: [0, 0, 0.032], normal: [0, 0, -1]}}\n";

std::string scene_with(const std::string& labtest, const std::string& walls = kWalls) {
  return "name: oed\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 2e8}, {name: s, density: 7800, youngs_modulus: 2e8}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}\n"
         "  - {materials: [g, s], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.04]}\n"
         "particles:\n"
         "  - random: {material: g, region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0058, height: 0.0296}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 180}\n" +
         walls + "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 3, global_damping: 0.1}\n" + labtest;
}

const std::string kHead = "labtest: {kind: oedometer, cylinder: ring, bottom: base, top: plate, ";

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "oed.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestOedometerScene, SectionWithDefaults) {
  const auto cfg = scene::parse_scene_text(scene_with(kHead + "plate_speed: 0.02, target_force: 80}\n"), "oed.yaml");
  ASSERT_TRUE(cfg.labtest);
  const labtest::LabtestConfig& c = *cfg.labtest;
  EXPECT_EQ(c.kind, labtest::LabtestKind::oedometer);
  EXPECT_STREQ(labtest::kind_name(c.kind), "oedometer");
  const labtest::OedometerConfig& o = c.oedometer;
  EXPECT_EQ(o.cylinder, "ring");
  EXPECT_EQ(o.bottom, "base");
  EXPECT_EQ(o.top, "plate");
  EXPECT_EQ(o.plate_speed, 0.02);
  EXPECT_EQ(o.target_force, 80);
  EXPECT_EQ(o.seating_force_fraction, 0.02);
  EXPECT_EQ(o.unload_force_fraction, 0.01);
  EXPECT_EQ(o.tangent_stress_fractions, (std::vector<double>{0.25, 0.5, 0.75}));
  EXPECT_EQ(c.inertial_number_limit, 1e-3);
}

TEST(LabtestOedometerScene, BadValuesNameFileKeyAndRange) {
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: -1, target_force: 80}\n")),
              HasSubstr("oed.yaml: labtest.plate_speed: value -1 is out of range (0, inf)"));
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02}\n")), HasSubstr("labtest.target_force"));
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80, unload_force_fraction: 0.7}\n")),
              HasSubstr("oed.yaml: labtest.unload_force_fraction: value 0.7 is out of range (0, 0.5]"));
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80, tangent_stress_fractions: [0.5, 0.3]}\n")),
              HasSubstr("labtest.tangent_stress_fractions.1: value 0.3 must be above the previous fraction"));
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80, tangent_stress_fractions: [1]}\n")),
              HasSubstr("labtest.tangent_stress_fractions.0: value 1 is out of range (0, 1)"));
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80, record_strain_interval: 0.05}\n")),
              HasSubstr("labtest.record_strain_interval: value 0.05 is out of range (0, 0.01]"));
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80, cell: x}\n")),
              HasSubstr("labtest.cell: unknown key"));
  EXPECT_THAT(load_error(scene_with("labtest: {kind: oedometer, cylinder: tube, bottom: base, top: plate, "
                                    "plate_speed: 0.02, target_force: 80}\n")),
              HasSubstr("oed.yaml: labtest.cylinder: unknown wall 'tube' (defined: 'ring', 'base', 'plate')"));
  EXPECT_THAT(load_error(scene_with("labtest: {kind: oedometer, cylinder: base, bottom: ring, top: plate, "
                                    "plate_speed: 0.02, target_force: 80}\n")),
              HasSubstr("labtest.cylinder: wall 'base' must be a cylinder"));
  const std::string tilted =
      "walls:\n"
      "  - {name: ring, material: s, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.007}}\n"
      "  - {name: base, material: s, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
      "  - {name: plate, material: s, plane: {point: [0, 0, 0.032], normal: [0, 0.1, -1]}}\n";
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80}\n", tilted)),
              HasSubstr("labtest.top: plane 'plate' must be normal to the axis of cylinder 'ring'"));
  const std::string same_side =
      "walls:\n"
      "  - {name: ring, material: s, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.007}}\n"
      "  - {name: base, material: s, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
      "  - {name: plate, material: s, plane: {point: [0, 0, 0.032], normal: [0, 0, 1]}}\n";
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80}\n", same_side)),
              HasSubstr("labtest.top: plane 'plate' must face plane 'base'"));
  const std::string moving =
      "walls:\n"
      "  - {name: ring, material: s, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.007}}\n"
      "  - {name: base, material: s, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
      "  - {name: plate, material: s, plane: {point: [0, 0, 0.032], normal: [0, 0, -1]}, motion: {velocity: [0, 0, -1]}}\n";
  EXPECT_THAT(load_error(scene_with(kHead + "plate_speed: 0.02, target_force: 80}\n", moving)),
              HasSubstr("labtest.top: wall 'plate' must have no motion"));
}

// Loading s = s0 + a e^2 (tangent 2 sqrt(a (s - s0))), unloading linear with slope mu down below
// s0, lateral = 0.45 axial: every property has a closed form.
TEST(LabtestOedometerFit, SyntheticCurveGivesItsKnownModuli) {
  const double a = 4e11, s0 = 2e4, mu = 3e8, e_peak = 0.002;
  labtest::OedometerCurve c;
  for (int i = 0; i <= 400; ++i) {
    const double e = e_peak * i / 400.0;
    c.strain.push_back(e);
    c.axial.push_back(s0 + a * e * e);
  }
  c.peak = c.strain.size() - 1;
  const double s_peak = c.axial.back();
  for (int i = 1; i <= 100; ++i) {
    const double s = s_peak - (s_peak - 0.5 * s0) * i / 100.0;
    c.strain.push_back(e_peak - (s_peak - s) / mu);
    c.axial.push_back(s);
  }
  for (double s : c.axial) c.lateral.push_back(0.45 * s);
  labtest::OedometerConfig cfg;
  const labtest::OedometerProperties p = labtest::fit_oedometer(c, cfg);
  EXPECT_DOUBLE_EQ(p.peak_stress, s_peak);
  EXPECT_NEAR(p.secant_modulus, a * e_peak, 1e-9 * a * e_peak);
  ASSERT_EQ(p.tangent_modulus.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const double s = cfg.tangent_stress_fractions[k] * s_peak;
    EXPECT_NEAR(p.tangent_stress[k], s, 1e-6 * s);
    const double exact = 2 * std::sqrt(a * (s - s0));
    EXPECT_NEAR(p.tangent_modulus[k] / exact, 1.0, 0.01) << "at " << s << " Pa";
  }
  EXPECT_NEAR(p.unloading_modulus / mu, 1.0, 1e-9);
  EXPECT_NEAR(p.unloading_secant_modulus / mu, 1.0, 1e-9);
  EXPECT_NEAR(p.k0, 0.45, 1e-12);
  const double residual = e_peak - (s_peak - s0) / mu;
  EXPECT_NEAR(p.residual_strain, residual, 1e-9);
  EXPECT_NEAR(p.recovered_strain, e_peak - residual, 1e-9);

  // A window too narrow for the rows names its key.
  cfg.modulus_window = 1e-4;
  try {
    labtest::fit_oedometer(c, cfg);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("labtest.modulus_window"));
  }
}

TEST(LabtestOedometer, LoadsToTheTargetAndUnloadsWithHysteresis) {
  const double target = 80;  // N: 520 kPa on the 7 mm radius
  const auto cfg = scene::parse_scene_text(
      scene_with(kHead + "plate_speed: 0.02, target_force: 80, record_strain_interval: 1e-4,\n"
                 "  servo: {max_speed: 0.5}, consolidation: {global_damping: 0.5, tolerance: 0.1, kinetic_ratio: 1e-2, check_interval: 2e-4}}\n"),
      "oed.yaml");
  Simulation sim(cfg);
  const double i0 = labtest::oedometer_inertial_number(sim, *cfg.labtest);
  labtest::OedometerRun run = labtest::run_oedometer(sim, *cfg.labtest);
  const labtest::OedometerResult r = labtest::analyse_oedometer(*cfg.labtest, std::move(run));
  const labtest::OedometerProperties& p = r.properties;
  RecordProperty("initial_inertial_number", std::to_string(i0));
  RecordProperty("max_inertial_number", std::to_string(r.max_inertial_number));
  RecordProperty("secant_modulus_MPa", std::to_string(p.secant_modulus * 1e-6));
  RecordProperty("unloading_modulus_MPa", std::to_string(p.unloading_modulus * 1e-6));
  RecordProperty("k0", std::to_string(p.k0));
  RecordProperty("residual_strain", std::to_string(p.residual_strain));
  RecordProperty("seating_steps", std::to_string(r.run.seating.steps));
  RecordProperty("loading_steps", std::to_string(r.run.loading_steps));
  const auto& rows = r.run.rows;
  // The seated state carries the seating load; loading stops at the target, unloading near zero.
  EXPECT_NEAR(rows.front().top_force / (0.02 * target), 1.0, 0.1);
  EXPECT_GE(r.run.peak_force, target);
  EXPECT_LT(r.run.peak_force, 1.1 * target);
  EXPECT_GT(rows[r.run.peak_row].top_force, 0.9 * target);
  EXPECT_LE(rows.back().top_force, 0.02 * target);
  EXPECT_EQ(rows.back().phase, labtest::OedometerPhase::unloading);
  // Smooth walls: the bottom carries what the plate does, up to the grains' inertia.
  EXPECT_NEAR(rows[r.run.peak_row].bottom_force / rows[r.run.peak_row].top_force, 1.0, 0.05);
  // Stiffer on unloading than the loading secant, a positive plastic strain, K0 of a sand.
  EXPECT_GT(p.secant_modulus, 0);
  for (double m : p.tangent_modulus) EXPECT_GT(m, 0);
  EXPECT_GT(p.unloading_modulus, 1.2 * p.secant_modulus);
  EXPECT_GT(p.residual_strain, 0);
  EXPECT_LT(p.residual_strain, p.peak_strain);
  EXPECT_GT(p.k0, 0.1);
  EXPECT_LT(p.k0, 1.0);
  // 20 mm/s on a sample of 7-8 diameters' height: I about 1e-3 (a fast test). The CLI's
  // pre-check, made before the seated height is known, is the same figure within a factor 2.
  EXPECT_LT(r.max_inertial_number, 2e-3);
  EXPECT_GT(i0 / r.max_inertial_number, 0.5) << i0 << " vs " << r.max_inertial_number;
  EXPECT_LT(i0 / r.max_inertial_number, 2.0) << i0 << " vs " << r.max_inertial_number;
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

TEST(LabtestOedometerCli, WritesTheCurveAndRefusesADynamicSpeed) {
  namespace fs = std::filesystem;
  std::string dir = (fs::temp_directory_path() / "soil_dem_oedometer_XXXXXX").string();
  ASSERT_NE(mkdtemp(dir.data()), nullptr);
  std::ofstream(dir + "/oed.yaml") << scene_with(
      kHead + "plate_speed: 0.02, target_force: 80, record_strain_interval: 1e-4,\n"
              "  servo: {max_speed: 0.5}, consolidation: {global_damping: 0.5, tolerance: 0.1, kinetic_ratio: 1e-2, check_interval: 2e-4}}\n");
  std::string out;
  ASSERT_EQ(run_cli("labtest oedometer " + dir + "/oed.yaml --out " + dir + "/out", out), 0) << out;
  EXPECT_THAT(out, HasSubstr("constrained modulus M: secant over the loading"));
  EXPECT_THAT(out, HasSubstr("K0 = s_lateral / s_axial while loading: 0."));
  EXPECT_THAT(out, HasSubstr("residual (plastic) strain"));
  for (const char* f : {"oedometer.csv", "oedometer_properties.csv", "oedometer.h5"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  std::ifstream csv(dir + "/out/oedometer.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "phase,displacement_m,axial_strain,top_force_N,bottom_force_N,axial_stress_Pa,lateral_stress_Pa,"
            "inertial_number,porosity,time_s");
  // 100 times the speed: I about 100 times the quasi-static figure of the run above.
  out.clear();
  EXPECT_EQ(run_cli("labtest oedometer " + dir + "/oed.yaml --set labtest.plate_speed=2 --set labtest.refuse_dynamic=true", out), 2)
      << out;
  EXPECT_THAT(out, HasSubstr("labtest.plate_speed: the loading is dynamic: inertial number"));
  EXPECT_THAT(out, HasSubstr("quasi-static below a plate speed of"));
  out.clear();
  EXPECT_EQ(run_cli("labtest triaxial " + dir + "/oed.yaml", out), 2) << out;
  EXPECT_THAT(out, HasSubstr("labtest.kind: the scene describes an oedometer test, not triaxial"));
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace soil_dem
