// rostest of two simulators side by side (test/ros/dig_namespaced.test): launch/dig.launch
// included in the namespaces sim_a and sim_b of one master. Each answers under its namespace
// (status, joint states, commands, services), their /diagnostics entries are apart, only the one
// with ~publish_clock publishes /clock, and a command to one does not reach the other.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <XmlRpcValue.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace {

struct Sim {
  std::string status;
  long joint_states = 0;
  std::vector<std::string> joint_names;
  std::vector<double> position;
  std::map<std::string, std::string> diagnostics;
};

std::map<std::string, Sim> sims;  // by namespace

bool wait_for(const std::function<bool()>& ready, double wall_seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    ros::spinOnce();
    if (ready()) return true;
    ros::WallDuration(0.005).sleep();
  }
  return ready();
}

template <class M, class F>
ros::Subscriber subscribe(ros::NodeHandle& nh, const std::string& topic, uint32_t queue, F f) {
  return nh.subscribe<M>(topic, queue, boost::function<void(const boost::shared_ptr<const M>&)>(f));
}

// Nodes that publish `topic`, from the master's system state.
std::vector<std::string> publishers_of(const std::string& topic) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  std::vector<std::string> out;
  if (!ros::master::execute("getSystemState", args, result, payload, true)) return out;
  XmlRpc::XmlRpcValue& pubs = payload[0];
  for (int k = 0; k < pubs.size(); ++k)
    if (static_cast<std::string>(pubs[k][0]) == topic)
      for (int n = 0; n < pubs[k][1].size(); ++n) out.push_back(static_cast<std::string>(pubs[k][1][n]));
  return out;
}

TEST(DigNamespaced, TwoSimulatorsSideBySide) {
  ros::NodeHandle nh;
  std::vector<ros::Subscriber> subs;
  for (const std::string ns : {"sim_a", "sim_b"}) {
    subs.push_back(subscribe<std_msgs::String>(nh, "/" + ns + "/soil_dem/status", 10,
                                               [ns](const std_msgs::String::ConstPtr& m) { sims[ns].status = m->data; }));
    subs.push_back(subscribe<sensor_msgs::JointState>(nh, "/" + ns + "/joint_states", 100,
                                                         [ns](const sensor_msgs::JointState::ConstPtr& m) {
                                                           ++sims[ns].joint_states;
                                                           sims[ns].joint_names = m->name;
                                                           sims[ns].position = m->position;
                                                         }));
  }
  subs.push_back(subscribe<diagnostic_msgs::DiagnosticArray>(
      nh, "/diagnostics", 100, [](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& st : m->status)
          for (const std::string ns : {"sim_a", "sim_b"})
            if (st.name == "/" + ns + "/soil_dem: simulation") {
              sims[ns].diagnostics.clear();
              for (const auto& kv : st.values) sims[ns].diagnostics[kv.key] = kv.value;
            }
      }));
  // Both prepared and waiting, each under its namespace (~status is latched).
  ASSERT_TRUE(wait_for([] { return sims["sim_a"].status == "ready" && sims["sim_b"].status == "ready"; }, 240.0))
      << "sim_a: " << sims["sim_a"].status << ", sim_b: " << sims["sim_b"].status;
  ASSERT_TRUE(wait_for([] { return sims["sim_a"].joint_states > 0 && sims["sim_b"].joint_states > 0; }, 60.0));
  // One clock on the master.
  const std::vector<std::string> clocks = publishers_of("/clock");
  ASSERT_EQ(clocks.size(), 1u);
  EXPECT_EQ(clocks[0], "/sim_a/soil_dem");
  // Apart in /diagnostics.
  ASSERT_TRUE(wait_for([] { return !sims["sim_a"].diagnostics.empty() && !sims["sim_b"].diagnostics.empty(); }, 60.0));

  // A command to sim_b moves sim_b's arm only.
  std_srvs::Trigger t;
  ASSERT_TRUE(ros::service::waitForService("/sim_b/soil_dem/resume", ros::Duration(30.0)));
  ASSERT_TRUE(ros::service::call("/sim_b/soil_dem/resume", t));
  EXPECT_TRUE(wait_for([] { return sims["sim_b"].status == "running"; }, 10.0));
  ros::Publisher cmd = nh.advertise<trajectory_msgs::JointTrajectory>("/sim_b/bucket_controller/command", 10, true);
  const std::vector<double> a_before = sims["sim_a"].position;
  const std::vector<double> b_before = sims["sim_b"].position;
  trajectory_msgs::JointTrajectory m;  // zero stamp: "now"
  m.joint_names = {"bucket_joint"};
  std::size_t b = 0;
  while (b < sims["sim_b"].joint_names.size() && sims["sim_b"].joint_names[b] != "bucket_joint") ++b;
  ASSERT_LT(b, b_before.size());
  trajectory_msgs::JointTrajectoryPoint p;
  p.positions = {b_before[b] + 0.2};
  p.time_from_start.fromSec(0.5);
  m.points.push_back(p);
  ASSERT_TRUE(wait_for([&] { return cmd.getNumSubscribers() > 0; }, 30.0));
  cmd.publish(m);
  ASSERT_TRUE(wait_for([&] { return std::abs(sims["sim_b"].position[b] - (b_before[b] + 0.2)) < 1e-9; }, 120.0))
      << "sim_b's bucket joint at " << sims["sim_b"].position[b];
  ASSERT_TRUE(wait_for([] { return sims["sim_b"].diagnostics["trajectories accepted"] == "1"; }, 30.0))
      << sims["sim_b"].diagnostics["trajectories accepted"];
  EXPECT_EQ(sims["sim_a"].diagnostics["trajectories accepted"], "0");
  EXPECT_EQ(sims["sim_a"].position, a_before);
  EXPECT_EQ(sims["sim_a"].status, "ready");
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "dig_namespaced_test");
  return RUN_ALL_TESTS();
}
