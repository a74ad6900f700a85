// URDF (urdfdom) -> KDL::Tree conversion and the kinematics of the digging arm.
//
// The conversion follows kdl_parser's (ROS robot_model/kdl_parser, BSD): every URDF joint becomes
// the KDL segment of its child link, with the joint axis expressed in the parent link frame at the
// joint origin. Debian's libkdl-parser links roscpp/rosconsole, which the engine must not, hence
// these few lines here instead.
//
// KDL's Eigen members (JntArray::data, Jacobian::data) are only touched through KDL's out-of-line
// element accessors, and no dynamic-size Eigen decomposition or product is used here: Debian's
// liborocos-kdl is built for baseline x86-64 and exports its own Eigen instantiations, while this
// package builds with -march=native (64-byte alignment with AVX-512). Copying KDL's buffers with
// code compiled here faults, and an instantiation exported by both libraries would let the
// dynamic linker bind KDL's calls to ours. `nm -D` of libsoil_dem_engine.so against
// liborocos-kdl.so shows which Eigen symbols both export (keep it to none that allocate or
// vectorise).
#include "soil_dem/tool/robot_model.h"

#include <console_bridge/console.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainfksolvervel_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntarrayvel.hpp>
#include <kdl/segment.hpp>
#include <kdl/tree.hpp>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

namespace soil_dem::tool {

namespace fs = std::filesystem;

namespace {

std::string join(const std::vector<std::string>& items, const std::string& sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Collects urdfdom's console_bridge messages during a parse so that they end up in the Error.
class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source) {
  static std::mutex mutex;  // console_bridge's handler is process-wide
  std::lock_guard<std::mutex> lock(mutex);
  CapturingOutputHandler capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::vector<std::string> why = capture.messages;
    if (!exception.empty()) why.push_back(exception);
    throw Error("URDF '" + source + "' is malformed" + (why.empty() ? std::string() : ": " + join(why, "; ")));
  }
  return model;
}

KDL::Vector to_kdl(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }
KDL::Rotation to_kdl(const urdf::Rotation& r) { return KDL::Rotation::Quaternion(r.x, r.y, r.z, r.w); }
KDL::Frame to_kdl(const urdf::Pose& p) { return KDL::Frame(to_kdl(p.rotation), to_kdl(p.position)); }

Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
    T.translation()(r) = f.p(r);
  }
  return T;
}

Eigen::Isometry3d to_eigen(const urdf::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

KDL::Frame to_kdl(const Eigen::Isometry3d& T) {
  KDL::Frame f;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) f.M(r, c) = T.linear()(r, c);
    f.p(r) = T.translation()(r);
  }
  return f;
}

KDL::Joint to_kdl_joint(const urdf::JointConstSharedPtr& j, const std::string& source) {
  const KDL::Frame F = to_kdl(j->parent_to_joint_origin_transform);
  switch (j->type) {
    case urdf::Joint::FIXED:
      return KDL::Joint(j->name, KDL::Joint::None);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(j->name, F.p, F.M * to_kdl(j->axis), KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC:
      return KDL::Joint(j->name, F.p, F.M * to_kdl(j->axis), KDL::Joint::TransAxis);
    default:
      throw Error("URDF '" + source + "': joint '" + j->name +
                  "' is floating or planar, which the kinematic model does not support");
  }
}

KDL::RigidBodyInertia to_kdl_inertia(const urdf::InertialSharedPtr& i) {
  if (!i) return KDL::RigidBodyInertia();
  const KDL::Frame origin = to_kdl(i->origin);
  const KDL::RotationalInertia at_com(i->ixx, i->iyy, i->izz, i->ixy, i->ixz, i->iyz);
  // KDL wants the rotational inertia about the COM expressed in the link frame.
  return origin.M * KDL::RigidBodyInertia(i->mass, origin.p, at_com);
}

void add_children(const urdf::LinkConstSharedPtr& link, KDL::Tree& tree, const std::string& source) {
  for (const urdf::LinkSharedPtr& child : link->child_links) {
    const urdf::JointConstSharedPtr& j = child->parent_joint;
    const KDL::Segment segment(child->name, to_kdl_joint(j, source), to_kdl(j->parent_to_joint_origin_transform),
                               to_kdl_inertia(child->inertial));
    tree.addSegment(segment, link->name);
    add_children(child, tree, source);
  }
}

bool is_ancestor(const urdf::ModelInterface& model, const std::string& ancestor, const std::string& link) {
  for (urdf::LinkConstSharedPtr l = model.getLink(link); l; l = l->getParent()) {
    if (l->name == ancestor) return true;
  }
  return false;
}

double wrap_angle(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

struct RobotModel::Impl {
  std::string name, source, base_link, bucket_link, tip_link;
  std::vector<std::string> links;
  std::vector<JointInfo> joints;
  KDL::Chain chain_bucket, chain_tip;
  Eigen::Isometry3d bucket_to_tip = Eigen::Isometry3d::Identity();
  TriangleMesh collision_mesh;

  KDL::JntArray to_jnt(const Eigen::VectorXd& q, const char* what) const {
    if (static_cast<std::size_t>(q.size()) != joints.size()) {
      throw Error(std::string(what) + " has " + std::to_string(q.size()) + " values; the chain " + base_link +
                  " -> " + bucket_link + " has " + std::to_string(joints.size()) + " joints (" +
                  join(joint_names()) + ")");
    }
    for (std::size_t i = 0; i < joints.size(); ++i) {
      if (!std::isfinite(q[i])) {
        throw Error(std::string(what) + " of joint '" + joints[i].name + "' is not finite (" + num(q[i]) + ")");
      }
    }
    // Element-wise through KDL's out-of-line accessors: KDL's Eigen storage was built without
    // this package's -march=native, so its buffers must not meet inline Eigen code compiled here
    // (different alignment assumptions; a whole-vector copy faults).
    KDL::JntArray a(static_cast<unsigned>(joints.size()));
    for (unsigned i = 0; i < joints.size(); ++i) a(i) = q[i];
    return a;
  }
  std::vector<std::string> joint_names() const {
    std::vector<std::string> n;
    for (const JointInfo& j : joints) n.push_back(j.name);
    return n;
  }
};

RobotModel::RobotModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::RobotModel(const RobotModel& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
RobotModel& RobotModel::operator=(const RobotModel& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
RobotModel::~RobotModel() = default;

RobotModel RobotModel::from_file(const std::string& urdf_path, const RobotModelOptions& options) {
  std::error_code ec;
  if (!fs::exists(urdf_path, ec)) throw Error("URDF file '" + urdf_path + "' does not exist");
  std::ifstream in(urdf_path);
  if (!in || fs::is_directory(urdf_path, ec)) throw Error("URDF file '" + urdf_path + "' cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error("URDF file '" + urdf_path + "' cannot be read");
  const std::string dir = fs::absolute(fs::path(urdf_path), ec).parent_path().string();
  return from_string(ss.str(), urdf_path, options, dir);
}

RobotModel RobotModel::from_string(const std::string& urdf_xml, const std::string& source_name,
                                   const RobotModelOptions& options, const std::string& base_dir) {
  auto impl = std::make_unique<Impl>();
  impl->source = source_name;
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(urdf_xml, source_name);
  impl->name = model->getName();
  for (const auto& kv : model->links_) impl->links.push_back(kv.first);
  std::sort(impl->links.begin(), impl->links.end());
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw Error("URDF '" + source_name + "' has no root link");

  auto require_link = [&](const std::string& link, const std::string& role) {
    if (!model->getLink(link)) {
      throw Error("URDF '" + source_name + "' has no link '" + link + "' (" + role + "); its links are: " +
                  join(impl->links));
    }
  };
  impl->base_link = options.base_link.empty() ? root->name : options.base_link;
  impl->bucket_link = options.bucket_link;
  require_link(impl->base_link, "base link");
  require_link(impl->bucket_link, "bucket link");
  if (!is_ancestor(*model, impl->base_link, impl->bucket_link)) {
    throw Error("URDF '" + source_name + "': bucket link '" + impl->bucket_link + "' is not below base link '" +
                impl->base_link + "'");
  }
  if (!options.tip_link.empty()) {
    impl->tip_link = options.tip_link;
    require_link(impl->tip_link, "tip link");
  } else if (model->getLink("bucket_tip") && is_ancestor(*model, impl->bucket_link, "bucket_tip")) {
    impl->tip_link = "bucket_tip";
  } else {
    impl->tip_link = impl->bucket_link;
  }
  if (!is_ancestor(*model, impl->bucket_link, impl->tip_link)) {
    throw Error("URDF '" + source_name + "': tip link '" + impl->tip_link + "' is not below bucket link '" +
                impl->bucket_link + "'");
  }

  KDL::Tree tree(root->name);
  add_children(root, tree, source_name);
  if (!tree.getChain(impl->base_link, impl->bucket_link, impl->chain_bucket)) {
    throw Error("URDF '" + source_name + "': no kinematic chain from '" + impl->base_link + "' to '" +
                impl->bucket_link + "'");
  }
  KDL::Chain bucket_to_tip;
  tree.getChain(impl->bucket_link, impl->tip_link, bucket_to_tip);
  if (bucket_to_tip.getNrOfJoints() != 0) {
    throw Error("URDF '" + source_name + "': tip link '" + impl->tip_link + "' must be fixed to bucket link '" +
                impl->bucket_link + "' (there are movable joints between them)");
  }
  KDL::Frame f_tip = KDL::Frame::Identity();
  for (unsigned i = 0; i < bucket_to_tip.getNrOfSegments(); ++i) f_tip = f_tip * bucket_to_tip.getSegment(i).pose(0.0);
  impl->bucket_to_tip = to_eigen(f_tip);
  impl->chain_tip = impl->chain_bucket;
  impl->chain_tip.addChain(bucket_to_tip);

  for (unsigned i = 0; i < impl->chain_bucket.getNrOfSegments(); ++i) {
    const KDL::Joint& kj = impl->chain_bucket.getSegment(i).getJoint();
    if (kj.getType() == KDL::Joint::None) continue;
    const urdf::JointConstSharedPtr uj = model->getJoint(kj.getName());
    JointInfo info;
    info.name = kj.getName();
    info.continuous = uj->type == urdf::Joint::CONTINUOUS;
    if (uj->limits) {
      info.velocity_limit = uj->limits->velocity;
      info.effort_limit = uj->limits->effort;
      if (!info.continuous) {
        info.lower = uj->limits->lower;
        info.upper = uj->limits->upper;
      }
    }
    if (!info.continuous && !(info.lower <= info.upper)) {
      throw Error("URDF '" + source_name + "': joint '" + info.name + "' has lower limit " + num(info.lower) +
                  " above its upper limit " + num(info.upper));
    }
    impl->joints.push_back(info);
  }

  if (options.load_collision_mesh) {
    ResourceLocator loc;
    loc.base_dir = base_dir;
    loc.package_root = !options.package_root.empty() ? options.package_root : find_package_root(base_dir);
    const urdf::LinkConstSharedPtr bucket = model->getLink(impl->bucket_link);
    std::vector<urdf::CollisionSharedPtr> collisions = bucket->collision_array;
    if (collisions.empty() && bucket->collision) collisions.push_back(bucket->collision);
    for (const urdf::CollisionSharedPtr& c : collisions) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::MESH) continue;
      const auto* m = static_cast<const urdf::Mesh*>(c->geometry.get());
      try {
        impl->collision_mesh.append(load_urdf_mesh(m->filename, Eigen::Vector3d(m->scale.x, m->scale.y, m->scale.z),
                                                   to_eigen(c->origin), loc));
      } catch (const Error& e) {
        throw Error("URDF '" + source_name + "', link '" + impl->bucket_link + "' collision: " + e.what());
      }
    }
  }
  return RobotModel(std::move(impl));
}

const std::string& RobotModel::name() const { return impl_->name; }
const std::string& RobotModel::source() const { return impl_->source; }
const std::string& RobotModel::base_link() const { return impl_->base_link; }
const std::string& RobotModel::bucket_link() const { return impl_->bucket_link; }
const std::string& RobotModel::tip_link() const { return impl_->tip_link; }
std::vector<std::string> RobotModel::link_names() const { return impl_->links; }
const std::vector<JointInfo>& RobotModel::joints() const { return impl_->joints; }
std::size_t RobotModel::num_joints() const { return impl_->joints.size(); }
std::vector<std::string> RobotModel::joint_names() const { return impl_->joint_names(); }
const Eigen::Isometry3d& RobotModel::bucket_to_tip() const { return impl_->bucket_to_tip; }
const TriangleMesh& RobotModel::bucket_collision_mesh() const { return impl_->collision_mesh; }

std::size_t RobotModel::joint_index(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->joints.size(); ++i) {
    if (impl_->joints[i].name == name) return i;
  }
  throw Error("unknown joint '" + name + "' (the joints of " + impl_->source + " from " + impl_->base_link + " to " +
              impl_->bucket_link + " are: " + join(joint_names()) + ")");
}

Eigen::VectorXd RobotModel::joint_vector(const std::vector<std::string>& names, const std::vector<double>& values) const {
  if (names.size() != values.size()) {
    throw Error(std::to_string(names.size()) + " joint names but " + std::to_string(values.size()) + " values");
  }
  Eigen::VectorXd q(num_joints());
  std::vector<bool> seen(num_joints(), false);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::size_t i = joint_index(names[k]);
    if (seen[i]) throw Error("joint '" + names[k] + "' is given twice");
    seen[i] = true;
    q[i] = values[k];
  }
  std::vector<std::string> missing;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (!seen[i]) missing.push_back(impl_->joints[i].name);
  }
  if (!missing.empty()) throw Error("no value for joint(s) " + join(missing));
  return q;
}

Eigen::VectorXd RobotModel::mid_configuration() const {
  Eigen::VectorXd q(num_joints());
  for (std::size_t i = 0; i < num_joints(); ++i) {
    const JointInfo& j = impl_->joints[i];
    q[i] = (std::isfinite(j.lower) && std::isfinite(j.upper)) ? 0.5 * (j.lower + j.upper) : 0.0;
  }
  return q;
}

void RobotModel::check_limits(const Eigen::VectorXd& q, double tolerance) const {
  impl_->to_jnt(q, "joint position vector");
  for (std::size_t i = 0; i < num_joints(); ++i) {
    const JointInfo& j = impl_->joints[i];
    if (q[i] < j.lower - tolerance || q[i] > j.upper + tolerance) {
      throw Error("joint '" + j.name + "' position " + num(q[i]) + " is outside its limits [" + num(j.lower) + ", " +
                  num(j.upper) + "]");
    }
  }
}

bool RobotModel::within_limits(const Eigen::VectorXd& q, double tolerance) const {
  try {
    check_limits(q, tolerance);
    return true;
  } catch (const Error&) {
    return false;
  }
}

Eigen::Isometry3d RobotModel::bucket_pose(const Eigen::VectorXd& q) const {
  KDL::ChainFkSolverPos_recursive fk(impl_->chain_bucket);
  KDL::Frame f;
  if (fk.JntToCart(impl_->to_jnt(q, "joint position vector"), f) < 0) throw Error("forward kinematics failed");
  return to_eigen(f);
}

Eigen::Isometry3d RobotModel::tip_pose(const Eigen::VectorXd& q) const {
  KDL::ChainFkSolverPos_recursive fk(impl_->chain_tip);
  KDL::Frame f;
  if (fk.JntToCart(impl_->to_jnt(q, "joint position vector"), f) < 0) throw Error("forward kinematics failed");
  return to_eigen(f);
}

namespace {
Twist twist_of(const KDL::Chain& chain, const KDL::JntArray& q, const KDL::JntArray& qdot) {
  KDL::ChainFkSolverVel_recursive fk(chain);
  KDL::FrameVel fv;
  if (fk.JntToCart(KDL::JntArrayVel(q, qdot), fv) < 0) throw Error("velocity kinematics failed");
  const KDL::Twist t = fv.GetTwist();  // velocity of the frame origin and angular velocity, base coordinates
  Twist out;
  out.linear = Eigen::Vector3d(t.vel.x(), t.vel.y(), t.vel.z());
  out.angular = Eigen::Vector3d(t.rot.x(), t.rot.y(), t.rot.z());
  return out;
}
}  // namespace

Twist RobotModel::bucket_twist(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
  return twist_of(impl_->chain_bucket, impl_->to_jnt(q, "joint position vector"),
                  impl_->to_jnt(qdot, "joint velocity vector"));
}

Twist RobotModel::tip_twist(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
  return twist_of(impl_->chain_tip, impl_->to_jnt(q, "joint position vector"),
                  impl_->to_jnt(qdot, "joint velocity vector"));
}

namespace {
// KDL's Jacobian is that of the chain's last frame origin, in the base frame.
Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian_of(const KDL::Chain& chain, const KDL::JntArray& q) {
  KDL::ChainJntToJacSolver solver(chain);
  KDL::Jacobian jac(q.rows());
  if (solver.JntToJac(q, jac) < 0) throw Error("Jacobian failed");
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, q.rows());
  for (unsigned r = 0; r < 6; ++r) {
    for (unsigned c = 0; c < q.rows(); ++c) J(r, c) = jac(r, c);
  }
  return J;
}
}  // namespace

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::tip_jacobian(const Eigen::VectorXd& q) const {
  return jacobian_of(impl_->chain_tip, impl_->to_jnt(q, "joint position vector"));
}

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::bucket_jacobian(const Eigen::VectorXd& q) const {
  return jacobian_of(impl_->chain_bucket, impl_->to_jnt(q, "joint position vector"));
}

Eigen::VectorXd RobotModel::joint_torques(const Eigen::VectorXd& q, const Vec3& force_world,
                                          const Vec3& torque_world) const {
  if (!force_world.allFinite() || !torque_world.allFinite()) throw Error("bucket wrench is not finite");
  // The bucket chain's Jacobian is taken at the bucket link origin, the point the torque is
  // about, so the wrench maps without shifting its reference point. Fixed-size products only
  // (see the top of the file).
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = bucket_jacobian(q);
  Eigen::VectorXd tau(num_joints());
  for (Eigen::Index c = 0; c < tau.size(); ++c) {
    const Eigen::Matrix<double, 6, 1> col = J.col(c);
    tau[c] = col.head<3>().dot(force_world) + col.tail<3>().dot(torque_world);
  }
  return tau;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> RobotModel::tip_planar_jacobian(const Eigen::VectorXd& q) const {
  KDL::ChainJntToJacSolver solver(impl_->chain_tip);
  KDL::Jacobian jac(num_joints());
  if (solver.JntToJac(impl_->to_jnt(q, "joint position vector"), jac) < 0) throw Error("Jacobian failed");
  Eigen::Matrix<double, 3, Eigen::Dynamic> Jp(3, num_joints());
  for (unsigned c = 0; c < num_joints(); ++c) {
    Jp(0, c) = jac(0, c);
    Jp(1, c) = jac(2, c);
    Jp(2, c) = -jac(4, c);  // pitch is a rotation about -y
  }
  return Jp;
}

Eigen::VectorXd RobotModel::planar_joint_velocities(const Eigen::VectorXd& q, const Eigen::Vector3d& v) const {
  const Eigen::Matrix<double, 3, Eigen::Dynamic> Jp = tip_planar_jacobian(q);
  const Eigen::Matrix3d A = Jp * Jp.transpose();
  return Jp.transpose() * A.fullPivLu().solve(v);
}

RobotModel::PlanarPose RobotModel::tip_planar_pose(const Eigen::VectorXd& q) const {
  const Eigen::Isometry3d T = tip_pose(q);
  PlanarPose p;
  p.x = T.translation().x();
  p.z = T.translation().z();
  p.pitch = std::atan2(T.linear()(2, 0), T.linear()(0, 0));
  return p;
}

Eigen::Isometry3d RobotModel::planar_to_isometry(const PlanarPose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p.pitch, -Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x, 0.0, p.z);
  return T;
}

Eigen::VectorXd RobotModel::solve_tip_ik(const PlanarPose& target, const Eigen::VectorXd& q_seed,
                                         const IkOptions& options) const {
  if (!std::isfinite(target.x) || !std::isfinite(target.z) || !std::isfinite(target.pitch)) {
    throw Error("IK target (" + num(target.x) + ", " + num(target.z) + ", pitch " + num(target.pitch) +
                ") is not finite");
  }
  impl_->to_jnt(q_seed, "IK seed");
  Eigen::Matrix<double, 6, 1> L;
  L << 1, 0, 1, 0, 1, 0;  // x, z and the rotation about y: the arm plane
  // eps is on the weighted squared error; set below reach so that the solver stops on its
  // increment test and the residual is judged here.
  KDL::ChainIkSolverPos_LMA solver(impl_->chain_tip, L, 1e-30, options.max_iterations, 1e-15);
  Eigen::Isometry3d goal = planar_to_isometry(target);
  // Keep the off-plane coordinate of the arm (not weighted anyway).
  goal.translation().y() = tip_pose(q_seed).translation().y();
  const KDL::Frame goal_kdl = to_kdl(goal);

  std::vector<Eigen::VectorXd> seeds{q_seed, mid_configuration()};
  const std::size_t n = num_joints();
  if (n <= 4) {  // a coarse grid inside the limits
    std::size_t count = 1;
    for (std::size_t i = 0; i < n; ++i) count *= 3;
    for (std::size_t k = 0; k < count; ++k) {
      Eigen::VectorXd q = mid_configuration();
      std::size_t code = k;
      for (std::size_t i = 0; i < n; ++i, code /= 3) {
        const JointInfo& j = impl_->joints[i];
        if (std::isfinite(j.lower) && std::isfinite(j.upper)) {
          q[i] = j.lower + (0.2 + 0.3 * static_cast<double>(code % 3)) * (j.upper - j.lower);
        } else {
          q[i] = -2.0 + 2.0 * static_cast<double>(code % 3);
        }
      }
      seeds.push_back(q);
    }
  }
  Eigen::VectorXd outside_limits;  // a solution of the pose that violates the limits
  double best_err = std::numeric_limits<double>::infinity(), best_pos = best_err, best_rot = best_err;
  for (const Eigen::VectorXd& seed : seeds) {
    KDL::JntArray q_out(n);
    solver.CartToJnt(impl_->to_jnt(seed, "IK seed"), goal_kdl, q_out);
    Eigen::VectorXd q(n);
    for (unsigned i = 0; i < n; ++i) q[i] = q_out(i);
    if (!q.allFinite()) continue;
    // Bring revolute angles back into their limits where a 2 pi shift does so.
    for (std::size_t i = 0; i < n; ++i) {
      const JointInfo& j = impl_->joints[i];
      while (q[i] > j.upper && q[i] - 2 * M_PI >= j.lower) q[i] -= 2 * M_PI;
      while (q[i] < j.lower && q[i] + 2 * M_PI <= j.upper) q[i] += 2 * M_PI;
    }
    // KDL's rotation error (through the equivalent angle) resolves angles to ~1e-9 rad only;
    // a few Newton steps on the planar residual with the KDL Jacobian finish the job.
    PlanarPose got = tip_planar_pose(q);
    for (int it = 0; it < 8; ++it) {
      const Eigen::Vector3d r(target.x - got.x, target.z - got.z, wrap_angle(target.pitch - got.pitch));
      if (r.head<2>().norm() < 1e-13 && std::abs(r[2]) < 1e-13) break;
      if (r.norm() > 1e-3) break;  // not converged: let the seed loop go on
      q += planar_joint_velocities(q, r);  // a Newton step: the same linear map
      got = tip_planar_pose(q);
    }
    const double pos = std::hypot(got.x - target.x, got.z - target.z);
    const double rot = std::abs(wrap_angle(got.pitch - target.pitch));
    if (pos <= options.position_tolerance && rot <= options.orientation_tolerance) {
      if (!options.check_limits || within_limits(q)) return q;
      if (outside_limits.size() == 0) outside_limits = q;
    } else if (pos + rot < best_err) {
      best_err = pos + rot, best_pos = pos, best_rot = rot;
    }
  }
  std::ostringstream os;
  os << "tip target (x " << num(target.x) << ", z " << num(target.z) << ", pitch " << num(target.pitch)
     << ") is not reachable by " << impl_->base_link << " -> " << impl_->tip_link << " of " << impl_->source;
  if (outside_limits.size()) {
    os << " within the joint limits; a solution has";
    for (std::size_t i = 0; i < n; ++i) {
      const JointInfo& j = impl_->joints[i];
      if (outside_limits[i] < j.lower - 1e-12 || outside_limits[i] > j.upper + 1e-12) {
        os << " " << j.name << " = " << num(outside_limits[i]) << " outside [" << num(j.lower) << ", "
           << num(j.upper) << "]";
      }
    }
  } else if (std::isfinite(best_err)) {
    os << " (smallest residual " << num(best_pos) << " m, " << num(best_rot) << " rad)";
  }
  throw Error(os.str());
}

double RobotModel::max_point_speed(double reach_m) const {
  const std::vector<JointInfo>& js = joints();
  const std::size_t n = js.size();
  for (const JointInfo& j : js)
    if (!(j.velocity_limit > 0) || !std::isfinite(j.velocity_limit)) return std::numeric_limits<double>::infinity();
  if (n == 0) return 0.0;
  const int per_joint = std::max(2, static_cast<int>(std::floor(std::pow(2000.0, 1.0 / static_cast<double>(n)))));
  Eigen::VectorXd q(static_cast<Eigen::Index>(n));
  double best = 0;
  std::vector<int> idx(n, 0);
  for (bool more = true; more;) {
    for (std::size_t k = 0; k < n; ++k) {
      const bool bounded = !js[k].continuous && std::isfinite(js[k].lower) && std::isfinite(js[k].upper);
      const double lo = bounded ? js[k].lower : -M_PI, hi = bounded ? js[k].upper : M_PI;
      q[static_cast<Eigen::Index>(k)] = lo + (hi - lo) * idx[k] / (per_joint - 1);
    }
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = bucket_jacobian(q);
    double v = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Index c = static_cast<Eigen::Index>(k);
      v += js[k].velocity_limit * (J.block<3, 1>(0, c).norm() + J.block<3, 1>(3, c).norm() * reach_m);
    }
    best = std::max(best, v);
    more = false;
    for (std::size_t k = 0; k < n && !more; ++k) {
      if (++idx[k] < per_joint) more = true;
      else idx[k] = 0;
    }
  }
  return 1.05 * best;
}

}  // namespace soil_dem::tool
