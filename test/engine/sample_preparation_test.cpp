// Sample preparation: radius expansion reaches a target porosity for a graded sample, and the
// porosity measurement is exact for known arrangements.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/generate/sample_preparation.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

TEST(Porosity, CutSpheresCountWithTheirPartInsideTheBox) {
  ParticleState p;
  // One sphere wholly inside, one cut in half by the face x = 0, one outside.
  p.add(Vec3(0.5, 0.5, 0.5), 0.1, 1000, 0, 0);
  p.add(Vec3(0.0, 0.5, 0.5), 0.1, 1000, 0, 1);
  p.add(Vec3(2.0, 0.5, 0.5), 0.1, 1000, 0, 2);
  const double v = 4.0 / 3.0 * M_PI * 1e-3;
  const double n = porosity_in_box(p, Vec3::Zero(), Vec3::Ones(), false);
  EXPECT_NEAR(1.0 - n, 1.5 * v, 1e-3 * v);  // grid error: a fraction of a permille of a sphere
}

TEST(Porosity, ReachableRangeFollowsTheGrading) {
  // Monodisperse: phi_rcp = 0.634 exactly; a spread of sizes packs denser.
  const GradingStats mono = grading_stats({{0.01, 100}});
  EXPECT_NEAR(reachable_porosity(mono, false).min, 0.366, 1e-12);
  EXPECT_NEAR(reachable_porosity(mono, false).max, 0.445, 1e-12);
  // Uniform diameters on [a, b]: delta = (b - a) / (sqrt(12) mean), skewness 0.
  std::vector<std::pair<double, double>> uniform;
  for (int k = 0; k < 1000; ++k) uniform.emplace_back(0.004 + 0.002 * (k + 0.5) / 1000, 1.0);
  const GradingStats g = grading_stats(uniform);
  EXPECT_NEAR(g.delta, 0.002 / std::sqrt(12.0) / 0.005, 1e-6);
  EXPECT_NEAR(g.skewness, 0.0, 1e-9);
  EXPECT_NEAR(reachable_porosity(g, false).min, 1 - (0.634 + 0.0658 * g.delta), 1e-12);
}

std::string graded_box(double target) {
  return "name: expansion\n"
         "materials: [{name: sand, density: 2650, youngs_modulus: 5e7, poisson_ratio: 0.25},\n"
         "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
         "interactions:\n"
         "  - {materials: [sand, sand], normal: hertz, restitution: 0.3, friction: 0.5}\n"
         "  - {materials: [sand, steel], normal: hertz, restitution: 0.3, friction: 0.5}\n"
         "domain: {min: [-0.01, -0.01, -0.01], max: [0.05, 0.05, 0.05]}\n"
         "particles:\n"
         "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.04, 0.04, 0.04]}},"
         " grading: {sieve: [[0.003, 0], [0.004, 30], [0.006, 100]]}, solid_fraction: 0.3}\n"
         "walls: [{name: box, material: steel, box: {min: [0, 0, 0], max: [0.04, 0.04, 0.04]}}]\n"
         "simulation: {duration: 1, threads: 1, seed: 5}\n"
         "deposition: {kinetic_energy_per_particle: 1e-10, max_time: 1, check_interval: 0.01}\n"
         "preparation:\n"
         "  radius_expansion: {target_porosity: " + std::to_string(target) +
         ", region: {min: [0.006, 0.006, 0.006], max: [0.034, 0.034, 0.03]}}\n";
}

TEST(RadiusExpansion, GradedSampleReachesTheTargetPorosity) {
  const double target = 0.38;
  const auto cfg = scene::parse_scene_text(graded_box(target), "expansion.yaml");
  Simulation sim(cfg);
  const PreparationReport rep = prepare_sample(sim, cfg.preparation.radius_expansion, cfg.deposition);
  RecordProperty("expanded_porosity", std::to_string(rep.expanded_porosity));
  RecordProperty("final_porosity", std::to_string(rep.final_porosity));
  RecordProperty("stages", std::to_string(rep.stages));
  EXPECT_GT(rep.initial_porosity, 0.6);  // started loose
  EXPECT_GT(rep.radius_scale, 1.1);
  EXPECT_NEAR(rep.final_porosity, target, 0.01);
  // Settled: the scene's friction and gravity are back.
  EXPECT_EQ(sim.pairs()(0, 0).get<contact::CoulombTangential>().friction, 0.5);
  EXPECT_EQ(sim.gravity().z(), -9.81);
  EXPECT_LT(sim.energies().kinetic() / sim.particles().size(), 1e-9);
}

// Clumps grow as bodies: 3-D equant clumps expanded to a target porosity measured with their
// union volumes (overlapping members counted once), with mass and inertia following the size.
TEST(RadiusExpansion, ClumpSampleReachesTheTargetPorosity) {
  std::string text = graded_box(0.40);
  const auto from = text.find("  - random:"), to = text.find("walls:");
  text.replace(from, to - from,
               "  - clumps: {material: sand, template: equant, scale: 0.005, region: {min: [0, 0, 0],"
               " max: [0.04, 0.04, 0.04]}, count: 300}\n");
  text.replace(text.find("region: {min: [0.006"), 0, "tolerance: 0.01, ");
  const auto cfg = scene::parse_scene_text(text, "clump_expansion.yaml");
  Simulation sim(cfg);
  ASSERT_EQ(sim.clumps().size(), 300u);
  const double mass0 = sim.clumps().mass[0];
  const Vec3 inertia0 = sim.clumps().inertia[0];
  const PreparationReport rep = prepare_sample(sim, cfg.preparation.radius_expansion, cfg.deposition);
  RecordProperty("final_porosity", std::to_string(rep.final_porosity));
  RecordProperty("radius_scale", std::to_string(rep.radius_scale));
  EXPECT_GT(rep.initial_porosity, 0.7);
  EXPECT_GT(rep.radius_scale, 1.1);
  EXPECT_NEAR(rep.final_porosity, 0.40, 0.01);
  const ClumpState& c = sim.clumps();
  const double s = rep.radius_scale;
  EXPECT_NEAR(c.mass[0], mass0 * s * s * s, 1e-12 * c.mass[0]);
  EXPECT_NEAR(c.inertia[0].x(), inertia0.x() * std::pow(s, 5), 1e-12 * c.inertia[0].x());
  // The members sit rigidly on their grown bodies, with the grown radii.
  const ParticleState& p = sim.particles();
  for (std::size_t b = 0; b < c.size(); ++b)
    for (std::uint32_t k = c.member_start[b]; k < c.member_start[b + 1]; ++k)
      ASSERT_LT((p.position[c.member[k]] - (c.position[b] + c.orientation[b] * c.member_offset[k])).norm(), 1e-12);
  // The shares count each clump with its union volume.
  const std::vector<double> share = clump_solid_shares(sim);
  double counted = 0;
  for (std::uint32_t k = c.member_start[0]; k < c.member_start[1]; ++k)
    counted += share[c.member[k]] * 4.0 / 3.0 * M_PI * std::pow(p.radius[c.member[k]], 3);
  EXPECT_NEAR(counted, c.mass[0] / 2650.0, 1e-12 * counted);
}

// Planar clumps in plane strain: the porosity is an area fraction with each clump's union of
// disks counted once (union_area_xz).
TEST(RadiusExpansion, PlanarClumpSampleReachesTheTargetPorosity) {
  const std::string text =
      "name: expansion2d\n"
      "materials: [{name: sand, density: 2650, youngs_modulus: 5e7, poisson_ratio: 0.25},\n"
      "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
      "interactions:\n"
      "  - {materials: [sand, sand], normal: hertz, restitution: 0.3, friction: 0.5}\n"
      "  - {materials: [sand, steel], normal: hertz, restitution: 0.3, friction: 0.5}\n"
      "domain: {min: [-0.01, -0.05, -0.01], max: [0.07, 0.05, 0.07]}\n"
      "particles:\n"
      "  - clumps: {material: sand, template: flat, scale: 0.006, region: {min: [0, -0.01, 0],"
      " max: [0.06, 0.01, 0.06]}, count: 80}\n"
      "walls: [{name: box, material: steel, box: {min: [0, -1, 0], max: [0.06, 1, 0.06],"
      " faces: [xmin, xmax, zmin, zmax]}}]\n"
      "simulation: {duration: 1, threads: 1, seed: 5, plane_strain: true}\n"
      "deposition: {kinetic_energy_per_particle: 1e-10, max_time: 1, check_interval: 0.01}\n"
      "preparation:\n"
      "  radius_expansion: {target_porosity: 0.2, tolerance: 0.01,"
      " region: {min: [0.008, -1, 0.008], max: [0.052, 1, 0.045]}}\n";
  const auto cfg = scene::parse_scene_text(text, "clumps2d.yaml");
  Simulation sim(cfg);
  ASSERT_EQ(sim.clumps().size(), 80u);
  const PreparationReport rep = prepare_sample(sim, cfg.preparation.radius_expansion, cfg.deposition);
  RecordProperty("final_porosity", std::to_string(rep.final_porosity));
  RecordProperty("radius_scale", std::to_string(rep.radius_scale));
  EXPECT_GT(rep.initial_porosity, 0.5);
  EXPECT_NEAR(rep.final_porosity, 0.20, 0.01);
  const ParticleState& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) ASSERT_EQ(p.position[i].y(), 0.0) << i;
}

// An expansion cut short by max_time leaves the sample loose: an error naming the key and the
// porosity reached, not a bed that silently misses its target.
TEST(RadiusExpansion, MissedTargetIsAnError) {
  auto cfg = scene::parse_scene_text(graded_box(0.38), "expansion.yaml");
  cfg.preparation.radius_expansion.max_time = 0.002;
  Simulation sim(cfg);
  try {
    prepare_sample(sim, cfg.preparation.radius_expansion, cfg.deposition);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("expansion.yaml: preparation.radius_expansion.target_porosity: the prepared sample holds "
                        "porosity 0."),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("more than the tolerance 0.005 from the target 0.38: raise max_time"), std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace soil_dem

namespace soil_dem {
namespace {

// 2-D disks (cheap) deposited under gravity, with and without a temporary friction change.
std::string disk_bed(const std::string& deposition) {
  return "name: disks\n"
         "materials: [{name: grain, density: 2600, youngs_modulus: 5e7, poisson_ratio: 0.3}]\n"
         "interactions: [{materials: [grain, grain], normal: linear, normal_stiffness: 2e4, restitution: 0.3,"
         " friction: 0.5}]\n"
         "domain: {min: [-0.01, -0.05, -0.01], max: [0.31, 0.05, 1.0]}\n"
         "particles:\n"
         "  - random: {material: grain, region: {box: {min: [0, -0.01, 0], max: [0.3, 0.01, 0.9]}},\n"
         "             grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}, count: 450}\n"
         "walls:\n"
         "  - {name: box, material: grain, box: {min: [0, -1, 0], max: [0.3, 1, 2], faces: [xmin, xmax, zmin]}}\n"
         "simulation: {duration: 1, threads: 1, plane_strain: true, seed: 7}\n"
         "deposition: {kinetic_energy_per_particle: 1e-8, max_time: 3, check_interval: 0.05" + deposition + "}\n";
}

double deposited_porosity(const std::string& deposition, double* friction_after) {
  const auto cfg = scene::parse_scene_text(disk_bed(deposition), "disks.yaml");
  Simulation sim(cfg);
  sim.deposit(cfg.deposition);
  *friction_after = sim.pairs()(0, 0).get<contact::CoulombTangential>().friction;
  double top = 0;
  for (const auto& x : sim.particles().position) top = std::max(top, x.z());
  const double d = 0.012;
  return porosity_in_box(sim.particles(), Vec3(3 * d, -1, 3 * d), Vec3(0.3 - 3 * d, 1, top - 4 * d), true);
}

TEST(Deposition, LoweredFrictionGivesADenserBedAndIsRestored) {
  double mu_plain = 0, mu_lowered = 0;
  const double n_plain = deposited_porosity("", &mu_plain);
  const double n_lowered = deposited_porosity(", friction: 0", &mu_lowered);
  RecordProperty("porosity_friction_0.5", std::to_string(n_plain));
  RecordProperty("porosity_friction_0", std::to_string(n_lowered));
  EXPECT_EQ(mu_plain, 0.5);
  EXPECT_EQ(mu_lowered, 0.5);  // restored after the deposition
  // Frictionless disks pack near random close packing (porosity ~0.16), frictional ones looser.
  EXPECT_LT(n_lowered, n_plain - 0.01);
  EXPECT_LT(n_lowered, 0.18);
}

}  // namespace
}  // namespace soil_dem
