// The shallow strip footing (labtest/footing.h, seed 001): N_gamma's closed forms against their
// published tables, the ultimate-load criterion on synthetic curves, the scene section's
// messages (file, key, range; a footing too wide for its bin; the dynamic-speed refusal), and
// small plane-strain beds loaded by two footing widths: q rises from 0, and the ultimate load
// grows with B as Terzaghi's 0.5 gamma B N_gamma predicts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "soil_dem/generate/bed_preparation.h"
#include "soil_dem/labtest/bearing_capacity.h"
#include "soil_dem/labtest/footing.h"
#include "soil_dem/labtest/footing_results.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/sim/simulation.h"

#ifndef SOIL_DEM_CLI
#error "SOIL_DEM_CLI must name the built soil_dem tool"
#endif

namespace soil_dem {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;
constexpr double kRad = M_PI / 180;

// 750 discs of 8-12 mm deposited in plane strain into a bin 0.36 m wide (about 0.2 m deep): the
// bin leaves B on each side of footings up to 0.12 m.
std::string bed_scene(const std::string& labtest, const std::string& bin_faces = "[xmin, xmax, zmin]",
                      const std::string& particles = "") {
  return "name: footing\n"
         "materials:\n"
         "  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
         "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
         "interactions:\n"
         "  - {materials: [grain, grain], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5,"
         " rolling_friction: 0.1}\n"
         "  - {materials: [grain, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5}\n"
         "domain: {min: [-0.01, -0.05, -0.01], max: [0.37, 0.05, 0.8]}\n" +
         (particles.empty()
              ? std::string("particles:\n"
                            "  - random: {material: grain, region: {box: {min: [0, -0.01, 0], max: [0.36, 0.01, 0.7]}},\n"
                            "             grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}, count: 750}\n")
              : particles) +
         "walls:\n"
         "  - {name: bin, material: steel, box: {min: [0, -1, 0], max: [0.36, 1, 2], faces: " + bin_faces + "}}\n"
         "simulation: {duration: 1, plane_strain: true, seed: 3, threads: 1, global_damping: 0.1}\n"
         "deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 3, check_interval: 0.02, friction: 0.1}\n" +
         labtest;
}

const std::string kHead = "labtest: {kind: footing, bin: bin, material: steel, ";

std::string load_error(const std::string& text) {
  try {
    scene::parse_scene_text(text, "footing.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LabtestFooting, NGammaFormulasMatchTheirTables) {
  // Das, Principles of Foundation Engineering (tables of the bearing capacity factors): at
  // phi = 30 deg N_q = 18.40, N_gamma 15.67 (Meyerhof 1963), 15.07 (Hansen 1970), 22.40
  // (Vesic 1973); at 40 deg N_q = 64.20, N_gamma 93.69, 79.54, 109.41.
  EXPECT_NEAR(labtest::bearing_factor_nq(30 * kRad), 18.40, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_nq(40 * kRad), 64.20, 0.01);
  using F = labtest::NGammaFormula;
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::meyerhof, 30 * kRad), 15.67, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::hansen, 30 * kRad), 15.07, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::vesic, 30 * kRad), 22.40, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::meyerhof, 40 * kRad), 93.69, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::hansen, 40 * kRad), 79.54, 0.01);
  EXPECT_NEAR(labtest::bearing_factor_ngamma(F::vesic, 40 * kRad), 109.41, 0.01);
  // The inverse: the friction angle of an N_gamma.
  for (F f : {F::meyerhof, F::hansen, F::vesic})
    for (double phi : {10.0, 25.0, 37.5})
      EXPECT_NEAR(labtest::friction_angle_for_ngamma(f, labtest::bearing_factor_ngamma(f, phi * kRad)), phi * kRad,
                  1e-9);
}

TEST(LabtestFooting, UltimateLoadIsThePeakOrTheLoadAtTheSettlementCriterion) {
  const std::vector<double> s{0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12};
  // A peak of 100 at s/B = 0.06 and a fall of 10 %: general shear.
  const auto peak = labtest::ultimate_load(s, {0, 40, 80, 100, 95, 90, 92}, 0.05, 0.1);
  EXPECT_TRUE(peak.peak);
  EXPECT_DOUBLE_EQ(peak.q, 100);
  EXPECT_DOUBLE_EQ(peak.settlement, 0.06);
  EXPECT_EQ(peak.row, 3u);
  // A fall of 3 % only is no peak: q at s/B = 0.1 (interpolated between the rows).
  const auto none = labtest::ultimate_load(s, {0, 40, 80, 100, 97, 98, 99}, 0.05, 0.09);
  EXPECT_FALSE(none.peak);
  EXPECT_DOUBLE_EQ(none.q, 97.5);
  EXPECT_DOUBLE_EQ(none.settlement, 0.09);
  // Two peaks: the largest by default, the first on request (the first failure; after the slip
  // the footing is embedded, and what it carries then is no longer a surface footing's capacity).
  const std::vector<double> s2{0, 0.02, 0.04, 0.06, 0.08, 0.10, 0.12};
  const auto first =
      labtest::ultimate_load(s2, {0, 40, 80, 100, 90, 120, 110}, 0.05, 0.1, labtest::PeakRule::first);
  EXPECT_TRUE(first.peak);
  EXPECT_DOUBLE_EQ(first.q, 100);
  EXPECT_EQ(first.row, 3u);
  const auto largest = labtest::ultimate_load(s2, {0, 40, 80, 100, 90, 120, 110}, 0.05, 0.1);
  EXPECT_TRUE(largest.peak);
  EXPECT_DOUBLE_EQ(largest.q, 120);
  EXPECT_EQ(largest.row, 5u);
  // A dip smaller than peak_drop is not the first peak: the running maximum goes on.
  const auto small_dip =
      labtest::ultimate_load(s2, {0, 40, 80, 78, 100, 90, 95}, 0.05, 0.1, labtest::PeakRule::first);
  EXPECT_DOUBLE_EQ(small_dip.q, 100);
  // A rising curve that ends before the criterion has no ultimate load.
  try {
    labtest::ultimate_load(s, {0, 1, 2, 3, 4, 5, 6}, 0.05, 0.15);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("labtest.max_settlement: the load-settlement curve has no peak"));
  }
}

TEST(LabtestFooting, SceneSectionNamesKeyAndRange) {
  const std::string ok = kHead + "width: 0.1, speed: 0.01}\n";
  EXPECT_EQ(load_error(bed_scene(ok)), "(no error)");
  const auto cfg = scene::parse_scene_text(bed_scene(ok), "footing.yaml");
  EXPECT_EQ(cfg.labtest->kind, labtest::LabtestKind::footing);
  EXPECT_DOUBLE_EQ(cfg.labtest->footing.width, 0.1);
  EXPECT_DOUBLE_EQ(cfg.labtest->footing.max_settlement, 0.2);
  EXPECT_EQ(cfg.labtest->footing.n_gamma, labtest::NGammaFormula::meyerhof);
  EXPECT_FALSE(cfg.labtest->footing.friction_angle);
  // A third of the bin's width is allowed (0.36 m - 0.12 m, halved, is not exactly 0.12 m in binary).
  EXPECT_EQ(load_error(bed_scene(kHead + "width: 0.12, speed: 0.01}\n")), "(no error)");
  // Wider than the bin, or too close to its walls: the figures are named.
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.4, speed: 0.01}\n")),
              HasSubstr("footing.yaml: labtest.width: footing width 0.4 m leaves -0.02 m to each wall of bin 'bin'"
                        " (x from 0 to 0.36 m); at least B on each side is needed (allowed: width at most 0.12 m"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.13, speed: 0.01}\n")),
              HasSubstr("labtest.width: footing width 0.13 m leaves 0.115 m to each wall"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: -1, speed: 0.01}\n")),
              HasSubstr("footing.yaml: labtest.width: value -1 is out of range (0, inf)"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1}\n")), HasSubstr("labtest.speed"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, friction_angle: 70}\n")),
              HasSubstr("labtest.friction_angle: value 70 is out of range (0, 60)"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, max_settlement: 0.1, record_interval: 0.02}\n")),
              HasSubstr("labtest.record_interval: record_interval 0.02 gives fewer than 10 rows"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, max_settlement: 0.1, ultimate_settlement: 0.15}\n")),
              HasSubstr("labtest.ultimate_settlement: value 0.15 is out of range (0, 0.1]"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, n_gamma: terzaghi}\n")),
              HasSubstr("labtest.n_gamma"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, servo: {fraction: 0.1}}\n")),
              HasSubstr("labtest.servo: unknown key"));
  EXPECT_THAT(load_error(bed_scene(kHead + "width: 0.1, speed: 0.01, friction_angle_from: nowhere.h5}\n")),
              HasSubstr("labtest.friction_angle_from"));
  EXPECT_THAT(load_error(bed_scene("labtest: {kind: footing, bin: bin, material: rubber, width: 0.1, speed: 0.01}\n")),
              HasSubstr("labtest.material: unknown material 'rubber'"));
  EXPECT_THAT(load_error(bed_scene(ok, "[xmin, xmax, zmin, zmax]")),
              HasSubstr("labtest.bin: box 'bin' must be open at the top"));
  EXPECT_THAT(load_error(bed_scene(ok, "[xmin, zmin]")),
              HasSubstr("labtest.bin: box 'bin' must have the faces xmin, xmax, zmin"));
  std::string no_gravity = bed_scene(ok);
  no_gravity.replace(no_gravity.find("simulation: {"), 13, "simulation: {gravity: [0, 0, 0], ");
  EXPECT_THAT(load_error(no_gravity), HasSubstr("simulation.gravity: the footing test needs gravity along -z"));
  std::string undeposited = bed_scene(ok);
  undeposited.erase(undeposited.find("deposition:"), undeposited.find("labtest:") - undeposited.find("deposition:"));
  EXPECT_THAT(load_error(undeposited), HasSubstr("labtest.kind: footing needs a prepared bed"));
}


// An HDF5 file holding one double at each of `paths` (groups created on the way).
void write_doubles(const std::string& file, const std::vector<std::pair<std::string, double>>& paths) {
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  for (const auto& [path, v] : paths) {
    const hsize_t one = 1;
    const hid_t space = H5Screate_simple(1, &one, nullptr);
    const hid_t d = H5Dcreate2(f, path.c_str(), H5T_IEEE_F64LE, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v);
    H5Dclose(d);
    H5Sclose(space);
  }
  H5Pclose(lcpl);
  H5Fclose(f);
}

TEST(LabtestFooting, ComparesWithTheFrictionAngleOfABiaxialRun) {
  std::string dir = (fs::temp_directory_path() / "soil_dem_footing_phi_XXXXXX").string();
  ASSERT_NE(mkdtemp(dir.data()), nullptr);
  // The layout write_results gives a biaxial run: the envelope with two pressures or more, the
  // one test's peak angle otherwise.
  write_doubles(dir + "/two.h5", {{"fit/mohr_coulomb_peak_phi_rad", 0.6}, {"tests/0/fit/phi_peak_rad", 0.7}});
  write_doubles(dir + "/one.h5", {{"tests/0/fit/phi_peak_rad", 0.5}});
  write_doubles(dir + "/other.h5", {{"something/else", 1.0}});
  EXPECT_DOUBLE_EQ(labtest::biaxial_friction_angle(dir + "/two.h5"), 0.6);
  EXPECT_DOUBLE_EQ(labtest::biaxial_friction_angle(dir + "/one.h5"), 0.5);
  try {
    labtest::biaxial_friction_angle(dir + "/other.h5");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("labtest.friction_angle_from: " + dir + "/other.h5: not the results of"));
  }
  // A synthetic run: q_u = 0.5 gamma B N with N = Meyerhof's at 0.6 rad, a peak.
  labtest::LabtestConfig cfg;
  cfg.kind = labtest::LabtestKind::footing;
  cfg.footing.friction_angle_from = dir + "/two.h5";
  labtest::FootingRun run;
  run.width = 0.1;
  run.bed.unit_weight = 15e3;
  const double n = labtest::bearing_factor_ngamma(labtest::NGammaFormula::meyerhof, 0.6);
  const double qu = 0.5 * 15e3 * 0.1 * n;
  for (double f : {0.0, 0.5, 1.0, 0.8, 0.7}) {
    labtest::FootingRow r;
    r.relative_settlement = 0.05 * run.rows.size();
    r.pressure = f * qu;
    run.rows.push_back(r);
  }
  run.fields.resize(run.rows.size());
  const labtest::FootingResult r = labtest::analyse_footing(cfg, run);
  EXPECT_TRUE(r.ultimate.peak);
  EXPECT_NEAR(r.n_gamma, n, 1e-9 * n);
  ASSERT_TRUE(r.friction_angle);
  EXPECT_DOUBLE_EQ(*r.friction_angle, 0.6);
  EXPECT_EQ(r.friction_angle_source, dir + "/two.h5");
  EXPECT_NEAR(r.q_u_formula, qu, 1e-9 * qu);
  EXPECT_NEAR(r.back_friction_angle, 0.6, 1e-9);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

// The bed of 400 discs (8-12 mm, about 0.16 m deep in a bin 0.24 m wide) and a footing of B = 0.06 m
// (B / d = 6), every length times `scale`: with the contact stiffness times scale^2, the energy
// threshold times scale^4, times and speeds times sqrt(scale), the larger bed is the smaller one
// magnified (the same packing, the same dimensionless dynamics: gravity is the same).
std::string similar_bed(double scale) {
  auto n = [&](double v, double power = 1) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v * std::pow(scale, power));
    return std::string(buf);
  };
  return "name: similar\n"
         "materials:\n"
         "  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}\n"
         "  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}\n"
         "interactions:\n"
         "  - {materials: [grain, grain], normal: linear, normal_stiffness: " + n(4e4, 2) +
         ", restitution: 0.3, friction: 0.5, rolling_friction: 0.1}\n"
         "  - {materials: [grain, steel], normal: linear, normal_stiffness: " + n(4e4, 2) +
         ", restitution: 0.3, friction: 0.5}\n"
         "domain: {min: [" + n(-0.01) + ", " + n(-0.05) + ", " + n(-0.01) + "], max: [" + n(0.25) + ", " + n(0.05) +
         ", " + n(0.6) + "]}\n"
         "particles:\n"
         "  - random: {material: grain, region: {box: {min: [0, " + n(-0.01) + ", 0], max: [" + n(0.24) + ", " +
         n(0.01) + ", " + n(0.5) + "]}},\n"
         "             grading: {uniform: {min_diameter: " + n(0.008) + ", max_diameter: " + n(0.012) +
         "}}, count: 400}\n"
         "walls:\n"
         "  - {name: bin, material: steel, box: {min: [0, " + n(-1) + ", 0], max: [" + n(0.24) + ", " + n(1) + ", " +
         n(2) + "], faces: [xmin, xmax, zmin]}}\n"
         "simulation: {duration: 1, plane_strain: true, seed: 3, threads: 1, global_damping: 0.1}\n"
         "deposition: {kinetic_energy_per_particle: " + n(1e-7, 4) + ", max_time: " + n(3, 0.5) +
         ", check_interval: " + n(0.02, 0.5) + ", friction: 0.1}\n"
         "labtest: {kind: footing, bin: bin, material: steel, width: " + n(0.06) + ", speed: " + n(0.02, 0.5) +
         ", max_settlement: 0.15, record_interval: 0.01, friction_angle: 35}\n";
}

labtest::FootingResult run_bed(const std::string& text) {
  const auto cfg = scene::parse_scene_text(text, "similar.yaml");
  RunOptions opt;
  opt.track_dissipation = false;
  opt.tool_speed_bound = cfg.labtest->footing.speed;
  Simulation sim(cfg, opt);
  prepare_bed(sim, cfg);
  return labtest::analyse_footing(*cfg.labtest, labtest::run_footing(sim, *cfg.labtest));
}

// Mean of a field component over the cells whose centres lie in [x0, x1] x [z0, z1], by grains.
double field_mean(const labtest::DisplacementField& f, const std::vector<double>& u, double x0, double x1, double z0,
                  double z1) {
  double sum = 0;
  long n = 0;
  for (int k = 0; k < f.nz; ++k)
    for (int i = 0; i < f.nx; ++i) {
      const double x = f.x0 + (i + 0.5) * f.cell, z = f.z0 + (k + 0.5) * f.cell;
      const int c = k * f.nx + i;
      if (x < x0 || x > x1 || z < z0 || z > z1 || f.count[c] == 0) continue;
      sum += u[c] * f.count[c];
      n += f.count[c];
    }
  return n ? sum / static_cast<double>(n) : 0.0;
}

TEST(LabtestFooting, UltimateLoadGrowsAsGammaBNGammaBetweenSimilarBeds) {
  // Terzaghi's q_u = 0.5 gamma B N_gamma with N_gamma a function of the soil alone: a bed four
  // times larger in every length (B too) carries four times the pressure, so q_u(4B) / q_u(B) = 4.
  // The figure is 30 %; the similar beds meet it to within 1 %, and N_gamma is the same:
  // the engine and the test have no length scale of their own (at a fixed grain size q_u grows
  // far less than B at these B / d; docs/lab-tests.md).
  const labtest::FootingResult small = run_bed(similar_bed(1));
  const labtest::FootingResult large = run_bed(similar_bed(4));
  const double ratio = large.ultimate.q / small.ultimate.q;
  EXPECT_NEAR(ratio / 4, 1.0, 0.3);
  EXPECT_NEAR(ratio / 4, 1.0, 0.01) << small.ultimate.q << " Pa, " << large.ultimate.q << " Pa";
  EXPECT_NEAR(large.n_gamma / small.n_gamma, 1.0, 0.01);
  EXPECT_NEAR(large.run.bed.unit_weight / small.run.bed.unit_weight, 1.0, 1e-9);
  for (const labtest::FootingResult* r : {&small, &large}) {
    const auto& rows = r->run.rows;
    const double b = r->run.width;
    // Frictional discs (mu 0.5, rolling 0.1): N_gamma of a dense sand, 20 to 45 degrees by Meyerhof.
    EXPECT_GT(r->n_gamma, labtest::bearing_factor_ngamma(labtest::NGammaFormula::meyerhof, 20 * kRad));
    EXPECT_LT(r->n_gamma, labtest::bearing_factor_ngamma(labtest::NGammaFormula::meyerhof, 45 * kRad));
    // From its first contact, q rises monotonically until it
    // first carries a quarter of q_u (beyond, six grains under the footing give way in slips).
    EXPECT_EQ(rows.front().force, 0.0);
    ASSERT_GE(rows.size(), 3u);
    EXPECT_GT(rows[1].pressure, 0.0);
    for (std::size_t k = 1; k < rows.size() && rows[k - 1].pressure < 0.25 * r->ultimate.q; ++k)
      EXPECT_GT(rows[k].pressure, rows[k - 1].pressure) << "s/B = " << rows[k].relative_settlement;
    // The mechanism at q_u: the grains under the footing go down with it, those beside it are
    // pushed outward (general shear: Prandtl's wedge and the passive zones).
    const labtest::DisplacementField& f = r->run.fields.at(r->ultimate.row);
    const double xc = r->run.centre, zb = r->run.base_level;
    const double s = rows.at(r->ultimate.row).settlement;
    EXPECT_LT(field_mean(f, f.uz, xc - 0.5 * b, xc + 0.5 * b, zb - 0.5 * b, zb), -0.1 * s);
    EXPECT_GT(field_mean(f, f.ux, xc + 0.5 * b, xc + 1.5 * b, zb - 0.5 * b, zb), 0.1 * s);
    EXPECT_LT(field_mean(f, f.ux, xc - 1.5 * b, xc - 0.5 * b, zb - 0.5 * b, zb), -0.1 * s);
  }
}

TEST(LabtestFooting, StrikeOffLevelsTheBedBeforeTheFooting) {
  // labtest.strike_off: 1 on the small similar bed: the grains above one mean diameter below the
  // mean surface go, the rest settle, and the footing then meets a level bed: the new mean
  // surface lies within a grain of the strike level plus a radius, and the test runs on it.
  std::string text = similar_bed(1);
  const std::string tail = "friction_angle: 35}\n";
  ASSERT_NE(text.find(tail), std::string::npos);
  text.replace(text.find(tail), tail.size(), "friction_angle: 35, strike_off: 1}\n");
  const labtest::FootingResult plain = run_bed(similar_bed(1));
  const labtest::FootingResult struck = run_bed(text);
  const labtest::FootingBed& bed = struck.run.bed;
  const double d = bed.grains.mean_diameter;
  EXPECT_TRUE(std::isnan(plain.run.bed.strike_level));
  EXPECT_EQ(plain.run.bed.struck_off, 0);
  ASSERT_TRUE(std::isfinite(bed.strike_level));
  EXPECT_NEAR(bed.strike_level, plain.run.bed.surface - d, 0.01 * d);
  EXPECT_GT(bed.struck_off, 0);
  EXPECT_LT(bed.struck_off, 400 / 4);
  EXPECT_EQ(bed.grains.count + bed.struck_off, plain.run.bed.grains.count);
  EXPECT_NEAR(bed.surface, bed.strike_level + 0.5 * d, d);
  EXPECT_GT(bed.strike_settle_time, 0.0);
  EXPECT_GT(struck.ultimate.q, 0.0);
}

}  // namespace
}  // namespace soil_dem
