// Tests of the live dig session behind the ROS node: it follows commanded joint trajectories
// (the bucket pose is the forward kinematics of the commanded joints), rejects bad commands and
// keeps its motion, averages the wrench over intervals (time-weighted), keeps its clock monotonic
// across reset, and reset restores the prepared bed exactly.
#include "soil_dem/session/dig_session.h"

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/tool/tool_setup.h"

#ifndef SOIL_DEM_SOURCE_DIR
#error "SOIL_DEM_SOURCE_DIR must be defined by the build"
#endif

namespace soil_dem::session {
namespace {

using ::testing::HasSubstr;

// The small dig in a narrow, shallow bin (500 spheres, surface near z = -0.03 m, so that the lip
// still cuts into it) so that the test stays fast.
scene::SceneConfig tiny_dig() {
  return scene::load_scene_file(std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/small_dig.yaml",
                                {"particles.0.random.count=500",
                                 "particles.0.random.region.box.min=[5.0,-0.3,-0.12]",
                                 "particles.0.random.region.box.max=[6.2,0.3,0.2]",
                                 "walls.0.box.min=[5.0,-0.3,-0.12]", "walls.0.box.max=[6.2,0.3,0.5]",
                                 "deposition.max_time=0.5", "simulation.threads=1"});
}

tool::JointTrajectory scene_trajectory(const DigSession& s) {
  const scene::SceneConfig cfg = tiny_dig();
  return tool::robot_tool_trajectory(std::get<scene::RobotToolConfig>(cfg.tools.front().source), s.robot());
}

TEST(DigSession, HoldsThenFollowsACommandedTrajectory) {
  DigSession s(tiny_dig());
  const Eigen::VectorXd q0 = s.initial_position();
  s.advance_to(0.1);
  EXPECT_NEAR((s.joint_state().position - q0).norm(), 0.0, 1e-15);
  const tool::JointTrajectory jt = scene_trajectory(s);
  // Its first waypoint (time_from_start 0, the held position) is "now" and so dropped.
  EXPECT_EQ(s.command(jt, s.time()), 1u);
  const double t0 = s.time();
  s.advance_to(t0 + 1.0);
  const tool::JointState js = s.joint_state();
  const tool::Trajectory ref(jt, s.robot().joints(), tool::JointState{q0, {}, {}});
  const tool::JointState expect = ref.sample(s.time() - t0);
  EXPECT_NEAR((js.position - expect.position).norm(), 0.0, 1e-12);
  // The tool in the engine sits where forward kinematics of the commanded joints puts it.
  const Eigen::Isometry3d pose = s.robot().bucket_pose(js.position);
  EXPECT_NEAR((s.bucket_pose().matrix() - pose.matrix()).norm(), 0.0, 1e-12);
  EXPECT_THROW(s.command(tool::JointTrajectory{{"no_such_joint"}, {{1.0, {0.0}, {}, {}}}}, s.time()), Error);
  // After the rejected command the motion is still the first one.
  s.advance_to(t0 + 1.2);
  EXPECT_NEAR((s.joint_state().position - ref.sample(s.time() - t0).position).norm(), 0.0, 1e-12);
  // The scene's dig keeps within the URDF velocity limits: nothing was saturated.
  EXPECT_TRUE(s.take_limit_report().empty());
}

TEST(DigSession, WrenchAverageIsTimeWeightedAndRestarts) {
  DigSession s(tiny_dig());
  // Push the bucket into the bed so the wrench is non-zero and varies.
  s.command(scene_trajectory(s), s.time());
  s.advance_to(1.2);
  (void)s.take_wrench_average();
  Vec3 sum = Vec3::Zero();
  Vec3 sum_body = Vec3::Zero();
  Vec3 sum_origin = Vec3::Zero();
  int n = 0;
  for (; n < 50; ++n) {
    s.step();
    sum += s.current_wrench().force_world;
    sum_body += s.current_wrench().force_body;
    // About the world origin: the torque about the bucket origin plus its lever.
    const WrenchAverage now = s.current_wrench();
    EXPECT_NEAR((now.torque_world_origin -
                 (now.torque_world + s.bucket_pose().translation().cross(now.force_world))).norm(),
                0.0, 1e-9 * (1 + now.torque_world_origin.norm()));
    sum_origin += now.torque_world_origin;
  }
  const WrenchAverage avg = s.take_wrench_average();
  EXPECT_NEAR(avg.duration, n * s.dt(), 1e-12);
  EXPECT_GT(sum.norm(), 0.0);
  EXPECT_NEAR((avg.force_world - sum / n).norm(), 0.0, 1e-9 * (1 + sum.norm()));
  EXPECT_NEAR((avg.force_body - sum_body / n).norm(), 0.0, 1e-9 * (1 + sum.norm()));
  EXPECT_NEAR((avg.torque_world_origin - sum_origin / n).norm(), 0.0, 1e-9 * (1 + sum_origin.norm()));
  EXPECT_GT((avg.torque_world_origin - avg.torque_world).norm(), 1.0);  // the lever is metres
  // Without steps since the last take, the average is the current wrench.
  const WrenchAverage again = s.take_wrench_average();
  EXPECT_EQ(again.duration, 0.0);
  EXPECT_EQ(again.force_world, s.current_wrench().force_world);
}

TEST(DigSession, JointEffortsAreTheJacobianTransposeOfTheBucketWrench) {
  DigSession s(tiny_dig());
  EXPECT_EQ(s.joint_efforts(), Eigen::VectorXd::Zero(3));
  s.command(scene_trajectory(s), s.time());
  s.advance_to(1.2);
  (void)s.take_wrench_average();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(3);
  int n = 0;
  for (; n < 50; ++n) {
    s.step();
    // Each step's efforts map that step's wrench at the joints it acted at.
    const WrenchAverage w = s.current_wrench();
    const Eigen::VectorXd tau = s.robot().joint_torques(s.joint_state().position, w.force_world, w.torque_world);
    ASSERT_EQ(s.joint_efforts().size(), 3);
    EXPECT_NEAR((s.joint_efforts() - tau).norm(), 0.0, 1e-12 * (1 + tau.norm()));
    EXPECT_EQ(w.joint_efforts, s.joint_efforts());
    sum += tau;
  }
  EXPECT_GT(sum.norm(), 0.0);
  // The interval mean is the mean of the steps' torques (the arm moves, so not J^T of the mean).
  const WrenchAverage avg = s.take_wrench_average();
  ASSERT_EQ(avg.joint_efforts.size(), 3);
  EXPECT_NEAR((avg.joint_efforts - sum / n).norm(), 0.0, 1e-9 * (1 + sum.norm() / n));
  // Without steps since the last take, the efforts are the current ones.
  EXPECT_EQ(s.take_wrench_average().joint_efforts, s.joint_efforts());
}

TEST(DigSession, ResetRestoresTheBedAndKeepsTheClockMonotonic) {
  DigSession s(tiny_dig());
  const std::vector<Vec3> bed = s.simulation().particles().position;
  const std::vector<Vec3> velocity = s.simulation().particles().velocity;
  const NeighborList contacts = s.simulation().neighbors();
  ASSERT_GT(s.simulation().contact_stats().contacts, 100);
  // The scene's preparation ran (here its deposition), as the CLI runs it.
  EXPECT_THAT(s.preparation_summary(), HasSubstr("deposition: settled in"));
  EXPECT_GT(s.deposition_time(), 0.0);
  s.command(scene_trajectory(s), s.time());
  s.advance_to(1.5);
  const double before = s.time();
  EXPECT_GT(s.work(), 0.0);
  s.reset();
  EXPECT_NEAR(s.time(), before, 1e-12);
  EXPECT_EQ(s.simulation().particles().position, bed);
  EXPECT_EQ(s.simulation().particles().velocity, velocity);
  // With its contacts and their tangential springs, so the bed is the prepared one, not a copy
  // of its positions whose springs restart from zero.
  // (The tool's arrival rebuilds the list, so compare pair by pair.)
  const auto springs = [](const NeighborList& nl) {
    std::map<std::pair<std::size_t, std::size_t>, std::vector<double>> out;
    const int k = nl.history_stride;
    for (std::size_t i = 0; i + 1 < nl.start.size(); ++i)
      for (std::uint32_t e = nl.start[i]; e < nl.start[i + 1]; ++e) {
        std::vector<double> h(nl.history.begin() + e * k, nl.history.begin() + (e + 1) * k);
        if (std::any_of(h.begin(), h.end(), [](double x) { return x != 0.0; })) out[{i, nl.j[e]}] = h;
      }
    return out;
  };
  const auto before_springs = springs(contacts);
  ASSERT_GT(before_springs.size(), 100u);
  const auto after_springs = springs(s.simulation().neighbors());
  EXPECT_TRUE(after_springs == before_springs);
  EXPECT_EQ(s.work(), 0.0);
  EXPECT_NEAR((s.joint_state().position - s.initial_position()).norm(), 0.0, 1e-15);
  s.advance_to(before + 0.05);
  EXPECT_GT(s.time(), before);
}

// A cemented bed: the bucket breaks bonds, and reset brings back the prepared bonds (those the
// end of the deposition made, none broken) with their state, not the broken ones.
TEST(DigSession, ResetRestoresTheBondsOfACementedBed) {
  scene::SceneConfig cfg = tiny_dig();
  scene::BondConfig bond;
  bond.gap = 0.002;
  bond.normal_stiffness = 3e8;
  bond.shear_stiffness = 1e8;
  bond.tensile_strength = 2e4;
  bond.shear_strength = 2e4;
  for (auto& ic : cfg.interactions)
    if (ic.material_a == ic.material_b) ic.bond = bond;
  DigSession s(cfg);
  const std::vector<Bond> prepared = s.simulation().bonds().bonds;
  ASSERT_GT(prepared.size(), 100u);
  EXPECT_EQ(s.simulation().bonds().broken, 0);
  s.command(scene_trajectory(s), s.time());
  s.advance_to(1.5);
  ASSERT_GT(s.simulation().bonds().broken, 0) << "the bucket broke some bonds";
  s.reset();
  const BondSet& again = s.simulation().bonds();
  EXPECT_EQ(again.broken, 0);
  ASSERT_EQ(again.bonds.size(), prepared.size());
  for (std::size_t k = 0; k < prepared.size(); ++k) {
    ASSERT_EQ(again.bonds[k].i, prepared[k].i) << k;
    ASSERT_EQ(again.bonds[k].j, prepared[k].j) << k;
    ASSERT_EQ(again.bonds[k].shear_force, prepared[k].shear_force) << k;
    ASSERT_EQ(again.bonds[k].bending_moment, prepared[k].bending_moment) << k;
  }
}

TEST(DigSession, TimeStepCountsTheFastestBucketPointTheUrdfLimitsAllow) {
  // The bucket follows live commands: the time step is chosen for the fastest any of its points
  // can move within the URDF velocity limits, as for a moving wall of that speed.
  DigSession s(tiny_dig());
  const double reach = 1.0 + 0.01;  // m, the bucket mesh spans under 1 m about its origin
  EXPECT_GT(s.tool_speed_bound(), s.robot().max_point_speed(0.0));
  EXPECT_LT(s.tool_speed_bound(), s.robot().max_point_speed(reach) * 1.5);
  EXPECT_GE(s.simulation().time_step().velocity_scale, s.tool_speed_bound());
  // With the Hertz law the impact speed sets the step: a bucket able to move faster needs a
  // smaller one than the same bed with a still bucket.
  scene::SceneConfig hertz = tiny_dig();
  for (auto& ic : hertz.interactions) ic.normal = scene::NormalLaw::hertz;
  DigSession h(hertz);
  scene::SceneConfig still = hertz;
  still.tools.clear();
  const Simulation alone(still);
  EXPECT_LT(h.simulation().time_step().critical, alone.time_step().critical);
  EXPECT_NE(h.simulation().time_step().critical_source.find("impact speed"), std::string::npos);
}

// One waypoint 0.05 s ahead moving the boom by 0.3 rad: 6 rad/s asked where the URDF allows 0.6.
struct FastBoom {
  std::size_t boom = 0;
  double vmax = 0;
  Eigen::VectorXd q0, target;
  tool::JointTrajectory jt;
  explicit FastBoom(const DigSession& s) {
    boom = s.robot().joint_index("boom_joint");
    vmax = s.robot().joints()[boom].velocity_limit;
    q0 = target = s.initial_position();
    const Eigen::Index b = static_cast<Eigen::Index>(boom);
    target[b] += q0[b] + 0.3 <= s.robot().joints()[boom].upper ? 0.3 : -0.3;
    jt.joint_names = s.robot().joint_names();
    jt.points.push_back({0.05, std::vector<double>(target.data(), target.data() + target.size()), {}, {}});
  }
};

TEST(DigSession, CommandFasterThanTheUrdfLimitIsFollowedAtTheLimit) {
  DigSession s(tiny_dig());
  ASSERT_TRUE(s.velocity_limits_enforced());
  const FastBoom c(s);
  const Eigen::Index b = static_cast<Eigen::Index>(c.boom);
  ASSERT_DOUBLE_EQ(c.vmax, 0.6);  // urdf/excavator_plain.urdf
  s.command(c.jt, s.time());
  const double t0 = s.time();
  s.advance_to(t0 + 0.1);
  const tool::JointState js = s.joint_state();
  // The command reached its waypoint at 0.05 s; the boom moves at its limit towards it.
  EXPECT_NEAR(s.commanded_joint_state().position[b], c.target[b], 1e-12);
  EXPECT_NEAR(std::abs(js.position[b] - c.q0[b]), c.vmax * (s.time() - t0), 1e-9);
  EXPECT_NEAR(std::abs(js.velocity[b]), c.vmax, 1e-9);
  for (Eigen::Index j = 0; j < js.position.size(); ++j)
    if (j != b) EXPECT_EQ(js.position[j], c.q0[j]) << j;
  // The engine's bucket is where the followed (not the commanded) joints put it.
  EXPECT_NEAR((s.bucket_pose().matrix() - s.robot().bucket_pose(js.position).matrix()).norm(), 0.0, 1e-12);
  const std::vector<tool::JointLimitReport> r = s.take_limit_report();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].joint, "boom_joint");
  EXPECT_DOUBLE_EQ(r[0].allowed_speed, 0.6);
  EXPECT_NEAR(r[0].asked_speed, 0.3 / 0.05, 1e-6);
  EXPECT_GT(r[0].max_lag, 0.2);
  EXPECT_GT(r[0].saturated_steps, 0);
  EXPECT_TRUE(s.take_limit_report().empty());  // the report restarts
  // It catches up, then holds the commanded position.
  s.advance_to(t0 + 0.3 / c.vmax + 0.01);
  EXPECT_NEAR(s.joint_state().position[b], c.target[b], 1e-12);
  EXPECT_EQ(s.joint_state().velocity[b], 0.0);
}

TEST(DigSession, StopWhileSaturatedHoldsWhereTheArmIs) {
  DigSession s(tiny_dig());
  const FastBoom c(s);
  const Eigen::Index b = static_cast<Eigen::Index>(c.boom);
  s.command(c.jt, s.time());
  s.advance_to(s.time() + 0.1);
  const double here = s.joint_state().position[b];
  ASSERT_GT(std::abs(here - c.target[b]), 0.1);
  s.command(tool::JointTrajectory{}, s.time());
  s.advance_to(s.time() + 0.1);
  EXPECT_EQ(s.joint_state().position[b], here);
  EXPECT_EQ(s.commanded_joint_state().position[b], here);
}

TEST(DigSession, VelocityLimitsCanBeSwitchedOffForStudies) {
  DigSessionOptions o;
  o.enforce_velocity_limits = false;
  DigSession s(tiny_dig(), o);
  EXPECT_FALSE(s.velocity_limits_enforced());
  const FastBoom c(s);
  const Eigen::Index b = static_cast<Eigen::Index>(c.boom);
  s.command(c.jt, s.time());
  s.advance_to(s.time() + 0.1);
  EXPECT_NEAR(s.joint_state().position[b], c.target[b], 1e-12);  // followed exactly
  // Still said: the time step does not cover such a motion.
  const std::vector<tool::JointLimitReport> r = s.take_limit_report();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].joint, "boom_joint");
  EXPECT_NEAR(r[0].asked_speed, 6.0, 1e-6);
}

TEST(DigSession, ParticlesLeavingTheDomainAreCountedWithTheirFace) {
  // A bin without a floor and no deposition: the grains fall out through the domain's bottom
  // (z = -0.5 m) about 0.3 s in.
  scene::SceneConfig cfg = scene::load_scene_file(
      std::string(SOIL_DEM_SOURCE_DIR) + "/config/scenes/small_dig.yaml",
      {"particles.0.random.count=200", "particles.0.random.region.box.min=[5.0,-0.3,-0.12]",
       "particles.0.random.region.box.max=[6.2,0.3,0.2]", "walls.0.box.min=[5.0,-0.3,-0.12]",
       "walls.0.box.max=[6.2,0.3,0.5]", "walls.0.box.faces=[xmin,xmax,ymin,ymax]", "deposition.enabled=false",
       "simulation.threads=1"});
  DigSession s(cfg);
  s.advance_to(0.2);
  DomainExitReport r = s.take_exit_report();
  EXPECT_EQ(r.particles, 0);
  s.advance_to(0.6);
  r = s.take_exit_report();
  const long removed = s.simulation().removed_particles();
  EXPECT_GT(removed, 100);
  EXPECT_EQ(r.particles, removed);
  EXPECT_EQ(s.particles_left(), removed);
  EXPECT_EQ(r.through_face[4], removed);  // z-
  EXPECT_EQ(std::string(DomainExitReport::kFaceNames[4]), "z-");
  EXPECT_LT(r.max.z(), -0.5);
  EXPECT_GE(r.min.x(), 5.0);
  EXPECT_LE(r.max.x(), 6.2);
  EXPECT_EQ(r.clumps, 0);
  // The report restarts; the total does not.
  EXPECT_EQ(s.take_exit_report().particles, 0);
  EXPECT_EQ(s.particles_left(), removed);
}

TEST(DigSession, StartTimeFarAheadIsRejectedNamingBothTimes) {
  DigSessionOptions o;
  o.max_start_delay = 10.0;
  DigSession s(tiny_dig(), o);
  const FastBoom c(s);
  s.advance_to(0.05);
  // A controller not on sim time stamps with the wall clock.
  const double wall = 1.7e9;
  try {
    s.command(c.jt, wall);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("1700000000.000000 s"));
    char now[64];
    std::snprintf(now, sizeof now, "now, %.6f s", s.time());
    EXPECT_THAT(e.what(), HasSubstr(now));
    EXPECT_THAT(e.what(), HasSubstr("max_start_delay = 10 s"));
  }
  EXPECT_EQ(s.follower().accepted(), 0);
  // Within the bound it waits for its start; a stop is never refused for its stamp.
  EXPECT_NO_THROW(s.command(c.jt, s.time() + 9.0));
  EXPECT_NO_THROW(s.command(tool::JointTrajectory{}, wall));
  EXPECT_EQ(s.follower().accepted(), 2);
  // 0: no bound.
  o.max_start_delay = 0;
  DigSession unbounded(tiny_dig(), o);
  EXPECT_NO_THROW(unbounded.command(c.jt, wall));
}

TEST(DigSession, BedPreparationReportsItsProgressAndCanBeCancelled) {
  std::vector<PhaseProgress> seen;
  DigSessionOptions o;
  o.progress = [&](const PhaseProgress& p) {
    seen.push_back(p);
    return true;
  };
  { DigSession s(tiny_dig(), o); }
  ASSERT_GT(seen.size(), 3u);
  EXPECT_EQ(seen.front().phase, "deposition");
  EXPECT_EQ(seen.front().simulated, 0.0);
  EXPECT_EQ(seen.front().max_time, 0.5);  // tiny_dig's deposition.max_time
  EXPECT_EQ(seen.back().kinetic_threshold, 1.0e-4);
  EXPECT_GT(seen.back().simulated, seen[1].simulated);
  EXPECT_TRUE(std::isfinite(seen.back().kinetic_energy));
  EXPECT_THAT(format_progress(seen.back(), 2.0), HasSubstr("deposition: t = "));
  // A hook that says stop (Ctrl-C) ends the preparation at its next check.
  int calls = 0;
  o.progress = [&](const PhaseProgress&) { return ++calls < 3; };
  EXPECT_THROW(DigSession(tiny_dig(), o), Cancelled);
  EXPECT_EQ(calls, 3);
}

TEST(DigSession, FailedResetKeepsThePreviousRun) {
  // The session's private bed file (its name carries the process id) removed behind its back:
  // reset() fails naming it, and the run it had goes on where it was (the ROS node reports on it
  // and stops).
  const std::string prefix = "soil_dem_reset_bed_" + std::to_string(::getpid()) + "_";
  const auto own_beds = [&] {
    std::vector<std::filesystem::path> out;
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
      if (e.path().filename().string().rfind(prefix, 0) == 0) out.push_back(e.path());
    return out;
  };
  const auto before = own_beds();
  DigSession s(tiny_dig());
  std::vector<std::filesystem::path> mine;
  for (const auto& p : own_beds())
    if (std::find(before.begin(), before.end(), p) == before.end()) mine.push_back(p);
  ASSERT_EQ(mine.size(), 1u);
  s.advance_to(0.05);
  const double t = s.time();
  const long steps = s.steps();
  std::filesystem::remove(mine[0]);
  try {
    s.reset();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(mine[0].filename().string()));
  }
  EXPECT_EQ(s.time(), t);
  EXPECT_EQ(s.steps(), steps);
  EXPECT_NO_THROW(s.step());
  EXPECT_GT(s.time(), t);
}

TEST(DigSession, SceneWithoutRobotToolIsRejected) {
  scene::SceneConfig cfg = tiny_dig();
  cfg.tools.clear();
  try {
    DigSession s(cfg);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("exactly one robot tool"));
  }
}

TEST(DigSession, BadInitialJointIsNamed) {
  DigSessionOptions o;
  o.initial_joint_names = {"elbow"};
  o.initial_joint_positions = {0.0};
  try {
    DigSession s(tiny_dig(), o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("elbow"));
  }
}

}  // namespace
}  // namespace soil_dem::session
