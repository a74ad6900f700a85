#include "soil_dem/tool/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace soil_dem::tool {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out;
}

// Coefficients a0..a5 of one joint's segment of duration T (ros_control QuinticSplineSegment).
void coefficients(Trajectory::Order order, double T, double p0, double v0, double a0, double p1, double v1,
                  double a1, double* c) {
  std::fill(c, c + 6, 0.0);
  c[0] = p0;
  if (T <= 0) return;
  switch (order) {
    case Trajectory::Order::linear:
      c[1] = (p1 - p0) / T;
      break;
    case Trajectory::Order::cubic: {
      const double T2 = T * T, T3 = T2 * T;
      c[1] = v0;
      c[2] = (-3.0 * p0 + 3.0 * p1 - 2.0 * T * v0 - T * v1) / T2;
      c[3] = (2.0 * p0 - 2.0 * p1 + T * v0 + T * v1) / T3;
      break;
    }
    case Trajectory::Order::quintic: {
      const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
      c[1] = v0;
      c[2] = 0.5 * a0;
      c[3] = (-20.0 * p0 + 20.0 * p1 - 3.0 * a0 * T2 + a1 * T2 - 12.0 * v0 * T - 8.0 * v1 * T) / (2.0 * T3);
      c[4] = (30.0 * p0 - 30.0 * p1 + 3.0 * a0 * T2 - 2.0 * a1 * T2 + 16.0 * v0 * T + 14.0 * v1 * T) / (2.0 * T4);
      c[5] = (-12.0 * p0 + 12.0 * p1 - a0 * T2 + a1 * T2 - 6.0 * v0 * T - 6.0 * v1 * T) / (2.0 * T5);
      break;
    }
  }
}

void evaluate(const double* c, double tau, double& p, double& v, double& a) {
  p = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
  v = c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
  a = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
}

// A waypoint or the current state in model order (joints the trajectory does not name hold the
// current position with zero derivatives).
struct Knot {
  double time = 0;
  Eigen::VectorXd p, v, a;
  bool has_v = false, has_a = false;
};

}  // namespace

Trajectory::Trajectory(const JointTrajectory& traj, const std::vector<JointInfo>& joints, const JointState& current) {
  const std::size_t n = joints.size();
  for (const JointInfo& j : joints) names_.push_back(j.name);
  if (traj.joint_names.empty()) throw Error("trajectory: no joint names");

  // Joint names -> model indices.
  std::vector<std::size_t> index(traj.joint_names.size());
  std::vector<bool> named(n, false);
  for (std::size_t k = 0; k < traj.joint_names.size(); ++k) {
    const std::string& name = traj.joint_names[k];
    const auto it = std::find(names_.begin(), names_.end(), name);
    if (it == names_.end()) {
      throw Error("trajectory: joint '" + name + "' is not a joint of the model (its joints are: " + join(names_) + ")");
    }
    index[k] = static_cast<std::size_t>(it - names_.begin());
    if (named[index[k]]) throw Error("trajectory: joint '" + name + "' is named twice");
    named[index[k]] = true;
  }
  if (traj.points.empty()) throw Error("trajectory: no waypoints");

  // Current state.
  auto check_current = [&](const Eigen::VectorXd& v, const char* what, bool required) {
    if (v.size() == 0 && !required) return false;
    if (static_cast<std::size_t>(v.size()) != n) {
      throw Error(std::string("trajectory: current state ") + what + " has " + std::to_string(v.size()) +
                  " values, expected " + std::to_string(n) + " (" + join(names_) + ")");
    }
    for (std::size_t j = 0; j < n; ++j) {
      if (!std::isfinite(v[j])) {
        throw Error(std::string("trajectory: current state ") + what + " of joint '" + names_[j] + "' is not finite (" +
                    num(v[j]) + ")");
      }
    }
    return true;
  };
  Knot start;
  start.p = current.position;
  check_current(current.position, "position", true);
  start.has_v = check_current(current.velocity, "velocity", false);
  start.has_a = check_current(current.acceleration, "acceleration", false);
  if (start.has_a && !start.has_v) throw Error("trajectory: current state has accelerations but no velocities");
  start.v = start.has_v ? current.velocity : Eigen::VectorXd::Zero(n);
  start.a = start.has_a ? current.acceleration : Eigen::VectorXd::Zero(n);
  for (std::size_t j = 0; j < n; ++j) {
    if (start.p[j] < joints[j].lower || start.p[j] > joints[j].upper) {
      throw Error("trajectory: current state: joint '" + names_[j] + "' position " + num(start.p[j]) +
                  " is outside its limits [" + num(joints[j].lower) + ", " + num(joints[j].upper) + "]");
    }
  }

  // Waypoints.
  std::vector<Knot> knots;
  const std::size_t m = traj.joint_names.size();
  for (std::size_t i = 0; i < traj.points.size(); ++i) {
    const TrajectoryPoint& pt = traj.points[i];
    const std::string where = "trajectory: waypoint " + std::to_string(i);
    if (!std::isfinite(pt.time_from_start)) throw Error(where + ": time_from_start is not finite");
    if (pt.time_from_start < 0) throw Error(where + ": time_from_start " + num(pt.time_from_start) + " is negative");
    if (i > 0 && !(pt.time_from_start > traj.points[i - 1].time_from_start)) {
      throw Error(where + ": time_from_start " + num(pt.time_from_start) + " s is not after waypoint " +
                  std::to_string(i - 1) + "'s " + num(traj.points[i - 1].time_from_start) +
                  " s (times must increase strictly)");
    }
    auto check_field = [&](const std::vector<double>& f, const char* what, bool required) {
      if (f.empty() && !required) return false;
      if (f.size() != m) {
        throw Error(where + ": " + what + " has " + std::to_string(f.size()) + " values, expected " + std::to_string(m) +
                    " (one per joint name)");
      }
      for (std::size_t k = 0; k < m; ++k) {
        if (!std::isfinite(f[k])) {
          throw Error(where + ": " + what + " of joint '" + traj.joint_names[k] + "' is not finite (" + num(f[k]) + ")");
        }
      }
      return true;
    };
    Knot k;
    k.time = pt.time_from_start;
    check_field(pt.positions, "positions", true);
    k.has_v = check_field(pt.velocities, "velocities", false);
    k.has_a = check_field(pt.accelerations, "accelerations", false);
    if (k.has_a && !k.has_v) throw Error(where + ": accelerations are given without velocities");
    k.p = start.p;
    k.v = Eigen::VectorXd::Zero(n);
    k.a = Eigen::VectorXd::Zero(n);
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t j = index[q];
      k.p[j] = pt.positions[q];
      if (k.has_v) k.v[j] = pt.velocities[q];
      if (k.has_a) k.a[j] = pt.accelerations[q];
      if (k.p[j] < joints[j].lower || k.p[j] > joints[j].upper) {
        throw Error(where + ": joint '" + names_[j] + "' position " + num(k.p[j]) + " is outside its limits [" +
                    num(joints[j].lower) + ", " + num(joints[j].upper) + "]");
      }
    }
    knots.push_back(std::move(k));
  }

  // Segments.
  auto make_segment = [&](const Knot& a, const Knot& b, int from, int to) {
    Segment s;
    s.start_time = a.time;
    s.end_time = b.time;
    s.order = (a.has_a && b.has_a) ? Order::quintic : (a.has_v && b.has_v) ? Order::cubic : Order::linear;
    s.from_waypoint = from;
    s.to_waypoint = to;
    s.coefficients.resize(static_cast<Eigen::Index>(n), 6);
    const double T = b.time - a.time;
    for (std::size_t j = 0; j < n; ++j) {
      double c[6];
      if (named[j]) {
        coefficients(s.order, T, a.p[j], a.v[j], a.a[j], b.p[j], b.v[j], b.a[j], c);
      } else {
        std::fill(c, c + 6, 0.0);
        c[0] = start.p[j];
      }
      for (int r = 0; r < 6; ++r) s.coefficients(static_cast<Eigen::Index>(j), r) = c[r];
    }
    return s;
  };
  start.time = 0;
  if (knots.front().time > 0) segments_.push_back(make_segment(start, knots.front(), -1, 0));
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    segments_.push_back(make_segment(knots[i], knots[i + 1], static_cast<int>(i), static_cast<int>(i + 1)));
  }
  start_position_ = knots.front().time > 0 ? start.p : knots.front().p;
  end_position_ = knots.back().p;
  duration_ = knots.back().time;

  // Between waypoints a cubic or quintic may overshoot the limits: check a dense sampling.
  constexpr int kChecks = 64;
  for (const Segment& s : segments_) {
    if (s.order == Order::linear) continue;  // monotone between two checked end points
    const double T = s.end_time - s.start_time;
    for (std::size_t j = 0; j < n; ++j) {
      double c[6];
      for (int r = 0; r < 6; ++r) c[r] = s.coefficients(static_cast<Eigen::Index>(j), r);
      for (int k = 1; k < kChecks; ++k) {
        const double tau = T * k / kChecks;
        double p, v, a;
        evaluate(c, tau, p, v, a);
        const double tol = 1e-9 * std::max(1.0, std::abs(p));
        if (p < joints[j].lower - tol || p > joints[j].upper + tol) {
          const std::string from = s.from_waypoint < 0 ? "the current state" : "waypoint " + std::to_string(s.from_waypoint);
          throw Error("trajectory: between " + from + " and waypoint " + std::to_string(s.to_waypoint) + " joint '" +
                      names_[j] + "' reaches " + num(p) + " at t = " + num(s.start_time + tau) +
                      " s, outside its limits [" + num(joints[j].lower) + ", " + num(joints[j].upper) + "]");
        }
      }
    }
  }
}

JointState Trajectory::sample(double t) const {
  const auto n = static_cast<Eigen::Index>(names_.size());
  JointState s;
  s.velocity = Eigen::VectorXd::Zero(n);
  s.acceleration = Eigen::VectorXd::Zero(n);
  if (segments_.empty() || t < segments_.front().start_time) {
    s.position = start_position_;  // with no segment, start and end are the single waypoint
    return s;
  }
  if (t >= segments_.back().end_time) {
    s.position = end_position_;
    return s;
  }
  // The last segment whose start is <= t.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double time, const Segment& seg) { return time < seg.start_time; });
  const Segment& seg = *(it - 1);
  const double tau = t - seg.start_time;
  s.position.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    double c[6];
    for (int r = 0; r < 6; ++r) c[r] = seg.coefficients(j, r);
    evaluate(c, tau, s.position[j], s.velocity[j], s.acceleration[j]);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Cartesian arc
// ---------------------------------------------------------------------------------------------
namespace {
void check_arc(const ArcPath& p) {
  auto finite = [](double v, const char* name) {
    if (!std::isfinite(v)) throw Error(std::string("arc path: ") + name + " is not finite (" + num(v) + ")");
  };
  finite(p.centre_x, "centre_x");
  finite(p.centre_z, "centre_z");
  finite(p.radius, "radius");
  finite(p.start_angle, "start_angle");
  finite(p.sweep, "sweep");
  finite(p.tip_speed, "tip_speed");
  finite(p.pitch_offset, "pitch_offset");
  finite(p.sample_interval, "sample_interval");
  finite(p.start_time, "start_time");
  if (p.radius <= 0) throw Error("arc path: radius " + num(p.radius) + " m must be > 0");
  if (p.tip_speed <= 0) throw Error("arc path: tip_speed " + num(p.tip_speed) + " m/s must be > 0");
  if (p.sweep == 0) throw Error("arc path: sweep must not be 0");
  if (p.sample_interval <= 0) throw Error("arc path: sample_interval " + num(p.sample_interval) + " s must be > 0");
  if (p.start_time < 0) throw Error("arc path: start_time " + num(p.start_time) + " s must be >= 0");
  if (!(p.max_joint_step > 0)) throw Error("arc path: max_joint_step must be > 0");
}
}  // namespace

double arc_duration(const ArcPath& path) { return std::abs(path.sweep) * path.radius / path.tip_speed; }

RobotModel::PlanarPose arc_point(const ArcPath& path, double t, Eigen::Vector3d* planar_velocity) {
  const double T = arc_duration(path);
  const double s = std::clamp(t, 0.0, T);
  const double dir = path.sweep > 0 ? 1.0 : -1.0;
  const double phi = path.start_angle + dir * path.tip_speed * s / path.radius;
  const double phidot = dir * path.tip_speed / path.radius;
  RobotModel::PlanarPose p;
  p.x = path.centre_x + path.radius * std::cos(phi);
  p.z = path.centre_z + path.radius * std::sin(phi);
  const bool follow = path.pitch_mode == ArcPath::PitchMode::follow_arc;
  p.pitch = follow ? phi + path.pitch_offset : path.pitch_offset;
  if (planar_velocity) {
    *planar_velocity << -path.radius * std::sin(phi) * phidot, path.radius * std::cos(phi) * phidot,
        follow ? phidot : 0.0;
  }
  return p;
}

JointTrajectory arc_trajectory(const RobotModel& model, const ArcPath& path, const Eigen::VectorXd& q_seed) {
  check_arc(path);
  const double T = arc_duration(path);
  const int intervals = std::max(1, static_cast<int>(std::ceil(T / path.sample_interval - 1e-9)));
  JointTrajectory out;
  out.joint_names = model.joint_names();
  Eigen::VectorXd q = q_seed;
  for (int i = 0; i <= intervals; ++i) {
    const double t = T * i / intervals;
    Eigen::Vector3d vel;
    const RobotModel::PlanarPose target = arc_point(path, t, &vel);
    const std::string where = "arc path point " + std::to_string(i) + " of " + std::to_string(intervals + 1) +
                              " (t = " + num(path.start_time + t) + " s, x = " + num(target.x) + " m, z = " +
                              num(target.z) + " m, pitch = " + num(target.pitch) + " rad)";
    Eigen::VectorXd q_new;
    try {
      q_new = model.solve_tip_ik(target, q);
    } catch (const Error& e) {
      throw Error(where + ": " + e.what());
    }
    if (i > 0 && (q_new - q).cwiseAbs().maxCoeff() > path.max_joint_step) {
      throw Error(where + ": the inverse kinematics jumps by " + num((q_new - q).cwiseAbs().maxCoeff()) +
                  " rad from the previous point (another arm configuration); the arc cannot be followed smoothly");
    }
    q = q_new;
    // Joint velocities realising the tip's planar twist (vx, vz, and the pitch rate, which is an
    // angular velocity about -y).
    const Eigen::VectorXd qdot = model.planar_joint_velocities(q, vel);
    TrajectoryPoint pt;
    pt.time_from_start = path.start_time + t;
    pt.positions.assign(q.data(), q.data() + q.size());
    pt.velocities.assign(qdot.data(), qdot.data() + qdot.size());
    out.points.push_back(std::move(pt));
  }
  return out;
}

}  // namespace soil_dem::tool
