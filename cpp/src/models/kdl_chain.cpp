#include "marl_ik/models/kdl_chain.hpp"

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_set>
#include <utility>
#include <vector>

#include "marl_ik/errors.hpp"
#include "marl_ik/log.hpp"
#include "../console_capture.hpp"
#include "../validation.hpp"
#include "urdf_loading.hpp"

namespace marl_ik {

using detail::kParserPadding;
using detail::parse_urdf;
using detail::link_list;
using detail::merge_fixed_segments;
using detail::check_urdf_text;
using detail::check_link_tree;
using detail::LinkCycleBreaker;
using detail::check_chain_joints;
using detail::resolve_mimic_joints;
using detail::check_joint_axes;
using detail::set_joint_limits;

namespace {

using detail::fail;

Eigen::Vector3d to_eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

/// The same frame as an Eigen isometry, entry for entry.
Eigen::Isometry3d to_isometry(const KDL::Frame& f) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = f.M(i, j);
  }
  out.translation() = to_eigen(f.p);
  return out;
}

bool is_rotation(KDL::Joint::JointType t) {
  return t == KDL::Joint::RotAxis || t == KDL::Joint::RotX || t == KDL::Joint::RotY ||
         t == KDL::Joint::RotZ;
}

/// The chain's joint values for actuator values q (size n_joints): q itself without
/// a coupling, else multiplier * q[actuator] + offset per chain joint.
void expand(const std::vector<JointCoupling>& coupling, const Eigen::VectorXd& q, Eigen::VectorXd& out) {
  if (coupling.empty()) {
    out = q;
    return;
  }
  for (std::size_t k = 0; k < coupling.size(); ++k) {
    const JointCoupling& c = coupling[k];
    out[static_cast<Eigen::Index>(k)] = c.multiplier * q[c.actuator] + c.offset;
  }
}

/// One thread's evaluation state: its own chain copy, FK solver and buffers.
class KdlWorkspace : public ForwardModelWorkspace {
 public:
  KdlWorkspace(const KDL::Chain& chain, const std::vector<JointCoupling>& coupling)
      : chain_(chain), coupling_(coupling), solver_(chain_), q_(chain.getNrOfJoints()) {}

  Eigen::Vector3d tip(const Eigen::VectorXd& q) override {
    expand(coupling_, q, q_.data);
    solver_.JntToCart(q_, frame_);
    return to_eigen(frame_.p);
  }

  /// The same forward kinematics as tip(): the tip frame of the chain's last segment.
  Eigen::Isometry3d frame(const Eigen::VectorXd& q) override {
    expand(coupling_, q, q_.data);
    solver_.JntToCart(q_, frame_);
    return to_isometry(frame_);
  }

  Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int) override {
    expand(coupling_, q, q_.data);
    const unsigned n = chain_.getNrOfSegments();
    Eigen::Matrix3Xd out(3, n + 2);
    out.col(0).setZero();
    KDL::Frame f = KDL::Frame::Identity();
    for (unsigned i = 0; i < n; ++i) {
      const KDL::Segment& seg = chain_.getSegment(i);
      out.col(i + 1) = to_eigen(f * seg.getJoint().JointOrigin());
      f = f * seg.pose(q_(i));
    }
    out.col(n + 1) = to_eigen(f.p);
    return out;
  }

 private:
  KDL::Chain chain_;  // this workspace's own copy; declared before solver_, which refers to it
  std::vector<JointCoupling> coupling_;
  KDL::ChainFkSolverPos_recursive solver_;
  KDL::JntArray q_;
  KDL::Frame frame_;
};

}  // namespace

KdlChainModel::KdlChainModel(KDL::Chain chain, std::string content, std::vector<JointCoupling> coupling)
    : chain_(std::move(chain)), content_(std::move(content)), coupling_(std::move(coupling)) {
  const int joints = static_cast<int>(chain_.getNrOfJoints());
  if (coupling_.empty()) {
    n_actuators_ = joints;
    return;
  }
  if (static_cast<int>(coupling_.size()) != joints) {
    fail("coupling must have one entry per chain joint (", joints, "), got ", coupling_.size());
  }
  std::vector<bool> used(coupling_.size(), false);
  for (std::size_t k = 0; k < coupling_.size(); ++k) {
    const JointCoupling& c = coupling_[k];
    if (c.actuator < 0 || c.actuator >= joints) {
      fail("coupling[", k, "].actuator must be in [0, ", joints, "), got ", c.actuator);
    }
    detail::require_finite("coupling[" + std::to_string(k) + "].multiplier", c.multiplier);
    detail::require_finite("coupling[" + std::to_string(k) + "].offset", c.offset);
    used[c.actuator] = true;
    n_actuators_ = std::max(n_actuators_, c.actuator + 1);
  }
  for (int a = 0; a < n_actuators_; ++a) {
    if (!used[a]) fail("coupling: actuator ", a, " drives no joint; actuators must be 0 .. n - 1");
  }
}

std::unique_ptr<ForwardModelWorkspace> KdlChainModel::workspace() const {
  return std::make_unique<KdlWorkspace>(chain_, coupling_);
}

std::optional<ReachBound> KdlChainModel::reach_bound(const Eigen::VectorXd& actuator_lower,
                                                     const Eigen::VectorXd& actuator_upper) const {
  // The range of each chain joint: a mimic joint's is its leader's, scaled and shifted.
  Eigen::VectorXd lower(chain_.getNrOfJoints()), upper(chain_.getNrOfJoints());
  expand(coupling_, actuator_lower, lower);
  expand(coupling_, actuator_upper, upper);
  // The distance between consecutive joint axes' origins does not change when a
  // revolute joint turns, so their sum (plus the stroke of prismatic joints)
  // bounds how far the tip can get. Works on a copy of the chain: KDL joints
  // cache their pose, and other threads may be evaluating this model.
  const KDL::Chain chain = chain_;
  ReachBound bound;
  KDL::Frame f = KDL::Frame::Identity();
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
    const KDL::Joint& joint = chain.getSegment(i).getJoint();
    const Eigen::Vector3d origin = to_eigen(f * joint.JointOrigin());
    if (i == 0) {
      bound.origin = origin;
    } else {
      bound.reach += (origin - previous).norm();
    }
    if (!is_rotation(joint.getType())) bound.reach += std::max(std::abs(lower[i]), std::abs(upper[i]));
    previous = origin;
    f = f * chain.getSegment(i).pose(0.0);
  }
  bound.reach += (to_eigen(f.p) - previous).norm();
  return bound;
}

const KDL::Chain* kdl_chain(const Robot& robot) {
  const auto* model = dynamic_cast<const KdlChainModel*>(&robot.model());
  return model ? &model->chain() : nullptr;
}

Robot Robot::from_urdf(const std::string& path, const std::string& base_link,
                       const std::string& tip_link) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IsADirectoryError(path, "URDF path");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!std::filesystem::exists(path, ec)) throw FileNotFoundError(path, "URDF file");
    throw std::runtime_error("cannot read URDF file '" + path + "'");
  }
  // Reads at most one chunk past the allowed size, so that /dev/zero or a runaway file
  // ends early (from_urdf_string then refuses the size).
  std::string text;
  char chunk[1 << 16];
  while (text.size() <= kMaxUrdfBytes && in.read(chunk, sizeof chunk).gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error("cannot read URDF file '" + path + "'");
  Robot robot = from_urdf_string(text, base_link, tip_link, path);
  robot.name_ = std::filesystem::path(path).stem().string();
  return robot;
}

Robot Robot::from_urdf_string(const std::string& xml, const std::string& base_link,
                              const std::string& tip_link, const std::string& source) {
  check_urdf_text(xml, source);
  detail::ConsoleCapture capture;  // console_bridge output of the whole load goes to log_message()
  const urdf::ModelInterfaceSharedPtr model =
      parse_urdf(xml + std::string(kParserPadding, '\0'), source, capture);
  const LinkCycleBreaker free_loops{*model};
  for (const auto& [arg, link] : {std::pair{"base_link", base_link}, std::pair{"tip_link", tip_link}}) {
    if (!model->getLink(link)) {
      fail(arg, " '", link, "' is not a link of '", source, "'; links: ", link_list(*model));
    }
  }
  check_link_tree(*model, source);
  // kdl_parser warns of a root link's inertia through rosconsole (on stderr, out of
  // reach of the capture) and ignores it; drop it here and say so to the log instead.
  if (model->root_link_ && model->root_link_->inertial) {
    log_message(LogLevel::Warning, "The root link " + model->root_link_->name +
                                       " has an inertia specified in the URDF, but KDL does not support a root "
                                       "link with an inertia; it is ignored ('" + source + "')");
    model->root_link_->inertial.reset();
  }
  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree)) {
    const std::string messages = capture.take();
    throw std::runtime_error("kdl_parser could not build a KDL tree from '" + source + "'" +
                             (messages.empty() ? "" : ": " + messages));
  }
  KDL::Chain chain;
  if (!tree.getChain(base_link, tip_link, chain)) {
    fail("no kinematic chain from base_link '", base_link, "' to tip_link '", tip_link, "' in '",
         source, "'");
  }
  if (chain.getNrOfJoints() == 0) {
    fail("the chain from '", base_link, "' to '", tip_link, "' in '", source,
         "' has no movable joint");
  }
  check_chain_joints(chain, *model, source);
  KDL::Chain compact = merge_fixed_segments(chain);
  std::vector<std::string> chain_joints;
  for (const KDL::Segment& seg : compact.segments) chain_joints.push_back(seg.getJoint().getName());
  check_joint_axes(chain_joints, *model, source);
  ArmDescription arm;
  std::vector<JointCoupling> coupling;
  resolve_mimic_joints(chain_joints, *model, source, arm.joint_names, coupling);
  set_joint_limits(*model, source, arm);
  arm.base_link = base_link;
  arm.tip_link = tip_link;
  arm.name = model->getName();
  auto kdl = std::make_shared<KdlChainModel>(std::move(compact),
                                             "urdf\n" + base_link + "\n" + tip_link + "\n" + xml,
                                             std::move(coupling));
  return from_model(std::move(kdl), std::move(arm));
}

Robot Robot::planar(int n_joints, double length) {
  if (n_joints < 1 || n_joints > kMaxPlanarJoints) {
    fail("n_joints must be in [1, ", kMaxPlanarJoints, "], got ", n_joints);
  }
  detail::require_finite("length", length);
  if (length <= 0.0) fail("length must be > 0, got ", length);
  if (length > kMaxReach) fail("length must be at most ", kMaxReach, " m (Robot::kMaxReach), got ", length);
  KDL::Chain chain;
  const double link = length / n_joints;
  ArmDescription arm;
  for (int i = 0; i < n_joints; ++i) {
    const std::string name = "joint" + std::to_string(i + 1);
    chain.addSegment(KDL::Segment("link" + std::to_string(i + 1), KDL::Joint(name, KDL::Joint::RotZ),
                                  KDL::Frame(KDL::Vector(link, 0.0, 0.0))));
    arm.joint_names.push_back(name);
  }
  arm.lower = Eigen::VectorXd::Constant(n_joints, -M_PI);
  arm.upper = Eigen::VectorXd::Constant(n_joints, M_PI);
  arm.rest = Eigen::VectorXd::Zero(n_joints);
  arm.dims = 2;
  arm.name = "planar-" + std::to_string(n_joints);
  std::ostringstream content;
  content.precision(17);
  content << "planar " << n_joints << " " << length;
  return from_model(std::make_shared<KdlChainModel>(std::move(chain), content.str()), std::move(arm));
}

Robot Robot::baxter_left_arm() {
  Robot robot = from_urdf_string(baxter_left_arm_urdf(), "base", "left_gripper", "baxter_left_arm.urdf");
  robot.name_ = "baxter_left_arm";
  Eigen::VectorXd neutral(7);
  neutral << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  return robot.with_rest(neutral).with_locked({"left_w2"});
}

}  // namespace marl_ik
