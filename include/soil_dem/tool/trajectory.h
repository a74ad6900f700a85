// Joint trajectories of the digging arm, sampled with the semantics of ros_control's
// joint_trajectory_controller (without ROS), and Cartesian tip paths (an arc of given radius and
// tip speed, "Excavator buckets" n.d.; docs/references.md) turned into joint trajectories by
// inverse kinematics.
//
// Semantics (joint_trajectory_controller, QuinticSplineSegment):
//  - Waypoints are joined by one polynomial segment each; a segment is quintic when both its end
//    points give velocities and accelerations, cubic (Hermite) when both give velocities, linear
//    otherwise.
//  - The trajectory starts at time 0 in the state given at construction (the "current state");
//    when the first waypoint's time_from_start is > 0, a segment from the current state to it
//    comes first (its order follows the same rule with the current state's derivatives).
//  - Before time 0 the start position is held, after the last waypoint its position is held, both
//    with zero velocity and acceleration.
//  - Joints are matched by name, in any order, and reordered to the model's order. Joints of the
//    model that the trajectory does not name hold their current position (a partial trajectory).
#pragma once

#include <string>
#include <vector>

#include "soil_dem/core/types.h"
#include "soil_dem/tool/robot_model.h"

namespace soil_dem::tool {

struct TrajectoryPoint {
  double time_from_start = 0;         // s
  std::vector<double> positions;      // one per joint name
  std::vector<double> velocities;     // empty, or one per joint name
  std::vector<double> accelerations;  // empty, or one per joint name (needs velocities)
};

// The content of a trajectory_msgs/JointTrajectory.
struct JointTrajectory {
  std::vector<std::string> joint_names;
  std::vector<TrajectoryPoint> points;
};

// Joint positions, velocities and accelerations in the model's joint order. At construction of a
// Trajectory, velocity and acceleration may be empty (not known).
struct JointState {
  Eigen::VectorXd position;
  Eigen::VectorXd velocity;
  Eigen::VectorXd acceleration;
};

class Trajectory {
 public:
  enum class Order { linear = 1, cubic = 3, quintic = 5 };

  // Validates `trajectory` against the model joints `joints` (RobotModel::joints()) and the
  // current state, and builds the segments. Throws Error naming the waypoint index and/or joint
  // when: there are no joint names or no waypoints, a joint name is unknown or repeated, a
  // waypoint has the wrong number of positions/velocities/accelerations or accelerations without
  // velocities, a value is not finite, times are negative or not strictly increasing, a
  // position (at a waypoint or between waypoints) leaves the joint limits, or the current state
  // is malformed or outside the limits.
  Trajectory(const JointTrajectory& trajectory, const std::vector<JointInfo>& joints, const JointState& current);

  // State at time t (s, from the trajectory's start). Always returns all three vectors.
  JointState sample(double t) const;

  // Time of the last waypoint (s).
  double duration() const { return duration_; }
  std::size_t num_joints() const { return names_.size(); }
  const std::vector<std::string>& joint_names() const { return names_; }  // model order

  struct Segment {
    double start_time = 0, end_time = 0;
    Order order = Order::linear;
    // Row j: coefficients a0..a5 of joint j's position a0 + a1 tau + ... + a5 tau^5, tau = t - start.
    Eigen::Matrix<double, Eigen::Dynamic, 6> coefficients;
    int from_waypoint = -1;  // -1: the current state
    int to_waypoint = 0;
  };
  const std::vector<Segment>& segments() const { return segments_; }

 private:
  std::vector<std::string> names_;
  std::vector<Segment> segments_;
  Eigen::VectorXd start_position_, end_position_;
  double duration_ = 0;
};

// Circular tip path in the arm plane (the base frame's x-z plane) at constant tip speed.
struct ArcPath {
  double centre_x = 0, centre_z = 0;  // m, circle centre
  double radius = 3.20;               // m ("Excavator buckets" n.d.)
  double start_angle = 0;             // rad: polar angle of the start point about the centre,
                                      // counter-clockwise from +x (x to the right, z up)
  double sweep = -3.14159265358979323846;  // rad, signed: negative runs clockwise
  double tip_speed = 0.41;            // m/s along the arc ("Excavator buckets" n.d.)
  enum class PitchMode {
    follow_arc,  // tip pitch = polar angle + pitch_offset (the bucket turns with the arc)
    fixed,       // tip pitch = pitch_offset
  };
  PitchMode pitch_mode = PitchMode::follow_arc;
  double pitch_offset = 0;            // rad
  double sample_interval = 0.05;      // s: waypoints are at most this far apart in time (the
                                      // duration is split into equal intervals)
  double start_time = 0;              // s: time_from_start of the first waypoint
  double max_joint_step = 0.5;        // rad: a larger jump between waypoints is an IK branch switch
};

// Solves `path` point by point (RobotModel::solve_tip_ik, each from the previous solution; the
// first from `q_seed`) and returns the waypoints with positions and the velocities that realise
// the tip velocity (through the tip Jacobian), named in the model's joint order. Throws Error
// naming the parameter for invalid paths and the point (index, time, target) when a point is
// unreachable within the joint limits.
JointTrajectory arc_trajectory(const RobotModel& model, const ArcPath& path, const Eigen::VectorXd& q_seed);

// The tip target of `path` at time t (clamped to the path): position and pitch, and the tip's
// planar velocity (vx, vz, pitch rate).
RobotModel::PlanarPose arc_point(const ArcPath& path, double t, Eigen::Vector3d* planar_velocity = nullptr);
double arc_duration(const ArcPath& path);

}  // namespace soil_dem::tool
