// rostest of soil_dem_node (test/ros/dig_node.test): a real master, robot_state_publisher and the
// node on a 500-sphere version of the small dig, started paused. The cases run in order on the
// one node (after checks that bad parameters stop a second node with a message naming them and
// that an engine failure inside the ~step or ~reset handler of a second node stops it with status 3,
// that SIGTERM closes a second node's log and removes its reset bed, and that Ctrl-C stops one
// during its bed preparation):
// bed visible while paused, bad commands rejected, the dig through the command topic
// (wrench, fill, joint_states and tf against the commanded trajectory, /clock), a replacement
// trajectory taking over at its start time, pause/step/resume, reset restoring the bed, a 100 Hz
// command stream above the URDF velocity limits, and SIGINT leaving a complete HDF5 log.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <geometry_msgs/WrenchStamped.h>
#include <tf2_ros/transform_listener.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <XmlRpcClient.h>
#include <diagnostic_msgs/DiagnosticArray.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <sys/types.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "soil_dem/BucketFill.h"
#include "soil_dem/DigEnergy.h"
#include "soil_dem/StepSimulation.h"
#include "soil_dem/scene/scene_loader.h"
#include "soil_dem/tool/robot_model.h"
#include "soil_dem/tool/tool_setup.h"
#include "soil_dem/tool/trajectory_follower.h"

namespace {

using soil_dem::tool::JointTrajectory;

struct Recorder {
  std::vector<sensor_msgs::JointState> joints;
  std::vector<geometry_msgs::WrenchStamped> wrench;
  std::vector<geometry_msgs::WrenchStamped> wrench_world;
  std::vector<std::string> status;  // ~status of the node under test, as received
  std::vector<soil_dem::BucketFill> fill;
  std::vector<soil_dem::DigEnergy> energy;
  std::vector<rosgraph_msgs::Log> errors;
  std::vector<rosgraph_msgs::Log> warnings;  // WARN lines of the node under test
  std::vector<rosgraph_msgs::Log> second_nodes;  // /rosout of the nodes spawn_node() starts
  long info_acceptances = 0;  // INFO or louder lines of the node about accepted commands
  std::map<std::string, std::string> diagnostics;  // the node's last status, key -> value
  sensor_msgs::PointCloud2 last_cloud;
  long clouds = 0;
  double clock = -1;
};

class DigNodeTest : public ::testing::Test {
 protected:
  template <class M, class F>
  static ros::Subscriber subscribe(const std::string& topic, uint32_t queue, F f) {
    return nh->subscribe<M>(topic, queue, boost::function<void(const boost::shared_ptr<const M>&)>(f));
  }
  static void SetUpTestSuite() {
    nh = std::make_unique<ros::NodeHandle>();
    rec = std::make_unique<Recorder>();
    subs.push_back(subscribe<sensor_msgs::JointState>("joint_states", 1000, [](const auto& m) { rec->joints.push_back(*m); }));
    subs.push_back(subscribe<geometry_msgs::WrenchStamped>("soil_dem/bucket_wrench", 1000, [](const auto& m) { rec->wrench.push_back(*m); }));
    subs.push_back(subscribe<std_msgs::String>("soil_dem/status", 100, [](const auto& m) { rec->status.push_back(m->data); }));
    subs.push_back(subscribe<geometry_msgs::WrenchStamped>("soil_dem/bucket_wrench_world", 1000, [](const auto& m) { rec->wrench_world.push_back(*m); }));
    subs.push_back(subscribe<soil_dem::BucketFill>("soil_dem/bucket_fill", 1000, [](const auto& m) { rec->fill.push_back(*m); }));
    subs.push_back(subscribe<soil_dem::DigEnergy>("soil_dem/dig_energy", 1000, [](const auto& m) { rec->energy.push_back(*m); }));
    subs.push_back(subscribe<rosgraph_msgs::Clock>("/clock", 1000, [](const auto& m) { rec->clock = m->clock.toSec(); }));
    subs.push_back(subscribe<sensor_msgs::PointCloud2>("soil_dem/particles", 2, [](const auto& m) {
      rec->last_cloud = *m;
      ++rec->clouds;
    }));
    subs.push_back(subscribe<rosgraph_msgs::Log>("/rosout", 1000, [](const auto& m) {
      if (m->level >= rosgraph_msgs::Log::ERROR && m->name == "/soil_dem") rec->errors.push_back(*m);
      if (m->level == rosgraph_msgs::Log::WARN && m->name == "/soil_dem") rec->warnings.push_back(*m);
      if (m->name.size() > 4 && m->name.compare(m->name.size() - 4, 4, "/sim") == 0) rec->second_nodes.push_back(*m);
      if (m->level >= rosgraph_msgs::Log::INFO && m->name == "/soil_dem" && m->msg.find("accepted") != std::string::npos)
        ++rec->info_acceptances;
    }));
    subs.push_back(subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 100, [](const auto& m) {
      for (const auto& st : m->status) {
        if (st.name != "/soil_dem: simulation") continue;
        rec->diagnostics.clear();
        for (const auto& kv : st.values) rec->diagnostics[kv.key] = kv.value;
      }
    }));
    command = nh->advertise<trajectory_msgs::JointTrajectory>("bucket_controller/command", 10);
    tf_buffer = std::make_unique<tf2_ros::Buffer>(ros::Duration(60.0));
    tf_listener = std::make_unique<tf2_ros::TransformListener>(*tf_buffer);

    ros::NodeHandle pnh("~");
    pnh.getParam("log_file", log_file);
    pnh.getParam("scene", scene_file);
    std::string urdf;
    nh->getParam("robot_description", urdf);
    soil_dem::tool::RobotModelOptions mo;
    mo.load_collision_mesh = false;
    model = std::make_unique<soil_dem::tool::RobotModel>(soil_dem::tool::RobotModel::from_string(urdf, "robot_description", mo));
    const soil_dem::scene::SceneConfig scene = soil_dem::scene::load_scene_file(scene_file);
    dig = soil_dem::tool::robot_tool_trajectory(std::get<soil_dem::scene::RobotToolConfig>(scene.tools.front().source), *model);
    start_q = soil_dem::tool::robot_tool_start(dig, *model);
  }
  static void TearDownTestSuite() {
    subs.clear();
    command.shutdown();
    tf_listener.reset();
    tf_buffer.reset();
    nh.reset();
  }

  static bool wait_for(const std::function<bool()>& ready, double wall_seconds) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
    while (ros::ok() && ros::WallTime::now() < end) {
      ros::spinOnce();
      if (ready()) return true;
      ros::WallDuration(0.002).sleep();
    }
    return ready();
  }
  static bool trigger(const std::string& name) {
    std_srvs::Trigger t;
    EXPECT_TRUE(ros::service::waitForService("soil_dem/" + name, ros::Duration(30.0)));
    EXPECT_TRUE(ros::service::call("soil_dem/" + name, t)) << name;
    return t.response.success;
  }
  static trajectory_msgs::JointTrajectory to_msg(const JointTrajectory& jt, double stamp) {
    trajectory_msgs::JointTrajectory m;
    m.header.stamp.fromSec(stamp);
    m.joint_names = jt.joint_names;
    for (const auto& p : jt.points) {
      trajectory_msgs::JointTrajectoryPoint q;
      q.positions = p.positions;
      q.velocities = p.velocities;
      q.accelerations = p.accelerations;
      q.time_from_start.fromSec(p.time_from_start);
      m.points.push_back(q);
    }
    return m;
  }
  // Joint states recorded at stamps in [t0, t1] must match `ref` (the same follower semantics fed
  // with the same commands) within `tol`.
  static int check_joints(const soil_dem::tool::TrajectoryFollower& ref, double t0, double t1, double tol) {
    int checked = 0;
    for (const auto& js : rec->joints) {
      const double t = js.header.stamp.toSec();
      if (t < t0 || t > t1) continue;
      const soil_dem::tool::JointState e = ref.sample(t);
      const Eigen::VectorXd q = model->joint_vector(js.name, js.position);
      EXPECT_LT((q - e.position).norm(), tol) << "t = " << t;
      ++checked;
    }
    return checked;
  }
  static double max_force(double t0, double t1) {
    double f = 0;
    for (const auto& w : rec->wrench) {
      const double t = w.header.stamp.toSec();
      if (t < t0 || t > t1) continue;
      f = std::max(f, std::hypot(w.wrench.force.x, std::hypot(w.wrench.force.y, w.wrench.force.z)));
    }
    return f;
  }
  static double last_joint_time() { return rec->joints.empty() ? -1 : rec->joints.back().header.stamp.toSec(); }
  static std::string last_status() { return rec->status.empty() ? std::string("(none)") : rec->status.back(); }
  static std::string diagnostic(const std::string& key) {
    const auto it = rec->diagnostics.find(key);
    return it == rec->diagnostics.end() ? std::string("(none)") : it->second;
  }

  static std::unique_ptr<ros::NodeHandle> nh;
  static std::unique_ptr<Recorder> rec;
  static std::vector<ros::Subscriber> subs;
  static ros::Publisher command;
  static std::unique_ptr<tf2_ros::Buffer> tf_buffer;
  static std::unique_ptr<tf2_ros::TransformListener> tf_listener;
  static std::unique_ptr<soil_dem::tool::RobotModel> model;
  static JointTrajectory dig;
  static Eigen::VectorXd start_q;
  static std::string log_file, scene_file;
  static sensor_msgs::PointCloud2 bed;
};

std::unique_ptr<ros::NodeHandle> DigNodeTest::nh;
std::unique_ptr<Recorder> DigNodeTest::rec;
std::vector<ros::Subscriber> DigNodeTest::subs;
ros::Publisher DigNodeTest::command;
std::unique_ptr<tf2_ros::Buffer> DigNodeTest::tf_buffer;
std::unique_ptr<tf2_ros::TransformListener> DigNodeTest::tf_listener;
std::unique_ptr<soil_dem::tool::RobotModel> DigNodeTest::model;
JointTrajectory DigNodeTest::dig;
Eigen::VectorXd DigNodeTest::start_q;
std::string DigNodeTest::log_file, DigNodeTest::scene_file;
sensor_msgs::PointCloud2 DigNodeTest::bed;

// A second node started with a bad parameter stops at once with a message naming it.
// The node's executable lies beside this test's (devel/lib/soil_dem/); rosrun is not used, because
// it searches the source folder too and can pick a stale or non-executable match there.
std::string node_executable() {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  std::string dir = n > 0 ? std::string(self, static_cast<std::size_t>(n)) : std::string();
  dir = dir.substr(0, dir.find_last_of('/'));
  return dir + "/soil_dem_node";
}

std::string run_node(const std::string& args, int* status) {
  const std::string cmd = node_executable() + " __name:=bad_parameters " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int st = p ? pclose(p) : -1;
  *status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

// A second node in its own namespace (no /clock, so that it does not disturb the node under
// test) on a 200-sphere bed without deposition, started paused; `overrides` are added to the
// scene overrides. Returns its pid (its output goes to `out_file`).
pid_t spawn_node(const std::string& ns, const std::string& scene, const std::vector<std::string>& overrides,
                 const std::string& out_file) {
  const std::string p = ns + "/sim/";
  XmlRpc::XmlRpcValue list;
  std::vector<std::string> all = {"particles.0.random.count=200",
                                  "particles.0.random.region.box.min=[5.0,-0.3,-0.12]",
                                  "particles.0.random.region.box.max=[6.2,0.3,0.2]",
                                  "walls.0.box.min=[5.0,-0.3,-0.12]",
                                  "walls.0.box.max=[6.2,0.3,0.5]",
                                  "deposition.enabled=false"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  for (std::size_t k = 0; k < all.size(); ++k) list[static_cast<int>(k)] = all[k];
  ros::param::set(p + "scene", scene);
  ros::param::set(p + "scene_overrides", list);
  ros::param::set(p + "start_paused", true);
  ros::param::set(p + "publish_clock", false);
  ros::param::set(p + "viz_rate", 0.0);
  ros::param::set(p + "real_time_factor", 0.0);
  ros::param::set(p + "threads", 1);
  const pid_t pid = fork();
  if (pid == 0) {
    // As from a shell: this test process's signal mask and dispositions are not the node's.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    const std::string cmd = "exec " + node_executable() + " __ns:=" + ns + " __name:=sim > " + out_file + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Waits (wall time) for `pid` to exit; its exit status, or -1 when it did not exit in time.
int wait_exit(pid_t pid, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  int st = 0;
  while (ros::WallTime::now() < end) {
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    ros::WallDuration(0.02).sleep();
  }
  kill(pid, SIGKILL);
  waitpid(pid, &st, 0);
  return -1;
}

std::string read_all(const std::string& path) {
  std::string out;
  FILE* f = std::fopen(path.c_str(), "r");
  char buf[4096];
  for (std::size_t n; f && (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, n);
  if (f) std::fclose(f);
  return out;
}

TEST_F(DigNodeTest, BadParametersAreFatalAndNamed) {
  int status = 0;
  std::string out = run_node("_scene:=" + scene_file + " _wrench_rate:=-5", &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("/bad_parameters/wrench_rate"), std::string::npos) << out;
  EXPECT_NE(out.find("out of range"), std::string::npos) << out;
  ros::param::del("/bad_parameters");
  out = run_node("_scene:=" + scene_file + " _wrench_rat:=5", &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("wrench_rat: unknown parameter"), std::string::npos) << out;
  ros::param::del("/bad_parameters");
  out = run_node("_scene:=/no/such/scene.yaml", &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("/no/such/scene.yaml"), std::string::npos) << out;
  ros::param::del("/bad_parameters");
  out = run_node("_scene:=" + scene_file + " _preset:=fastest", &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("/bad_parameters/preset: 'fastest' is not a preset (allowed: accurate, balanced, interactive,"
                     " none)"),
            std::string::npos)
      << out;
  ros::param::del("/bad_parameters");
}

// An engine failure inside the ~step handler stops the node (exit status 3), as it does while
// running, instead of being swallowed by roscpp: a time step 20 times the critical one blows up
// within a few steps.
TEST_F(DigNodeTest, EngineFailureInStepServiceStopsTheNode) {
  const std::string out = "/tmp/soil_dem_rostest_step_failure_" + std::to_string(getpid()) + ".txt";
  const pid_t pid =
      spawn_node("/step_failure", scene_file, {"simulation.time_step={dt: 0.01, allow_unstable: true}"}, out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(ros::service::waitForService("/step_failure/sim/step", ros::Duration(120.0))) << read_all(out);
  soil_dem::StepSimulation s;
  s.request.steps = 50;
  ASSERT_TRUE(ros::service::call("/step_failure/sim/step", s));
  EXPECT_FALSE(s.response.success);
  // dt 20x the critical step: a guard stops it (the runaway overlap fires first, else the blow-up).
  EXPECT_TRUE(s.response.message.find("runaway overlap") != std::string::npos ||
              s.response.message.find("blow-up") != std::string::npos)
      << s.response.message;
  EXPECT_EQ(wait_exit(pid, 60.0), 3) << read_all(out);
  EXPECT_NE(read_all(out).find("the simulation stopped"), std::string::npos) << read_all(out);
  std::remove(out.c_str());
  ros::param::del("/step_failure");
}

// The same for ~reset: the private bed file it reloads is removed behind the node's back.
TEST_F(DigNodeTest, EngineFailureInResetServiceStopsTheNode) {
  const std::string out = "/tmp/soil_dem_rostest_reset_failure_" + std::to_string(getpid()) + ".txt";
  const pid_t pid = spawn_node("/reset_failure", scene_file, {}, out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(ros::service::waitForService("/reset_failure/sim/reset", ros::Duration(120.0))) << read_all(out);
  const std::string bed = (std::filesystem::temp_directory_path() /
                           ("soil_dem_reset_bed_" + std::to_string(pid) + "_0.h5")).string();
  ASSERT_EQ(std::remove(bed.c_str()), 0) << bed;
  std_srvs::Trigger t;
  ASSERT_TRUE(ros::service::call("/reset_failure/sim/reset", t));
  EXPECT_FALSE(t.response.success);
  EXPECT_NE(t.response.message.find(bed), std::string::npos) << t.response.message;
  EXPECT_EQ(wait_exit(pid, 60.0), 3) << read_all(out);
  std::remove(out.c_str());
  ros::param::del("/reset_failure");
}

// SIGTERM (roslaunch's escalation, docker, systemd) ends the node as Ctrl-C does: exit status 0,
// the log closed (its run attributes are written at the close) and the private reset bed removed.
TEST_F(DigNodeTest, SigtermClosesTheLogAndRemovesTheResetBed) {
  const std::string out = "/tmp/soil_dem_rostest_sigterm_" + std::to_string(getpid()) + ".txt";
  const std::string log = "/tmp/soil_dem_rostest_sigterm_" + std::to_string(getpid()) + ".h5";
  ros::param::set("/sigterm/sim/log_file", log);
  const pid_t pid = spawn_node("/sigterm", scene_file, {}, out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(ros::service::waitForService("/sigterm/sim/step", ros::Duration(120.0))) << read_all(out);
  soil_dem::StepSimulation s;
  s.request.steps = 20;
  ASSERT_TRUE(ros::service::call("/sigterm/sim/step", s));
  const std::string bed = (std::filesystem::temp_directory_path() /
                           ("soil_dem_reset_bed_" + std::to_string(pid) + "_0.h5")).string();
  EXPECT_TRUE(std::filesystem::exists(bed)) << bed;
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  EXPECT_EQ(wait_exit(pid, 60.0), 0) << read_all(out);
  EXPECT_FALSE(std::filesystem::exists(bed)) << bed;
  const hid_t f = H5Fopen(log.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << log;
  EXPECT_GT(H5Aexists_by_name(f, "/log", "run_wall_time_s", H5P_DEFAULT), 0);
  H5Fclose(f);
  std::remove(log.c_str());
  std::remove((log.substr(0, log.size() - 3) + ".xmf").c_str());
  std::remove(out.c_str());
  ros::param::del("/sigterm");
}

// Ctrl-C while the bed is being prepared (a deposition that would run for a simulated minute)
// stops the node within seconds, with exit status 0.
TEST_F(DigNodeTest, SigintDuringBedPreparationStopsPromptly) {
  const std::string out = "/tmp/soil_dem_rostest_prep_sigint_" + std::to_string(getpid()) + ".txt";
  // Its ~status says "preparing" from before the preparation starts (latched).
  std::vector<std::string> status;
  ros::Subscriber status_sub = subscribe<std_msgs::String>("/prep_sigint/sim/status", 10,
                                                           [&](const auto& m) { status.push_back(m->data); });
  const pid_t pid = spawn_node(
      "/prep_sigint", scene_file,
      {"deposition.enabled=true", "deposition.max_time=60", "deposition.kinetic_energy_per_particle=1e-30"}, out);
  ASSERT_GT(pid, 0);
  // The node reports the deposition as it starts (on /rosout: its stdout is a buffered file).
  const bool started = wait_for(
      [] {
        for (const auto& m : rec->second_nodes)
          if (m.name == "/prep_sigint/sim" && m.msg.find("preparing the bed: deposition") != std::string::npos)
            return true;
        return false;
      },
      60.0);
  ASSERT_TRUE(started) << read_all(out);
  ASSERT_TRUE(wait_for([&] { return !status.empty(); }, 30.0));
  EXPECT_EQ(status.front(), "preparing");
  ros::WallDuration(0.5).sleep();
  const std::string signals = read_all("/proc/" + std::to_string(pid) + "/status");  // for a failure
  const ros::WallTime sent = ros::WallTime::now();
  ASSERT_EQ(kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_exit(pid, 20.0), 0) << read_all(out) << signals;
  EXPECT_LT((ros::WallTime::now() - sent).toSec(), 10.0);
  EXPECT_NE(read_all(out).find("shut down during the bed preparation"), std::string::npos) << read_all(out);
  std::remove(out.c_str());
  ros::param::del("/prep_sigint");
}

TEST_F(DigNodeTest, PausedAtStartWithTheBedVisible) {
  ASSERT_TRUE(wait_for([] { return rec->clouds > 0 && !rec->joints.empty() && rec->clock >= 0; }, 240.0))
      << "no particles / joint_states / clock from soil_dem_node";
  bed = rec->last_cloud;
  // ~status is latched: a subscriber that came before the bed was prepared saw "preparing"; one
  // that comes now sees "ready" (prepared, paused before the first step).
  ASSERT_TRUE(wait_for([] { return last_status() == "ready"; }, 30.0)) << last_status();
  EXPECT_EQ(rec->status.front() == "preparing" || rec->status.front() == "ready", true) << rec->status.front();
  EXPECT_EQ(bed.width, 1000u);  // the bed of dig_node.test
  EXPECT_EQ(bed.fields.size(), 5u);
  EXPECT_EQ(bed.fields[3].name, "radius");
  const double c0 = rec->clock;
  ros::WallDuration(0.3).sleep();
  ros::spinOnce();
  EXPECT_EQ(rec->clock, c0) << "the clock runs while paused";
  const Eigen::VectorXd q = model->joint_vector(rec->joints.back().name, rec->joints.back().position);
  EXPECT_LT((q - start_q).norm(), 1e-12);
  // tf while paused at t = 0 (the paused node repeats joint_states stamped 0, and
  // robot_state_publisher must still have published the arm): rviz shows the robot before the run.
  // (Polled in wall time: a tf timeout runs on the simulated clock, which stands still here.)
  ASSERT_TRUE(wait_for([] { return tf_buffer->canTransform(model->base_link(), model->bucket_link(), ros::Time(0)); },
                       10.0))
      << "no tf base -> bucket while paused at t = 0";
  geometry_msgs::TransformStamped tf;
  ASSERT_NO_THROW(tf = tf_buffer->lookupTransform(model->base_link(), model->bucket_link(), ros::Time(0)));
  const Eigen::Isometry3d pose = model->bucket_pose(start_q);
  EXPECT_NEAR(tf.transform.translation.x, pose.translation().x(), 1e-6);
  EXPECT_NEAR(tf.transform.translation.z, pose.translation().z(), 1e-6);
}

TEST_F(DigNodeTest, BadTrajectoriesAreRejectedAndTheNodeKeepsRunning) {
  ASSERT_TRUE(trigger("resume"));
  EXPECT_TRUE(wait_for([] { return last_status() == "running"; }, 10.0)) << last_status();
  ASSERT_TRUE(wait_for([] { return command.getNumSubscribers() > 0 && rec->clock > 0.05; }, 60.0));
  JointTrajectory unknown = dig;
  unknown.joint_names[0] = "no_such_joint";
  JointTrajectory nan = dig;
  nan.points[2].positions[1] = std::numeric_limits<double>::quiet_NaN();
  JointTrajectory order = dig;
  order.points[3].time_from_start = order.points[2].time_from_start;
  const std::size_t before = rec->errors.size();
  command.publish(to_msg(unknown, 0.0));
  command.publish(to_msg(nan, 0.0));
  command.publish(to_msg(order, 0.0));
  ASSERT_TRUE(wait_for([&] { return rec->errors.size() >= before + 3; }, 60.0)) << "expected three logged errors";
  EXPECT_NE(rec->errors[before].msg.find("no_such_joint"), std::string::npos) << rec->errors[before].msg;
  EXPECT_NE(rec->errors[before + 1].msg.find("rejected"), std::string::npos) << rec->errors[before + 1].msg;
  EXPECT_NE(rec->errors[before + 2].msg.find("increas"), std::string::npos) << rec->errors[before + 2].msg;
  // The same fault again at a controller's rate: counted, logged once per cause and second.
  for (int k = 0; k < 5; ++k) command.publish(to_msg(unknown, 0.0));
  ASSERT_TRUE(wait_for([] { return diagnostic("trajectories rejected") == "8"; }, 30.0))
      << "rejections in /diagnostics: " << diagnostic("trajectories rejected");
  EXPECT_EQ(diagnostic("trajectories accepted"), "0");
  EXPECT_NE(diagnostic("last rejection").find("no_such_joint"), std::string::npos) << diagnostic("last rejection");
  // The five arrive within milliseconds: at most the first of them is logged (when the first
  // unknown-joint report is over a second old).
  ros::WallDuration(0.5).sleep();
  ros::spinOnce();
  EXPECT_LE(rec->errors.size(), before + 4) << rec->errors.back().msg;
  // Still running, still holding the start position.
  const double c = rec->clock;
  ASSERT_TRUE(wait_for([&] { return rec->clock > c + 0.05; }, 60.0));
  const Eigen::VectorXd q = model->joint_vector(rec->joints.back().name, rec->joints.back().position);
  EXPECT_LT((q - start_q).norm(), 1e-12);
}

TEST_F(DigNodeTest, DigThroughTheCommandTopic) {
  ros::spinOnce();
  const double stamp = rec->clock + 0.3;  // a start time in the future: the activation is exact
  soil_dem::tool::TrajectoryFollower ref(model->joints(), start_q);
  ref.command(dig, stamp, stamp - 0.3);
  rec->wrench.clear();
  rec->wrench_world.clear();
  rec->fill.clear();
  command.publish(to_msg(dig, stamp));
  const double end = stamp + dig.points.back().time_from_start;
  ASSERT_TRUE(wait_for([&] { return rec->clock > end + 0.3; }, 480.0)) << "the dig did not finish in time";
  ros::spinOnce();

  // joint_states follow the commanded trajectory.
  EXPECT_GT(check_joints(ref, stamp - 0.2, end + 0.3, 1e-9), 200);
  // tf (robot_state_publisher from joint_states) gives the bucket pose of forward kinematics.
  // tf at the stamp of a joint state. robot_state_publisher throttles to its publish_frequency,
  // so that stamp may fall between two of its transforms and tf interpolates: over 20 ms of a
  // bucket moving at ~0.5 m/s on a curved path that is a few micrometres, while a wrong joint,
  // sign or frame would be off by centimetres.
  ros::Time probe;
  for (const auto& js : rec->joints)
    if (js.header.stamp.toSec() >= stamp + 2.0) {
      probe = js.header.stamp;
      break;
    }
  ASSERT_FALSE(probe.isZero());
  geometry_msgs::TransformStamped tf;
  ASSERT_NO_THROW(tf = tf_buffer->lookupTransform(model->base_link(), model->bucket_link(), probe, ros::Duration(5.0)));
  const Eigen::Isometry3d pose = model->bucket_pose(ref.sample(probe.toSec()).position);
  EXPECT_NEAR(tf.transform.translation.x, pose.translation().x(), 1e-4);
  EXPECT_NEAR(tf.transform.translation.y, pose.translation().y(), 1e-4);
  EXPECT_NEAR(tf.transform.translation.z, pose.translation().z(), 1e-4);
  const Eigen::Quaterniond q(pose.linear());
  EXPECT_NEAR(std::abs(tf.transform.rotation.w * q.w() + tf.transform.rotation.x * q.x() +
                       tf.transform.rotation.y * q.y() + tf.transform.rotation.z * q.z()),
              1.0, 1e-8);

  // Wrench: zero in the air (before the lip reaches the bed, about 0.8 s in), rising in the soil.
  EXPECT_LT(max_force(stamp - 0.3, stamp + 0.5), 1.0);
  const double in_soil = max_force(stamp + 1.0, stamp + 4.5);
  EXPECT_GT(in_soil, 50.0);
  // Convention: the soil's load on the bucket (no weight: zero in the air, above). Digging down
  // into the bed (1 to 2 s in) the soil pushes the bucket up: world +z, while the bed is
  // symmetric about the arm plane (x-z), so the mean out-of-plane force is small.
  double fz = 0, fy = 0;
  int in_window = 0;
  for (const auto& w : rec->wrench_world) {
    const double t = w.header.stamp.toSec();
    if (t < stamp + 1.0 || t > stamp + 2.0) continue;
    EXPECT_EQ(w.header.frame_id, model->base_link());
    fz += w.wrench.force.z;
    fy += w.wrench.force.y;
    ++in_window;
  }
  ASSERT_GT(in_window, 50);
  // The sign is the convention; the size (about 1 kN on this bed, varying from run to run with
  // the wall-clock arrival of the commands) only has to be far above the air phase's < 1 N.
  EXPECT_GT(fz / in_window, 200.0);
  EXPECT_LT(std::abs(fy), 0.05 * fz);
  // Each message is the mean over its 10 ms (~wrench_rate 100 Hz) and stamped at the interval's
  // middle: half-way between multiples of 10 ms (within a time step).
  int stamped = 0;
  for (const auto& w : rec->wrench) {
    const double t = w.header.stamp.toSec();
    if (t < stamp + 0.5 || t > end) continue;
    const double phase = t / 0.01 - std::floor(t / 0.01);
    EXPECT_NEAR(phase, 0.5, 0.05) << "t = " << t;
    ++stamped;
  }
  EXPECT_GT(stamped, 300);
  // Frames: ~bucket_wrench in the bucket frame, ~bucket_wrench_world in the world frame with its
  // torque about the world origin: rotating the first with tf (at the common stamp) and moving its
  // torque to the world origin gives the second. The body mean averages each step's rotation, so
  // a bucket turning ~0.5 rad/s over 10 ms differs by under 1 %; a wrong frame or reference point
  // (metres of lever) by far more.
  std::map<std::int64_t, const geometry_msgs::WrenchStamped*> world_at;
  for (const auto& w : rec->wrench_world) world_at[w.header.stamp.toNSec()] = &w;
  int compared = 0;
  for (std::size_t k = 0; k < rec->wrench.size() && compared < 20; k += 7) {
    const auto& b = rec->wrench[k];
    const double t = b.header.stamp.toSec();
    const auto it = world_at.find(b.header.stamp.toNSec());
    if (t < stamp + 1.0 || t > stamp + 4.5 || it == world_at.end()) continue;
    const Eigen::Vector3d fb(b.wrench.force.x, b.wrench.force.y, b.wrench.force.z);
    const Eigen::Vector3d tb(b.wrench.torque.x, b.wrench.torque.y, b.wrench.torque.z);
    const auto& ww = it->second->wrench;
    const Eigen::Vector3d fw(ww.force.x, ww.force.y, ww.force.z), tw(ww.torque.x, ww.torque.y, ww.torque.z);
    if (fw.norm() < 100.0) continue;
    geometry_msgs::TransformStamped T;
    ASSERT_NO_THROW(T = tf_buffer->lookupTransform(model->base_link(), model->bucket_link(), b.header.stamp,
                                                   ros::Duration(5.0)));
    const Eigen::Quaterniond q(T.transform.rotation.w, T.transform.rotation.x, T.transform.rotation.y,
                               T.transform.rotation.z);
    const Eigen::Vector3d p(T.transform.translation.x, T.transform.translation.y, T.transform.translation.z);
    EXPECT_LT((q * fb - fw).norm(), 0.02 * fw.norm() + 1.0) << "t = " << t;
    EXPECT_LT((q * tb + p.cross(fw) - tw).norm(), 0.02 * (tw.norm() + p.norm() * fw.norm()) + 1.0) << "t = " << t;
    ++compared;
  }
  EXPECT_GE(compared, 10);
  // Joint efforts (the soil load's torques) likewise: every message has one per joint, zero in the
  // air, and in the soil of the order of the force times the arm's lever of metres.
  double effort_air = 0, effort_soil = 0;
  for (const auto& js : rec->joints) {
    ASSERT_EQ(js.effort.size(), js.name.size());
    const double t = js.header.stamp.toSec();
    double e = 0;
    for (double v : js.effort) e = std::max(e, std::abs(v));
    if (t >= stamp - 0.3 && t <= stamp + 0.5) effort_air = std::max(effort_air, e);
    if (t >= stamp + 1.0 && t <= stamp + 4.5) effort_soil = std::max(effort_soil, e);
  }
  EXPECT_LT(effort_air, 1.0);
  EXPECT_GT(effort_soil, 50.0);
  // Fill grows and stays after lift-out.
  ASSERT_FALSE(rec->fill.empty());
  EXPECT_EQ(rec->fill.front().particle_count, 0);
  EXPECT_GT(rec->fill.back().particle_count, 5);
  EXPECT_GT(rec->fill.back().mass, 1.0);
  ASSERT_FALSE(rec->energy.empty());
  EXPECT_GT(rec->energy.back().work, 0.0);
  EXPECT_TRUE(std::isfinite(rec->energy.back().energy_per_solid_volume));
  // /clock advanced with the simulation.
  EXPECT_GT(rec->clock, end);
}

TEST_F(DigNodeTest, ReplacementTakesOverAtItsStartTime) {
  ASSERT_TRUE(trigger("reset"));
  ros::spinOnce();
  const double t0 = rec->clock + 0.2;
  soil_dem::tool::TrajectoryFollower ref(model->joints(), start_q);
  ref.command(dig, t0, t0 - 0.2);
  command.publish(to_msg(dig, t0));
  // The replacement: from t0 + 1.5 s, lift the boom back up within 1 s.
  JointTrajectory lift;
  lift.joint_names = dig.joint_names;
  lift.points.push_back({1.0, dig.points.front().positions, std::vector<double>(3, 0.0), {}});
  const double t1 = t0 + 1.5;
  ASSERT_TRUE(wait_for([&] { return rec->clock > t0 + 0.5; }, 240.0));
  ref.command(lift, t1, rec->clock);
  command.publish(to_msg(lift, t1));
  ASSERT_TRUE(wait_for([&] { return last_joint_time() > t1 + 1.5; }, 240.0));
  ros::spinOnce();
  EXPECT_GT(check_joints(ref, t0, t1 + 1.5, 1e-9), 100);
  // Before t1 the dig trajectory, after it the lift: the arm ends at the start position.
  const Eigen::VectorXd q = model->joint_vector(rec->joints.back().name, rec->joints.back().position);
  EXPECT_LT((q - start_q).norm(), 1e-9);
}

TEST_F(DigNodeTest, EmptyTrajectoryStopsTheArm) {
  ASSERT_TRUE(trigger("reset"));
  ros::spinOnce();
  const double t0 = rec->clock + 0.2;
  soil_dem::tool::TrajectoryFollower ref(model->joints(), start_q);
  ref.command(dig, t0, t0 - 0.2);
  command.publish(to_msg(dig, t0));
  ASSERT_TRUE(wait_for([&] { return rec->clock > t0 + 1.5; }, 240.0));
  const double sent = rec->clock;
  command.publish(trajectory_msgs::JointTrajectory());  // no joints, no points, zero stamp
  ASSERT_TRUE(wait_for([&] { return last_joint_time() > sent + 1.0; }, 240.0));
  ros::spinOnce();
  // The last 0.5 s of joint states: one position, at rest, while the dig would still be moving
  // (it runs for several seconds from t0).
  const sensor_msgs::JointState& last = rec->joints.back();
  const Eigen::VectorXd held = model->joint_vector(last.name, last.position);
  int checked = 0;
  for (const auto& js : rec->joints) {
    const double t = js.header.stamp.toSec();
    if (t < last.header.stamp.toSec() - 0.5) continue;
    EXPECT_LT((model->joint_vector(js.name, js.position) - held).norm(), 1e-12) << "t = " << t;
    EXPECT_LT(model->joint_vector(js.name, js.velocity).norm(), 1e-12) << "t = " << t;
    EXPECT_GT((ref.sample(t).position - held).norm(), 1e-3) << "t = " << t;
    ++checked;
  }
  EXPECT_GT(checked, 10);
  // Stopped after the stop was sent, somewhere along the dig.
  EXPECT_GT((held - start_q).norm(), 1e-3);
  // Every command so far in /diagnostics (the dig once; the dig and its replacement; the dig and
  // this stop), none of the accepted ones logged at INFO.
  ASSERT_TRUE(wait_for([] { return diagnostic("trajectories accepted") == "5"; }, 30.0))
      << "acceptances in /diagnostics: " << diagnostic("trajectories accepted");
  EXPECT_EQ(diagnostic("trajectories rejected"), "8");
  EXPECT_EQ(diagnostic("stops (empty trajectories, counted as accepted)"), "1");
  EXPECT_EQ(rec->info_acceptances, 0);
}

TEST_F(DigNodeTest, PauseStepResume) {
  ASSERT_TRUE(trigger("pause"));
  EXPECT_TRUE(wait_for([] { return last_status() == "paused"; }, 10.0)) << last_status();
  ros::WallDuration(0.2).sleep();
  ros::spinOnce();
  const double paused_at = rec->clock;
  ros::WallDuration(0.3).sleep();
  ros::spinOnce();
  EXPECT_EQ(rec->clock, paused_at);
  soil_dem::StepSimulation s;
  s.request.steps = 20;
  ASSERT_TRUE(ros::service::call("soil_dem/step", s));
  EXPECT_TRUE(s.response.success) << s.response.message;
  // The clock is published with the steps: the step service advanced time by 20 steps.
  ASSERT_TRUE(wait_for([&] { return rec->clock > paused_at; }, 10.0));
  EXPECT_GT(s.response.time, paused_at);
  EXPECT_LT(s.response.time - paused_at, 20 * 1e-3);
  ASSERT_TRUE(trigger("resume"));
  soil_dem::StepSimulation refused;
  refused.request.steps = 1;
  ASSERT_TRUE(ros::service::call("soil_dem/step", refused));
  EXPECT_FALSE(refused.response.success);
  ASSERT_TRUE(wait_for([&] { return rec->clock > s.response.time + 0.05; }, 60.0));
}

TEST_F(DigNodeTest, ResetRestoresTheBed) {
  ASSERT_TRUE(trigger("pause"));
  ASSERT_TRUE(trigger("reset"));
  const long n = rec->clouds;
  ASSERT_TRUE(wait_for([&] { return rec->clouds > n + 1; }, 30.0));
  const sensor_msgs::PointCloud2& now = rec->last_cloud;
  ASSERT_EQ(now.data.size(), bed.data.size());
  // x, y, z, radius of every particle as in the prepared bed (speed is zeroed by preparation too).
  std::size_t differing = 0;
  for (std::size_t i = 0; i < now.width; ++i)
    for (int k = 0; k < 16; ++k) differing += now.data[i * now.point_step + k] != bed.data[i * bed.point_step + k];
  EXPECT_EQ(differing, 0u);
  ASSERT_TRUE(trigger("resume"));
  ros::spinOnce();
  const double c = rec->clock;
  ASSERT_TRUE(wait_for([&] { return rec->clock > c + 0.3; }, 60.0));
}

// A controller streaming single-waypoint commands 0.05 s ahead at 100 Hz (of simulated time) that
// ask the bucket joint for up to 1.57 rad/s, above its URDF limit of 1.2 rad/s: every command is
// accepted and counted, the joint moves at most at its limit (joint_limits_interface's
// saturation), the node warns naming the joint and both speeds, and the arm ends where the
// latest command asked.
TEST_F(DigNodeTest, CommandStreamAt100HzIsFollowedWithinTheVelocityLimits) {
  ros::spinOnce();
  ASSERT_TRUE(wait_for([] { return diagnostic("trajectories accepted") != "(none)"; }, 30.0));
  const long accepted_before = std::stol(diagnostic("trajectories accepted"));
  const std::size_t b = model->joint_index("bucket_joint");
  const double vmax = model->joints()[b].velocity_limit;
  ASSERT_DOUBLE_EQ(vmax, 1.2);
  const std::size_t warnings_before = rec->warnings.size();
  const auto target = [&](double t) { return start_q[static_cast<Eigen::Index>(b)] + 0.1 * std::sin(2 * M_PI * t / 0.4); };
  const double t0 = rec->clock;
  double next = t0, last_target = 0;
  long sent = 0;
  while (rec->clock < t0 + 1.5 && ros::ok()) {
    ros::spinOnce();
    if (rec->clock < next) {
      ros::WallDuration(0.0005).sleep();
      continue;
    }
    trajectory_msgs::JointTrajectory m;  // zero stamp: "now"
    m.joint_names = {"bucket_joint"};
    trajectory_msgs::JointTrajectoryPoint p;
    last_target = target(rec->clock + 0.05 - t0);
    p.positions = {last_target};
    p.time_from_start.fromSec(0.05);
    m.points.push_back(p);
    command.publish(m);
    ++sent;
    next += 0.01;
  }
  const double stream_end = rec->clock;
  EXPECT_GT(sent, 100);
  // Nothing dropped: every command accepted (the counts come with the next /diagnostics).
  ASSERT_TRUE(wait_for([&] { return diagnostic("trajectories accepted") == std::to_string(accepted_before + sent); },
                       30.0))
      << "accepted " << diagnostic("trajectories accepted") << ", expected " << accepted_before + sent;
  EXPECT_EQ(diagnostic("trajectories rejected"), "8");
  EXPECT_NE(diagnostic("joint steps at or above a velocity limit"), "0");
  // The followed motion keeps to the limit, and reaches it.
  double fastest = 0;
  int checked = 0;
  for (const auto& js : rec->joints) {
    const double t = js.header.stamp.toSec();
    if (t < t0 || t > stream_end) continue;
    const Eigen::VectorXd v = model->joint_vector(js.name, js.velocity);
    EXPECT_LE(std::abs(v[static_cast<Eigen::Index>(b)]), vmax * (1 + 1e-9)) << "t = " << t;
    fastest = std::max(fastest, std::abs(v[static_cast<Eigen::Index>(b)]));
    ++checked;
  }
  EXPECT_GT(checked, 40);
  EXPECT_GT(fastest, 0.99 * vmax);
  bool warned = false;
  for (std::size_t k = warnings_before; k < rec->warnings.size(); ++k)
    warned = warned || (rec->warnings[k].msg.find("'bucket_joint'") != std::string::npos &&
                        rec->warnings[k].msg.find("URDF velocity limit 1.2 rad/s") != std::string::npos);
  EXPECT_TRUE(warned) << "no velocity-limit warning naming bucket_joint";
  // The latest command wins: the arm holds its target once it has caught up.
  ASSERT_TRUE(wait_for([&] { return last_joint_time() > stream_end + 0.5; }, 120.0));
  const Eigen::VectorXd q = model->joint_vector(rec->joints.back().name, rec->joints.back().position);
  EXPECT_NEAR(q[static_cast<Eigen::Index>(b)], last_target, 1e-9);
}

// Runs last: SIGINT to the node (found through the master's XML-RPC API), then the log must open
// and hold the frames and series written.
TEST_F(DigNodeTest, SigintLeavesACompleteLog) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = "/soil_dem";
  ASSERT_TRUE(ros::master::execute("lookupNode", args, result, payload, true));
  std::string host;
  uint32_t port = 0;
  ASSERT_TRUE(ros::network::splitURI(static_cast<std::string>(payload), host, port));
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue pid_args, pid_result;
  pid_args[0] = ros::this_node::getName();
  ASSERT_TRUE(client.execute("getPid", pid_args, pid_result));
  const pid_t pid = static_cast<int>(pid_result[2]);
  ASSERT_GT(pid, 0);
  ASSERT_EQ(kill(pid, SIGINT), 0);
  ASSERT_TRUE(wait_for([&] { return kill(pid, 0) != 0; }, 60.0)) << "soil_dem_node did not exit after SIGINT";

  const hid_t f = H5Fopen(log_file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << log_file;
  const hid_t frames = H5Gopen2(f, "/frames", H5P_DEFAULT);
  ASSERT_GE(frames, 0);
  const hid_t count_attr = H5Aopen(frames, "frame_count", H5P_DEFAULT);
  std::int64_t count = 0;
  H5Aread(count_attr, H5T_NATIVE_INT64, &count);
  H5Aclose(count_attr);
  // One frame per 0.1 s of simulated time, more than ten seconds simulated.
  EXPECT_GT(count, 50);
  const hid_t pos = H5Dopen2(f, "/frames/000010/position", H5P_DEFAULT);
  ASSERT_GE(pos, 0);
  std::vector<double> xyz(1000 * 3);
  EXPECT_GE(H5Dread(pos, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xyz.data()), 0);
  H5Dclose(pos);
  const hid_t force = H5Dopen2(f, "/tools/bucket/series/mean_force", H5P_DEFAULT);
  ASSERT_GE(force, 0);
  const hid_t space = H5Dget_space(force);
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_GT(dims[0], 500u);  // 100 rows per simulated second
  EXPECT_EQ(dims[1], 3u);
  H5Sclose(space);
  H5Dclose(force);
  // The logged joint efforts are J^T of the logged bucket wrench (world frame, about the bucket
  // origin) at the logged joints. The row is the mean of each step's J^T w over 10 ms, in which
  // the arm moves millimetres against its ~10 m reach, so it differs from the mean wrench mapped at
  // the row's joints by a fraction of a per cent of the load times that reach even with spiky
  // steps (2 % allowed); a wrong sign, or a torque taken about the tip 1.5 m off, would be 200 %
  // or about 15 % off.
  const auto read = [&](const char* name, std::size_t cols) {
    std::vector<double> v;
    const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    EXPECT_GE(d, 0) << name;
    if (d < 0) return v;
    const hid_t sp = H5Dget_space(d);
    hsize_t n[2] = {0, 0};
    H5Sget_simple_extent_dims(sp, n, nullptr);
    EXPECT_EQ(n[1], cols) << name;
    v.resize(n[0] * (cols ? cols : 1));  // cols 0: one-dimensional
    EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << name;
    H5Sclose(sp);
    H5Dclose(d);
    return v;
  };
  const std::vector<double> q_rows = read("/series/joint_states/position", 3);
  const std::vector<double> e_rows = read("/series/joint_states/effort", 3);
  const std::vector<double> f_rows = read("/tools/bucket/series/mean_force", 3);
  const std::vector<double> m_rows = read("/tools/bucket/series/mean_torque", 3);
  const std::vector<double> spans = read("/tools/bucket/series/mean_duration", 0);
  ASSERT_EQ(e_rows.size(), q_rows.size());
  ASSERT_EQ(f_rows.size(), q_rows.size());
  ASSERT_EQ(m_rows.size(), q_rows.size());
  ASSERT_EQ(3 * spans.size(), q_rows.size());
  int loaded = 0;
  for (std::size_t r = 0; r < q_rows.size() / 3; ++r) {
    // A row without a step since the previous one has no mean (zero) but the current efforts.
    if (spans[r] == 0) continue;
    const Eigen::Vector3d q = Eigen::Map<const Eigen::Vector3d>(&q_rows[3 * r]);
    const Eigen::Vector3d e = Eigen::Map<const Eigen::Vector3d>(&e_rows[3 * r]);
    const soil_dem::Vec3 F = Eigen::Map<const Eigen::Vector3d>(&f_rows[3 * r]);
    const soil_dem::Vec3 M = Eigen::Map<const Eigen::Vector3d>(&m_rows[3 * r]);
    const Eigen::VectorXd tau = model->joint_torques(q, F, M);
    EXPECT_LT((e - tau).norm(), 0.02 * (10.0 * F.norm() + M.norm()) + 1.0) << "row " << r << ": " << e.transpose()
                                                                             << " vs " << tau.transpose();
    loaded += F.norm() > 50.0;
  }
  EXPECT_GT(loaded, 50);
  // Reproducible from the log: the robot description it ran with, the initial joints, the resets.
  const auto attribute = [&](const char* name) {
    std::string value;
    const hid_t a = H5Aopen_by_name(f, "/log", name, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(a, 0) << name;
    if (a < 0) return value;
    const hid_t type = H5Aget_type(a);
    char* text = nullptr;
    if (H5Aread(a, type, &text) >= 0 && text) value = text;
    H5free_memory(text);
    H5Tclose(type);
    H5Aclose(a);
    return value;
  };
  std::string urdf;
  nh->getParam("robot_description", urdf);
  EXPECT_EQ(attribute("urdf_xml"), urdf);
  EXPECT_EQ(attribute("urdf_source"), "/robot_description");
  char q0[64];
  std::snprintf(q0, sizeof q0, "boom_joint=%.17g", start_q[0]);
  EXPECT_NE(attribute("initial_joint_positions").find(q0), std::string::npos) << attribute("initial_joint_positions");
  // ~reset was called three times (replacement, stop and reset cases).
  const hid_t resets = H5Dopen2(f, "/series/resets/time", H5P_DEFAULT);
  ASSERT_GE(resets, 0);
  const hid_t resets_space = H5Dget_space(resets);
  hsize_t reset_rows[2] = {0, 0};
  H5Sget_simple_extent_dims(resets_space, reset_rows, nullptr);
  EXPECT_EQ(reset_rows[0], 3u);
  H5Sclose(resets_space);
  H5Dclose(resets);
  // The layout of `soil_dem run`'s frames file: closing wrote the bucket's surface loads too.
  EXPECT_GT(H5Lexists(f, "/tools/bucket/surface", H5P_DEFAULT), 0);
  H5Gclose(frames);
  H5Fclose(f);

  // The offline reader (h5py) reads it and finds the dig in it.
  const std::string cmd =
      std::string("/usr/bin/python3 ") + SOIL_DEM_SOURCE_DIR + "/scripts/soil_dem_log.py " + log_file + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << out;
  EXPECT_NE(out.find("draft force      peak"), std::string::npos) << out;
  EXPECT_NE(out.find("final fill"), std::string::npos) << out;
  // The node started paused and was paused again for the step and reset cases: its real-time
  // factor counts the running time only, which is shorter than the wall-clock time.
  double simulated = 0, wall = 0, running = 0;
  const auto at = out.find("simulated ");
  ASSERT_NE(at, std::string::npos) << out;
  ASSERT_EQ(std::sscanf(out.c_str() + at, "simulated %lf s in %lf s of wall-clock time (%lf s running)", &simulated,
                        &wall, &running),
            3)
      << out;
  EXPECT_GT(running, 0.0);
  EXPECT_LT(running, wall - 0.5) << out;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "dig_node_test");
  return RUN_ALL_TESTS();
}
