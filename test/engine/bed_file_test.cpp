// Saved beds: a bed written after N steps and loaded by another scene continues exactly as the
// run that wrote it (same bits), and bad bed references fail naming the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/bed_file.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

std::string temp_path(const std::string& name) {
  return "/tmp/soil_dem_bed_test_" + std::to_string(::getpid()) + "_" + name;
}

const std::string kHead =
    "name: bed\n"
    "materials: [{name: sand, density: 2650, youngs_modulus: 5e7, poisson_ratio: 0.25},\n"
    "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
    "interactions:\n"
    "  - {materials: [sand, sand], normal: hertz, restitution: 0.4, friction: 0.5, rolling_friction: 0.1,"
    " rolling_damping: 0.3}\n"
    "  - {materials: [sand, steel], normal: hertz, restitution: 0.4, friction: 0.4}\n"
    "domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.2]}\n"
    "walls: [{name: box, material: steel, box: {min: [0, 0, 0], max: [0.06, 0.06, 0.3],"
    " faces: [xmin, xmax, ymin, ymax, zmin]}}]\n"
    "simulation: {duration: 1, threads: 1, seed: 3}\n";

const std::string kGenerated =
    "particles:\n"
    "  - random: {material: sand, region: {box: {min: [0, 0, 0], max: [0.06, 0.06, 0.06]}},"
    " grading: {uniform: {min_diameter: 0.005, max_diameter: 0.008}}, count: 250}\n";

bool same_bits(const Vec3& a, const Vec3& b) {
  return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
}

TEST(BedFile, SaveReloadContinueIsBitIdentical) {
  const std::string bed = temp_path("continue.h5");
  Simulation original(scene::parse_scene_text(kHead + kGenerated, "bed.yaml"));
  for (int s = 0; s < 12000; ++s) original.step();  // falling and colliding: history in every slot
  ASSERT_GT(original.contact_stats().contacts, 50);
  original.save_bed(bed);
  Simulation reloaded(scene::parse_scene_text(kHead + "particles: {from_file: " + bed + "}\n", "bed.yaml"));
  EXPECT_EQ(reloaded.dt(), original.dt());
  for (int s = 0; s < 1500; ++s) {
    original.step();
    reloaded.step();
  }
  const ParticleState& a = original.particles();
  const ParticleState& b = reloaded.particles();
  ASSERT_EQ(a.size(), b.size());
  long differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!same_bits(a.position[i], b.position[i]) || !same_bits(a.velocity[i], b.velocity[i]) ||
        !same_bits(a.angular_velocity[i], b.angular_velocity[i]) || !same_bits(a.force[i], b.force[i]))
      ++differing;
  }
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(original.neighbors().history, reloaded.neighbors().history);
  EXPECT_EQ(original.neighbors().wall_history, reloaded.neighbors().wall_history);
  // The reloaded run's own bookkeeping starts at the bed: same elastic energy, same state.
  EXPECT_EQ(original.energies().elastic, reloaded.energies().elastic);
  std::remove(bed.c_str());
}

// A bed keeps its step where the scene asks for no other: a preset's or an explicit fraction's
// step is applied (it was not, and a preset on a saved bed silently ran at the bed's step), the
// same fraction as the bed's keeps the bed's step exactly, and a checkpoint resume
// (RunOptions::continue_bed_time_step) keeps the bed's whatever the scene says.
TEST(BedFile, TheScenesChosenStepWinsOverTheBedsExceptOnResume) {
  const std::string bed = temp_path("step.h5");
  Simulation original(scene::parse_scene_text(kHead + kGenerated, "bed.yaml"));
  for (int s = 0; s < 200; ++s) original.step();
  original.save_bed(bed);
  const std::string from_bed = "particles: {from_file: " + bed + "}\n";
  const auto with = [&](const std::string& simulation) {
    std::string head = kHead;
    head.replace(head.find("simulation: {"), std::string("simulation: {").size(), "simulation: {" + simulation);
    return scene::parse_scene_text(head + from_bed, "bed.yaml");
  };
  Simulation fraction(with("time_step: {fraction_of_critical: 0.1}, "));
  EXPECT_DOUBLE_EQ(fraction.dt(), 0.1 * fraction.time_step().critical);
  EXPECT_NE(fraction.dt(), original.dt());
  Simulation preset(with("preset: balanced, "));
  EXPECT_DOUBLE_EQ(preset.dt(), 0.35 * preset.time_step().critical);
  RunOptions resume;
  resume.continue_bed_time_step = true;
  Simulation resumed(with("time_step: {fraction_of_critical: 0.1}, "), resume);
  EXPECT_EQ(resumed.dt(), original.dt());
  Simulation unchosen(with(""));
  EXPECT_EQ(unchosen.dt(), original.dt());
  Simulation same(with("time_step: {fraction_of_critical: 0.2}, "));  // the bed's own (the default)
  EXPECT_EQ(same.dt(), original.dt());
  std::remove(bed.c_str());
}

TEST(BedFile, RoundTripKeepsEveryField) {
  const std::string bed = temp_path("roundtrip.h5");
  Simulation sim(scene::parse_scene_text(kHead + kGenerated, "bed.yaml"));
  for (int s = 0; s < 800; ++s) sim.step();
  sim.save_bed(bed);
  const io::BedData d = io::read_bed(bed);
  EXPECT_EQ(d.material_names, (std::vector<std::string>{"sand", "steel"}));
  EXPECT_EQ(d.wall_names, (std::vector<std::string>{"box.xmin", "box.xmax", "box.ymin", "box.ymax", "box.zmin"}));
  EXPECT_EQ(d.dt, sim.dt());
  EXPECT_EQ(d.particles.radius, sim.particles().radius);
  EXPECT_EQ(d.particles.id, sim.particles().id);
  EXPECT_EQ(d.particles.material, sim.particles().material);
  EXPECT_EQ(d.neighbors.start, sim.neighbors().start);
  EXPECT_EQ(d.neighbors.j, sim.neighbors().j);
  EXPECT_EQ(d.neighbors.history_stride, 6);  // Coulomb spring + rolling spring
  std::remove(bed.c_str());
}

std::string error_of(const std::string& text) {
  try {
    scene::parse_scene_text(text, "scene.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(BedFileKeys, MissingFileIsNamed) {
  EXPECT_THAT(error_of(kHead + "particles: {from_file: /nonexistent/bed.h5}\n"),
              HasSubstr("scene.yaml: particles.from_file: cannot open '/nonexistent/bed.h5'"));
}

TEST(BedFileKeys, FileThatIsNotABedIsNamed) {
  const std::string path = temp_path("not_a_bed.h5");
  std::ofstream(path) << "hello\n";
  EXPECT_EQ(error_of(kHead + "particles: {from_file: " + path + "}\n"),
            "scene.yaml: particles.from_file: cannot use bed: " + path + ": not a bed file (not HDF5)");
  std::remove(path.c_str());
}

TEST(BedFileKeys, UnknownKeyAndMaterialMismatch) {
  EXPECT_THAT(error_of(kHead + "particles: {from_fil: bed.h5}\n"),
              HasSubstr("scene.yaml: particles.from_file: missing required key (is 'from_fil' a misspelling?)"));
  const std::string bed = temp_path("materials.h5");
  {
    Simulation sim(scene::parse_scene_text(kHead + kGenerated, "bed.yaml"));
    sim.save_bed(bed);
  }
  std::string other = kHead;
  const std::string from = "{name: sand,";
  other.replace(other.find(from), from.size(), "{name: gravel,");
  other.replace(other.find("[sand, sand]"), 12, "[gravel, gravel]");
  other.replace(other.find("[sand, steel]"), 13, "[gravel, steel]");
  EXPECT_EQ(error_of(other + "particles: {from_file: " + bed + "}\n"),
            "scene.yaml: particles.from_file: bed material 'sand' is not defined in materials (defined: "
            "'gravel', 'steel')");
  std::remove(bed.c_str());
}

}  // namespace
}  // namespace soil_dem
