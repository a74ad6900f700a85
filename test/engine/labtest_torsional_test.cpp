// Dynamic torsional shear (labtest/torsional_shear.h): the section's keys and their messages, the
// loop analysis against a closed form (an ellipse of known G and D), a bonded elastic sample whose
// damping ratio is near zero, a frictional sample whose damping grows with the strain amplitude,
// bad input (frequency too high, too few grains across) naming the key, and the same through
// `soil_dem labtest torsional_shear` (files, report, refusal).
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
#include "soil_dem/labtest/torsional_results.h"
#include "soil_dem/labtest/torsional_shear.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string walls(const char* cap_height) {
  return std::string(
             "walls:\n"
             "  - {name: ring, material: m, cylinder: {axis_point: [0, 0, 0], axis_direction: [0, 0, 1], radius: 0.007}}\n"
             "  - {name: base, material: p, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
             "  - {name: cap, material: p, plane: {point: [0, 0, ") +
         cap_height + "], normal: [0, 0, -1]}}\n";
}

// 150 loose grains of 1.6-2.4 mm in a cylinder of 14 mm diameter (7 across); rough platens.
std::string frictional_scene(const std::string& labtest) {
  return "name: tor\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 1e8}, {name: p, density: 7800, youngs_modulus: 1e8},\n"
         "            {name: m, density: 7800, youngs_modulus: 1e8}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}\n"
         "  - {materials: [g, p], normal: scaled_linear, restitution: 0.3, friction: 1.5}\n"
         "  - {materials: [g, m], normal: scaled_linear, restitution: 0.3, friction: 0.0}\n"
         "domain: {min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.03]}\n"
         "particles:\n"
         "  - random: {material: g, region: {cylinder: {base_center: [0, 0, 0.0012], radius: 0.0058, height: 0.0236}},\n"
         "             grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}, count: 150}\n" +
         walls("0.0255") + "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 3, global_damping: 0.1}\n" +
         labtest;
}

// A simple cubic lattice of 4 x 4 x 5 spheres of 1 mm radius, touching and bonded (parallel
// bonds), inside the same cylinder; no friction between the grains, rough platens; an almost
// elastic restitution 0.95.
std::string bonded_scene(const std::string& labtest) {
  return "name: torb\n"
         "materials: [{name: g, density: 2650, youngs_modulus: 1e8}, {name: p, density: 7800, youngs_modulus: 1e8},\n"
         "            {name: m, density: 7800, youngs_modulus: 1e8}]\n"
         "interactions:\n"
         "  - {materials: [g, g], normal: scaled_linear, restitution: 0.95, friction: 0.0,\n"
         "     bond: {gap: 1.0e-6, normal_stiffness: 5.0e10, shear_stiffness: 2.0e10, tensile_strength: 1.0e9, shear_strength: 1.0e9}}\n"
         "  - {materials: [g, p], normal: scaled_linear, restitution: 0.95, friction: 2.0}\n"
         "  - {materials: [g, m], normal: scaled_linear, restitution: 0.95, friction: 0.0}\n"
         "domain: {min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.03]}\n"
         "particles:\n"
         "  - lattice: {material: g, region: {min: [-0.004, -0.004, 0], max: [0.004, 0.004, 0.010]},\n"
         "              radius: 0.001, spacing: 0.002}\n" +
         walls("0.0125") + "simulation: {gravity: [0, 0, 0], duration: 1, threads: 1, seed: 3, global_damping: 0.2}\n" +
         labtest;
}

const std::string kHead = "labtest: {kind: torsional_shear, cylinder: ring, bottom: base, top: cap, min_particles_across: 5, ";

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "tor.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestTorsionalScene, SectionWithDefaultsAndMessages) {
  const auto cfg = scene::parse_scene_text(
      frictional_scene(kHead + "vertical_stress: 5e4, shear_strain_amplitudes: [1e-4, 1e-3], frequency: 100}\n"), "tor.yaml");
  ASSERT_TRUE(cfg.labtest);
  const labtest::TorsionalConfig& t = cfg.labtest->torsional;
  EXPECT_EQ(cfg.labtest->kind, labtest::LabtestKind::torsional_shear);
  EXPECT_EQ(t.top, "cap");
  EXPECT_EQ(t.vertical_stress, 5e4);
  EXPECT_EQ(t.shear_strain_amplitudes, (std::vector<double>{1e-4, 1e-3}));
  EXPECT_EQ(t.cycles, 3);
  EXPECT_EQ(t.analysed_cycles, 1);
  EXPECT_EQ(t.records_per_cycle, 64);
  EXPECT_NEAR(t.radius_fraction, 2.0 / 3.0, 1e-15);
  EXPECT_EQ(t.frequency_ratio_limit, 0.1);
  const std::string ok = "shear_strain_amplitudes: [1e-4], frequency: 100";
  EXPECT_THAT(load_error(frictional_scene(kHead + "vertical_stress: 0, " + ok + "}\n")),
              HasSubstr("tor.yaml: labtest.vertical_stress: value 0 is out of range (0, inf)"));
  EXPECT_THAT(load_error(frictional_scene(kHead + "vertical_stress: -1e3, " + ok + "}\n")),
              HasSubstr("labtest.vertical_stress: value -1000 is out of range"));
  EXPECT_THAT(load_error(frictional_scene(kHead + "vertical_stress: 5e4, shear_strain_amplitudes: [1e-3, 1e-4], frequency: 100}\n")),
              HasSubstr("must be above the previous amplitude"));
  EXPECT_THAT(load_error(frictional_scene(kHead + "vertical_stress: 5e4, " + ok + ", cycles: 2, analysed_cycles: 2}\n")),
              HasSubstr("labtest.analysed_cycles: value 2 must be below cycles 2"));
  EXPECT_THAT(load_error(frictional_scene(kHead + "vertical_stress: 5e4, " + ok + ", frequency: 0}\n")),
              HasSubstr("labtest.frequency"));
  EXPECT_THAT(load_error(frictional_scene("labtest: {kind: torsional_shear, cylinder: ring, bottom: base, top: ring, "
                                         "vertical_stress: 5e4, " + ok + "}\n")),
              HasSubstr("labtest.top: wall 'ring' must be a plane"));
}

// An ellipse tau = G gamma_a sin(wt) + G eta gamma_a cos(wt) (a Kelvin-Voigt loop of loss factor
// eta) has W_D = pi G eta gamma_a^2 and, with tau_a = G gamma_a sqrt(1 + eta^2), the
// convention D = W_D / (4 pi tau_a gamma_a / 2) = eta / (2 sqrt(1 + eta^2)).
TEST(LabtestTorsionalLoop, EllipseGivesItsModulusAndDampingRatio) {
  const double g = 40e6, eta = 0.2, ga = 1e-3;
  std::vector<labtest::TorsionalRow> rows;
  const int n = 256;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < n; ++k) {
      const double wt = 2 * M_PI * (k + 0.5) / n;
      labtest::TorsionalRow r;
      r.cycle = c;
      r.shear_strain = ga * std::sin(wt);
      r.shear_stress = g * ga * (std::sin(wt) + eta * std::cos(wt));
      r.vertical_stress = 1e5;
      rows.push_back(r);
    }
  const labtest::TorsionalAmplitude a = labtest::analyse_amplitude(rows, 0, 3, 2);
  EXPECT_NEAR(a.strain_amplitude, ga, 1e-4 * ga);
  EXPECT_NEAR(a.stress_amplitude, g * ga * std::sqrt(1 + eta * eta), 1e-4 * g * ga);
  EXPECT_NEAR(a.loop_area, M_PI * g * eta * ga * ga, 1e-3 * M_PI * g * eta * ga * ga);
  EXPECT_NEAR(a.damping_ratio, eta / (2 * std::sqrt(1 + eta * eta)), 1e-3);
  EXPECT_NEAR(a.mean_vertical_stress, 1e5, 1e-6);
}

labtest::TorsionalRun run_scene(const std::string& text) {
  RunOptions o;
  o.threads = 1;
  const auto cfg = scene::parse_scene_text(text, "tor.yaml");
  Simulation sim(cfg, o);
  return labtest::run_torsional_shear(sim, *cfg.labtest);
}

// The bonded lattice without grain friction is elastic: the bonds and the platens' sticking
// contacts are springs, so the only loss is viscous (the contact dashpots of restitution 0.95,
// damping ratio zeta = 0.016 at the contact's own frequency, f_c of tens of kHz). A dashpot
// loaded at f takes zeta f / f_c of the loop, about 1e-4 at 200 Hz; the bound 0.005 leaves room
// for the loop's sampling (64 rows) and the servo's small vertical motion.
TEST(LabtestTorsional, BondedFrictionlessSampleHasNearlyNoDamping) {
  const labtest::TorsionalRun run = run_scene(bonded_scene(
      kHead + "vertical_stress: 2e4, shear_strain_amplitudes: [1e-4, 4e-4], frequency: 200, cycles: 2,\n"
              "  consolidation: {global_damping: 0.5, tolerance: 0.05, kinetic_ratio: 1e-3, check_interval: 2e-4}}\n"));
  ASSERT_EQ(run.amplitudes.size(), 2u);
  std::printf("[bonded] %s", labtest::format_torsional(run).c_str());
  for (const labtest::TorsionalAmplitude& a : run.amplitudes) {
    EXPECT_GT(a.shear_modulus, 0.0);
    EXPECT_LT(std::abs(a.damping_ratio), 0.005);
    EXPECT_NEAR(a.strain_amplitude, a.target_strain, 0.05 * a.target_strain);
    EXPECT_LT(a.frequency_ratio, 0.1);
  }
  // Elastic: the same modulus at both amplitudes, within 5 %.
  EXPECT_NEAR(run.amplitudes[1].shear_modulus, run.amplitudes[0].shear_modulus, 0.05 * run.amplitudes[0].shear_modulus);
}

// A frictional sample: at the small amplitude most contacts stick (a nearly elastic loop), at
// the large one many slide; the damping ratio grows with the amplitude and the secant modulus
// falls (Kramer 1996, ch. 6; seed 004: D from 0.06 at 0.06 % to 0.29 at 0.35 %).
TEST(LabtestTorsional, FrictionalDampingGrowsWithStrainAmplitude) {
  const labtest::TorsionalRun run = run_scene(frictional_scene(
      kHead + "vertical_stress: 5e4, shear_strain_amplitudes: [1e-4, 3e-3], frequency: 200, cycles: 2,\n"
              "  servo: {max_speed: 0.3},\n"
              "  consolidation: {friction: 0, global_damping: 0.5, tolerance: 0.05, kinetic_ratio: 1e-3, check_interval: 2e-4}}\n"));
  ASSERT_EQ(run.amplitudes.size(), 2u);
  std::printf("[frictional] %s", labtest::format_torsional(run).c_str());
  const labtest::TorsionalAmplitude& small = run.amplitudes[0];
  const labtest::TorsionalAmplitude& large = run.amplitudes[1];
  EXPECT_GT(large.damping_ratio, small.damping_ratio + 0.02);
  EXPECT_GT(large.damping_ratio, 0.05);
  EXPECT_LT(large.shear_modulus, small.shear_modulus);
  EXPECT_GT(small.damping_ratio, -0.01);
}

TEST(LabtestTorsional, DynamicFrequencyAndTooFewGrainsAcrossAreRefusedNamingTheKey) {
  const std::string amp = "vertical_stress: 5e4, shear_strain_amplitudes: [1e-4], ";
  try {
    run_scene(frictional_scene(kHead + amp + "frequency: 1e6}\n"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("labtest.frequency: 1e+06 Hz is dynamic for any sample of this cell"));
  }
  try {
    run_scene(frictional_scene(
        "labtest: {kind: torsional_shear, cylinder: ring, bottom: base, top: cap, " + amp + "frequency: 100}\n"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("labtest.min_particles_across: the cylinder is 6.99"));
    EXPECT_THAT(e.what(), HasSubstr("fewer than 8"));
  }
}

struct CliResult {
  int code = -1;
  std::string output;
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

TEST(LabtestTorsionalCli, WritesLoopsAndPrintsModulusAndDamping) {
  std::string tmpl = (fs::temp_directory_path() / "soil_dem_torsion_XXXXXX").string();
  ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
  const std::string dir = tmpl;
  std::ofstream(dir + "/tor.yaml") << bonded_scene(
      kHead + "vertical_stress: 2e4, shear_strain_amplitudes: [2e-4], frequency: 200, cycles: 2, records_per_cycle: 32,\n"
              "  consolidation: {global_damping: 0.5, tolerance: 0.05, kinetic_ratio: 1e-3, check_interval: 2e-4}}\n");
  CliResult r = run_cli("labtest torsional_shear " + dir + "/tor.yaml --out " + dir + "/out --threads 1");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("properties (torsional_shear; tau = 3 T / (2 pi R^3), gamma = theta R_eq / H)"));
  EXPECT_THAT(r.output, HasSubstr("G [MPa]"));
  for (const char* f : {"torsional_shear.csv", "torsional_shear_properties.csv", "torsional_shear.h5"})
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  std::ifstream csv(dir + "/out/torsional_shear.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "amplitude,cycle,time_s,rotation_rad,torque_Nm,shear_strain,shear_stress_Pa,vertical_stress_Pa,height_m");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 64);  // 2 cycles of 32 rows
  r = run_cli("labtest torsional_shear " + dir + "/tor.yaml --set labtest.frequency=1e6");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labtest.frequency: 1e+06 Hz is dynamic"));
  r = run_cli("labtest oedometer " + dir + "/tor.yaml");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("labtest.kind: the scene describes a torsional_shear test, not oedometer"));
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace soil_dem
