// Parallel bonds in saved beds: a cemented bed saved after N steps and reloaded continues bit for
// bit as the run of N + M steps (bond forces, breaks and released energy included), broken bonds
// stay broken, a scene that disagrees with the bed's bond parameters is refused naming the file,
// the pair and the key, and a malformed /bonds group is refused naming the file and dataset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "soil_dem/contact/bonds.h"
#include "soil_dem/sim/simulation.h"
#include "soil_dem/io/bed_file.h"
#include "soil_dem/scene/scene_loader.h"

namespace soil_dem {
namespace {

using ::testing::HasSubstr;

std::string temp_path(const std::string& name) {
  return "/tmp/soil_dem_bed_bonds_test_" + std::to_string(::getpid()) + "_" + name;
}

const std::string kBond =
    "bond: {gap: 0.001, normal_stiffness: 2e9, shear_stiffness: 1e9, tensile_strength: 2e4,"
    " shear_strength: 3e4}";

// Sand grains cemented where their surfaces are within 1 mm, dropped into a box: clusters hit the
// floor and each other, and bonds break on impact, before and after the save.
std::string cemented_head(const std::string& bond = kBond) {
  return "name: cemented\n"
         "materials: [{name: sand, density: 2650, youngs_modulus: 5e7, poisson_ratio: 0.25},\n"
         "            {name: steel, density: 7800, youngs_modulus: 2e11, poisson_ratio: 0.3}]\n"
         "interactions:\n"
         "  - {materials: [sand, sand], normal: hertz, restitution: 0.4, friction: 0.5, rolling_friction: 0.1,"
         " rolling_damping: 0.3" + (bond.empty() ? "" : ", " + bond) + "}\n"
         "  - {materials: [sand, steel], normal: hertz, restitution: 0.4, friction: 0.4}\n"
         "domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.2]}\n"
         "walls: [{name: box, material: steel, box: {min: [0, 0, 0], max: [0.06, 0.06, 0.3],"
         " faces: [xmin, xmax, ymin, ymax, zmin]}}]\n"
         "simulation: {duration: 1, threads: 1, seed: 5}\n";
}

const std::string kGenerated =
    "particles:\n"
    "  - random: {material: sand, region: {box: {min: [0, 0, 0.01], max: [0.06, 0.06, 0.07]}},"
    " grading: {uniform: {min_diameter: 0.005, max_diameter: 0.008}}, count: 250}\n";

std::string from_file(const std::string& bed) { return "particles: {from_file: " + bed + "}\n"; }

bool same_bits(const Vec3& a, const Vec3& b) {
  return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
}

bool same_bond(const Bond& a, const Bond& b) {
  return a.i == b.i && a.j == b.j && a.radius == b.radius && a.rest_distance == b.rest_distance &&
         a.kn == b.kn && a.ks == b.ks && a.tensile_strength == b.tensile_strength &&
         a.shear_strength == b.shear_strength && same_bits(a.shear_force, b.shear_force) &&
         a.twist_moment == b.twist_moment && same_bits(a.bending_moment, b.bending_moment) &&
         a.normal_force == b.normal_force && same_bits(a.normal, b.normal);
}

std::set<std::pair<ParticleIndex, ParticleIndex>> bonded_pairs(const BondSet& s) {
  std::set<std::pair<ParticleIndex, ParticleIndex>> out;
  for (const Bond& b : s.bonds) out.insert({b.i, b.j});
  return out;
}

// Time before the save (6000 steps of the former bond-blind step, 0.2 x 4.386e-5 s; the pair's
// 12-degree-of-freedom limit with the contact in parallel is 3.905e-5 s, docs/contact-models.md),
// and steps after it.
constexpr double kBefore = 0.0526;  // s
constexpr int kAfter = 3000;

TEST(BedBonds, CementedBedSaveReloadContinueIsBitIdentical) {
  const std::string bed = temp_path("continue.h5");
  Simulation original(scene::parse_scene_text(cemented_head() + kGenerated, "cemented.yaml"));
  const long created = original.bonds().created;
  ASSERT_GT(created, 100);
  original.run_until(kBefore);
  const long broken_at_save = original.bonds().broken;
  const std::size_t intact_at_save = original.bonds().bonds.size();
  ASSERT_GT(broken_at_save, 0) << "no bond broke before the save";
  ASSERT_GT(intact_at_save, 0u);
  const EnergyReport e_save = original.energies();
  original.save_bed(bed);

  Simulation reloaded(scene::parse_scene_text(cemented_head() + from_file(bed), "reloaded.yaml"));
  EXPECT_EQ(reloaded.dt(), original.dt());
  ASSERT_EQ(reloaded.bonds().bonds.size(), intact_at_save);
  EXPECT_EQ(reloaded.bonds().created, created);
  EXPECT_EQ(reloaded.bonds().broken, broken_at_save);
  EXPECT_EQ(reloaded.bonds().released_energy, original.bonds().released_energy);
  for (std::size_t k = 0; k < intact_at_save; ++k)
    ASSERT_TRUE(same_bond(reloaded.bonds().bonds[k], original.bonds().bonds[k])) << "bond " << k;
  // The reloaded run counts its dissipation from the bed, fracture included (energies()), and
  // starts from the same stored energy, bonds included.
  const EnergyReport r0 = reloaded.energies();
  EXPECT_EQ(r0.fracture_energy, 0.0);
  EXPECT_EQ(r0.elastic, e_save.elastic);
  EXPECT_EQ(r0.total(), e_save.total());

  for (int s = 0; s < kAfter; ++s) {
    original.step();
    reloaded.step();
  }
  const ParticleState& a = original.particles();
  const ParticleState& b = reloaded.particles();
  ASSERT_EQ(a.size(), b.size());
  long differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same_bits(a.position[i], b.position[i]) || !same_bits(a.velocity[i], b.velocity[i]) ||
        !same_bits(a.angular_velocity[i], b.angular_velocity[i]) || !same_bits(a.force[i], b.force[i]) ||
        !same_bits(a.torque[i], b.torque[i]))
      ++differing;
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(original.neighbors().history, reloaded.neighbors().history);
  const BondSet& ba = original.bonds();
  const BondSet& bb = reloaded.bonds();
  EXPECT_GT(ba.broken, broken_at_save) << "no bond broke after the save: the test would not see the counters";
  EXPECT_EQ(bb.broken, ba.broken);
  EXPECT_EQ(bb.created, ba.created);
  EXPECT_EQ(bb.released_energy, ba.released_energy);
  ASSERT_EQ(bb.bonds.size(), ba.bonds.size());
  for (std::size_t k = 0; k < ba.bonds.size(); ++k)
    ASSERT_TRUE(same_bond(ba.bonds[k], bb.bonds[k])) << "bond " << k;

  // State energies agree bit for bit; the cumulative terms of the reloaded run are those of the
  // original since the save: exactly for the fracture energy (one sum continued from the saved
  // bits), to rounding for the dissipation sums that restart at 0.
  const EnergyReport ea = original.energies();
  const EnergyReport eb = reloaded.energies();
  EXPECT_EQ(eb.kinetic_translational, ea.kinetic_translational);
  EXPECT_EQ(eb.kinetic_rotational, ea.kinetic_rotational);
  EXPECT_EQ(eb.gravitational, ea.gravitational);
  EXPECT_EQ(eb.elastic, ea.elastic);
  EXPECT_GT(eb.fracture_energy, 0.0);
  EXPECT_EQ(eb.fracture_energy, ba.released_energy - e_save.fracture_energy);
  EXPECT_EQ(eb.fracture_energy, ea.fracture_energy - e_save.fracture_energy);
  const double scale = e_save.gravitational;  // J, the energy the fall can release
  EXPECT_NEAR(eb.damping_dissipation, ea.damping_dissipation - e_save.damping_dissipation, 1e-10 * scale);
  EXPECT_NEAR(eb.friction_dissipation, ea.friction_dissipation - e_save.friction_dissipation, 1e-10 * scale);
  EXPECT_NEAR(eb.wall_work, ea.wall_work - e_save.wall_work, 1e-10 * scale);
  // Hence the balance of the reloaded run moves as the original's does over the same steps.
  EXPECT_NEAR(eb.balance() - r0.balance(), ea.balance() - e_save.balance(), 1e-10 * scale);
  std::printf("cemented bed: %ld bonds made, %ld broken at the save, %ld after %d more steps; fracture "
              "energy since the save %.6g J; balance drift %.3g J (original) %.3g J (reloaded) of %.6g J\n",
              created, broken_at_save, ba.broken, kAfter, eb.fracture_energy, ea.balance() - e_save.balance(),
              eb.balance() - r0.balance(), scale);
  std::remove(bed.c_str());
}

TEST(BedBonds, BrokenBondsStayBrokenAfterReload) {
  const std::string bed = temp_path("broken.h5");
  Simulation original(scene::parse_scene_text(cemented_head() + kGenerated, "cemented.yaml"));
  original.run_until(kBefore);
  ASSERT_GT(original.bonds().broken, 0);
  original.save_bed(bed);
  const io::BedData d = io::read_bed(bed);
  ASSERT_TRUE(d.has_bonds);
  EXPECT_EQ(d.bonds.bonds.size(), original.bonds().bonds.size());
  EXPECT_EQ(d.bonds.broken, original.bonds().broken);

  Simulation reloaded(scene::parse_scene_text(cemented_head() + from_file(bed), "reloaded.yaml"));
  EXPECT_EQ(bonded_pairs(reloaded.bonds()), bonded_pairs(original.bonds()));
  EXPECT_EQ(static_cast<long>(reloaded.bonds().bonds.size()) + reloaded.bonds().broken, reloaded.bonds().created)
      << "intact + broken = made (no particle left the box)";
  // What bonding afresh from the gaps would give instead: the broken pairs that still lie within
  // the gap, and every pair that came that close while falling.
  const BondSet fresh = create_bonds(reloaded.particles(), reloaded.pairs(), 1);
  EXPECT_GT(fresh.bonds.size(), reloaded.bonds().bonds.size());
  std::remove(bed.c_str());
}

// Two spheres bonded 1 mm apart, the second leaving at 1 m/s: the bond breaks within 1 ms.
std::string pair_scene(const std::string& particles) {
  return "name: pair\n"
         "materials: [{name: rock, density: 2000, youngs_modulus: 1e7, poisson_ratio: 0.3}]\n"
         "interactions:\n"
         "  - {materials: [rock, rock], normal: linear, normal_stiffness: 1e5, restitution: 1.0, bond: {gap: 0.05,"
         " normal_stiffness: 1e9, shear_stiffness: 1e9, tensile_strength: 1e5, shear_strength: 1e15}}\n"
         "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
         "simulation: {duration: 1, threads: 1, gravity: [0, 0, 0], time_step: {dt: 1e-7}}\n" +
         particles;
}

const std::string kPair =
    "particles: [{explicit: {material: rock, spheres: [{position: [0, 0, 0], radius: 0.01, fixed: true},"
    " {position: [0.021, 0, 0], radius: 0.01, velocity: [1, 0, 0]}]}}]\n";

TEST(BedBonds, AllBrokenBedReloadsWithoutBonds) {
  const std::string bed = temp_path("all_broken.h5");
  Simulation sim(scene::parse_scene_text(pair_scene(kPair), "pair.yaml"));
  ASSERT_EQ(sim.bonds().bonds.size(), 1u);
  while (sim.time() < 1e-3) sim.step();
  ASSERT_EQ(sim.bonds().broken, 1);
  ASSERT_TRUE(sim.bonds().empty());
  const double released = sim.bonds().released_energy;
  // Released: the bar spring's energy at the breaking force, (sigma_c A)^2 / (2 k_n A), to the
  // last step's increment k_n v dt of the stress.
  const double area = M_PI * 0.01 * 0.01;
  const double e_break = 1e5 * 1e5 * area / (2 * 1e9);
  EXPECT_GE(released, e_break * (1 - 1e-9));
  EXPECT_LE(released, e_break * (1 + 4 * 1e9 * 1.0 * 1e-7 / 1e5));
  sim.save_bed(bed);
  // The spheres are still within the 5 cm bond gap: bonding afresh would bond them again.
  Simulation reloaded(scene::parse_scene_text(pair_scene(from_file(bed)), "reloaded.yaml"));
  EXPECT_TRUE(reloaded.bonds().empty());
  EXPECT_EQ(reloaded.bonds().broken, 1);
  EXPECT_EQ(reloaded.bonds().created, 1);
  EXPECT_EQ(reloaded.bonds().released_energy, released);
  EXPECT_EQ(create_bonds(reloaded.particles(), reloaded.pairs(), 1).bonds.size(), 1u);
  // The kinetic energy left is the initial one less the released energy; it carries over.
  EXPECT_NEAR(reloaded.energies().kinetic(), 0.5 * reloaded.particles().mass[1] * 1.0 - released,
              1e-4 * 0.5 * reloaded.particles().mass[1]);
  std::remove(bed.c_str());
}

// A stiff bond (hard-rock, k_n 1e10 Pa/m) sets the run's step and breaks; the soft one (rock-rock,
// 1e8 Pa/m) left would allow a 10x longer step. The reloaded bed keeps the saved step (it is below
// the new critical one) and continues identically.
TEST(BedBonds, StepOfABedWhoseStiffestBondBrokeIsKept) {
  const std::string head =
      "name: chain\n"
      "materials: [{name: hard, density: 2000, youngs_modulus: 1e7, poisson_ratio: 0.3},\n"
      "            {name: rock, density: 2000, youngs_modulus: 1e7, poisson_ratio: 0.3}]\n"
      "interactions:\n"
      "  - {materials: [hard, rock], normal: linear, normal_stiffness: 1e5, restitution: 1.0, bond: {gap: 0.002,"
      " normal_stiffness: 1e10, shear_stiffness: 1e10, tensile_strength: 1e5, shear_strength: 1e15}}\n"
      "  - {materials: [rock, rock], normal: linear, normal_stiffness: 1e5, restitution: 1.0, bond: {gap: 0.002,"
      " normal_stiffness: 1e8, shear_stiffness: 1e8, tensile_strength: 1e15, shear_strength: 1e15}}\n"
      "  - {materials: [hard, hard], normal: linear, normal_stiffness: 1e5, restitution: 1.0}\n"
      "domain: {min: [-1, -1, -1], max: [1, 1, 1]}\n"
      "simulation: {duration: 1, threads: 1, gravity: [0, 0, 0]}\n";
  const std::string bed = temp_path("step.h5");
  Simulation original(scene::parse_scene_text(
      head + "particles: [{explicit: {material: hard, spheres: [{position: [0, 0, 0], radius: 0.01, fixed: true}]}},\n"
             "  {explicit: {material: rock, spheres: [{position: [0.021, 0, 0], radius: 0.01, velocity: [1, 0, 0]},"
             " {position: [0.042, 0, 0], radius: 0.01, velocity: [1, 0, 0]}]}}]\n",
      "chain.yaml"));
  ASSERT_EQ(original.bonds().bonds.size(), 2u);
  EXPECT_EQ(original.time_step().critical_source, "parallel bonds (2)");
  while (original.bonds().broken == 0) original.step();
  for (int s = 0; s < 100; ++s) original.step();
  ASSERT_EQ(original.bonds().bonds.size(), 1u);
  original.save_bed(bed);
  Simulation reloaded(scene::parse_scene_text(head + from_file(bed), "reloaded.yaml"));
  ASSERT_EQ(reloaded.bonds().bonds.size(), 1u);
  EXPECT_EQ(reloaded.particles().material[reloaded.bonds().bonds[0].i], reloaded.particles().material[reloaded.bonds().bonds[0].j]);
  // The soft bond alone: its critical step is sqrt(100) = 10 times the stiff one's, or more.
  EXPECT_GT(reloaded.time_step().critical, 5 * original.time_step().critical);
  EXPECT_EQ(reloaded.dt(), original.dt());
  for (int s = 0; s < 2000; ++s) {
    original.step();
    reloaded.step();
  }
  EXPECT_EQ(reloaded.particles().position, original.particles().position);
  EXPECT_EQ(reloaded.particles().velocity, original.particles().velocity);
  EXPECT_TRUE(same_bond(reloaded.bonds().bonds[0], original.bonds().bonds[0]));
  std::remove(bed.c_str());
}

TEST(BedBonds, BedWithoutBondsIsBondedFromGapsAndWritesNoGroup) {
  const std::string bed = temp_path("dry.h5");
  {
    Simulation dry(scene::parse_scene_text(cemented_head("") + kGenerated, "dry.yaml"));
    ASSERT_TRUE(dry.bonds().empty());
    for (int s = 0; s < 200; ++s) dry.step();
    dry.save_bed(bed);
  }
  EXPECT_FALSE(io::read_bed(bed).has_bonds);
  Simulation cemented(scene::parse_scene_text(cemented_head() + from_file(bed), "cemented.yaml"));
  const BondSet fresh = create_bonds(cemented.particles(), cemented.pairs(), 1);
  ASSERT_GT(fresh.bonds.size(), 100u);
  EXPECT_EQ(cemented.bonds().created, static_cast<long>(fresh.bonds.size()));
  EXPECT_EQ(bonded_pairs(cemented.bonds()), bonded_pairs(fresh));
  EXPECT_EQ(cemented.bonds().broken, 0);
  std::remove(bed.c_str());
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(BedBonds, SceneThatDisagreesWithTheBedsBondsIsRefused) {
  const std::string bed = temp_path("mismatch.h5");
  {
    Simulation sim(scene::parse_scene_text(cemented_head() + kGenerated, "cemented.yaml"));
    sim.save_bed(bed);
  }
  const auto load = [&](const std::string& bond) {
    return error_of([&] { Simulation s(scene::parse_scene_text(cemented_head(bond) + from_file(bed), "other.yaml")); });
  };
  const std::string prefix = "other.yaml: particles.from_file: bed '" + bed + "' bond 0 (particles ";
  const std::string none = load("");
  EXPECT_THAT(none, HasSubstr(prefix));
  EXPECT_THAT(none, HasSubstr("materials 'sand' and 'sand'): interactions [sand, sand] has no bond"));
  const std::string strength = load(
      "bond: {gap: 0.001, normal_stiffness: 2e9, shear_stiffness: 1e9, tensile_strength: 2.5e4, shear_strength: 3e4}");
  EXPECT_THAT(strength, HasSubstr(prefix));
  EXPECT_THAT(strength, HasSubstr("has tensile_strength 20000 Pa, the scene's interactions [sand, sand]"
                                  ".bond.tensile_strength is 25000 Pa"));
  EXPECT_THAT(load("bond: {gap: 0.001, normal_stiffness: 2e9, shear_stiffness: 2e9, tensile_strength: 2e4,"
                   " shear_strength: 3e4}"),
              HasSubstr("has shear_stiffness 1e+09 Pa/m, the scene's interactions [sand, sand].bond.shear_stiffness"
                        " is 2e+09 Pa/m"));
  EXPECT_THAT(load("bond: {gap: 0.001, normal_stiffness: 2e9, shear_stiffness: 1e9, tensile_strength: 2e4,"
                   " shear_strength: 3e4, radius_multiplier: 0.5}"),
              HasSubstr("has radius_multiplier 1, the scene's interactions [sand, sand].bond.radius_multiplier is 0.5"));
  // The gap only decides which pairs are bonded when bonds are made: another gap is accepted.
  EXPECT_EQ(load("bond: {gap: 0.002, normal_stiffness: 2e9, shear_stiffness: 1e9, tensile_strength: 2e4,"
                 " shear_strength: 3e4}"),
            "<no error>");
  std::remove(bed.c_str());
}

// ---- malformed /bonds ----

// Rewrites one dataset of a bed in place (same shape) or replaces it by `rows` rows.
template <class T>
void rewrite(const std::string& path, const char* name, hid_t mtype, const std::function<void(std::vector<T>&)>& edit,
             hsize_t cols = 0) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
  ASSERT_GE(ds, 0) << name;
  const hid_t space = H5Dget_space(ds);
  const hsize_t n = H5Sget_simple_extent_npoints(space);
  const hid_t ftype = H5Dget_type(ds);
  std::vector<T> v(n);
  H5Dread(ds, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(space);
  H5Dclose(ds);
  edit(v);
  H5Ldelete(file, name, H5P_DEFAULT);
  const hsize_t dims[2] = {cols ? v.size() / cols : v.size(), cols};
  const hid_t s2 = H5Screate_simple(cols ? 2 : 1, dims, nullptr);
  const hid_t d2 = H5Dcreate2(file, name, ftype, s2, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d2, 0);
  H5Dwrite(d2, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(d2);
  H5Sclose(s2);
  H5Tclose(ftype);
  H5Fclose(file);
}

class MalformedBonds : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = temp_path("malformed_base.h5");
    path_ = temp_path("malformed.h5");
    Simulation sim(scene::parse_scene_text(cemented_head() + kGenerated, "cemented.yaml"));
    ASSERT_GT(sim.bonds().bonds.size(), 10u);
    sim.save_bed(base_);
    std::filesystem::copy_file(base_, path_, std::filesystem::copy_options::overwrite_existing);
  }
  void TearDown() override {
    std::remove(base_.c_str());
    std::remove(path_.c_str());
  }
  std::string read_error() const {
    return error_of([&] { io::read_bed(path_); });
  }
  std::string base_, path_;
};

TEST_F(MalformedBonds, UntouchedCopyReads) { EXPECT_EQ(read_error(), "<no error>"); }

TEST_F(MalformedBonds, IndexOutOfRange) {
  rewrite<std::uint32_t>(path_, "bonds/j", H5T_NATIVE_UINT32, [](auto& v) { v[3] = 250; });
  EXPECT_EQ(read_error(), path_ + ": bonds/j: bond 3 refers to particle 250, the bed has 250");
  // And through a scene, which names the same.
  EXPECT_THAT(error_of([&] { Simulation s(scene::parse_scene_text(cemented_head() + from_file(path_), "s.yaml")); }),
              HasSubstr(path_ + ": bonds/j: bond 3 refers to particle 250"));
}

TEST_F(MalformedBonds, IndicesNotIncreasing) {
  std::uint32_t i2 = 0;
  rewrite<std::uint32_t>(path_, "bonds/i", H5T_NATIVE_UINT32, [&](auto& v) { i2 = v[2]; });
  rewrite<std::uint32_t>(path_, "bonds/j", H5T_NATIVE_UINT32, [&](auto& v) { v[2] = i2; });
  EXPECT_EQ(read_error(), path_ + ": bonds/j: bond 2 has i " + std::to_string(i2) + " >= j " + std::to_string(i2) +
                              " (i < j required)");
}

TEST_F(MalformedBonds, MismatchedLengths) {
  std::size_t rows = 0;
  rewrite<double>(path_, "bonds/kn", H5T_NATIVE_DOUBLE, [&](auto& v) {
    rows = v.size();
    v.pop_back();
  });
  EXPECT_EQ(read_error(), path_ + ": bonds/kn: " + std::to_string(rows - 1) + " rows, bonds/i has " +
                              std::to_string(rows));
}

TEST_F(MalformedBonds, NonFiniteValues) {
  rewrite<double>(
      path_, "bonds/shear_force", H5T_NATIVE_DOUBLE,
      [](auto& v) { v[3 * 5 + 1] = std::numeric_limits<double>::quiet_NaN(); }, 3);
  EXPECT_EQ(read_error(), path_ + ": bonds/shear_force: bond 5 is not finite");
  std::filesystem::copy_file(base_, path_, std::filesystem::copy_options::overwrite_existing);
  rewrite<double>(path_, "bonds/tensile_strength", H5T_NATIVE_DOUBLE,
                  [](auto& v) { v[7] = std::numeric_limits<double>::infinity(); });
  EXPECT_EQ(read_error(), path_ + ": bonds/tensile_strength: bond 7 is not a finite positive value");
}

TEST_F(MalformedBonds, DuplicateBond) {
  std::uint32_t i0 = 0, j0 = 0;
  rewrite<std::uint32_t>(path_, "bonds/i", H5T_NATIVE_UINT32, [&](auto& v) { i0 = v[0]; v[1] = v[0]; });
  rewrite<std::uint32_t>(path_, "bonds/j", H5T_NATIVE_UINT32, [&](auto& v) { j0 = v[0]; v[1] = v[0]; });
  EXPECT_EQ(read_error(), path_ + ": bonds/i, bonds/j: particles " + std::to_string(i0) + " and " +
                              std::to_string(j0) + " are bonded twice");
}

TEST_F(MalformedBonds, CountersThatDoNotFit) {
  const std::size_t intact = io::read_bed(path_).bonds.bonds.size();
  const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t g = H5Gopen2(file, "bonds", H5P_DEFAULT);
  ASSERT_GE(g, 0);
  ASSERT_GE(H5Adelete(g, "created"), 0);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(g, "created", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(a, 0);
  const long long one = 1;
  EXPECT_GE(H5Awrite(a, H5T_NATIVE_LLONG, &one), 0);
  H5Aclose(a);
  H5Sclose(space);
  H5Gclose(g);
  ASSERT_GE(H5Fclose(file), 0);
  EXPECT_EQ(read_error(), path_ + ": bonds: attributes created 1 and broken 0 do not fit " + std::to_string(intact) +
                              " intact bonds (created >= intact + broken, broken >= 0)");
}

TEST_F(MalformedBonds, MissingDatasetIsNamed) {
  const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  H5Ldelete(file, "bonds/normal", H5P_DEFAULT);
  H5Fclose(file);
  EXPECT_EQ(read_error(), path_ + ": not a complete bed file: dataset 'bonds/normal' is missing");
}

}  // namespace
}  // namespace soil_dem
