#include "marl_ik/robot.hpp"

#include "marl_ik/errors.hpp"

#include <console_bridge/console.h>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "validation.hpp"

namespace marl_ik {

namespace {

using detail::fail;

/// Collects urdfdom's console_bridge messages while a parse runs, so that a
/// parse error can quote the parser instead of printing to stderr.
class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!messages.empty()) messages += "; ";
      messages += text;
    }
  }
  std::string messages;
};

std::mutex& console_mutex() {
  static std::mutex m;
  return m;
}

/// Parses URDF text; throws std::runtime_error with the source and urdfdom's message.
urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source) {
  std::lock_guard<std::mutex> lock(console_mutex());
  CapturingOutputHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.messages += std::string(handler.messages.empty() ? "" : "; ") + e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw std::runtime_error("failed to parse URDF '" + source + "': " +
                             (handler.messages.empty() ? "unknown parser error" : handler.messages));
  }
  return model;
}

std::string link_list(const urdf::ModelInterface& model) {
  std::vector<std::string> names;
  for (const auto& [name, link] : model.links_) names.push_back(name);
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

Eigen::Vector3d to_eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

bool is_rotation(KDL::Joint::JointType t) {
  return t == KDL::Joint::RotAxis || t == KDL::Joint::RotX || t == KDL::Joint::RotY ||
         t == KDL::Joint::RotZ;
}

/// The same kinematics with every fixed segment folded into its movable
/// neighbour: leading fixed frames move into the first joint's origin and
/// axis, later ones into the tip frame of the movable segment before them.
/// FK visits one segment per movable joint instead of one per URDF joint.
KDL::Chain merge_fixed_segments(const KDL::Chain& chain) {
  struct Pending {
    std::string name;
    KDL::Joint joint;
    KDL::Frame tip_at_zero;  // the segment's tip frame at q = 0, in its parent's frame
  };
  std::vector<Pending> merged;
  KDL::Frame prefix = KDL::Frame::Identity();
  for (const KDL::Segment& seg : chain.segments) {
    const KDL::Joint& j = seg.getJoint();
    if (j.getType() == KDL::Joint::None) {
      if (merged.empty()) {
        prefix = prefix * seg.getFrameToTip();
      } else {
        merged.back().tip_at_zero = merged.back().tip_at_zero * seg.getFrameToTip();
      }
      continue;
    }
    // The joint's motion is a rotation about (or translation along) a line; the
    // prefix moves that line: origin -> prefix * origin, axis -> prefix.M * axis.
    const KDL::Joint moved(j.getName(), prefix * j.JointOrigin(), prefix.M * j.JointAxis(),
                           is_rotation(j.getType()) ? KDL::Joint::RotAxis : KDL::Joint::TransAxis);
    merged.push_back({seg.getName(), moved, prefix * seg.getFrameToTip()});
    prefix = KDL::Frame::Identity();
  }
  KDL::Chain out;
  for (const Pending& p : merged) out.addSegment(KDL::Segment(p.name, p.joint, p.tip_at_zero));
  return out;
}

}  // namespace

Robot Robot::from_urdf(const std::string& path, const std::string& base_link,
                       const std::string& tip_link) {
  std::ifstream in(path);
  if (!in) {
    if (!std::filesystem::exists(path)) throw FileNotFoundError(path, "URDF file");
    throw std::runtime_error("cannot read URDF file '" + path + "'");
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  Robot robot = from_urdf_string(buffer.str(), base_link, tip_link, path);
  robot.name_ = std::filesystem::path(path).stem().string();
  return robot;
}

Robot Robot::from_urdf_string(const std::string& xml, const std::string& base_link,
                              const std::string& tip_link, const std::string& source) {
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, source);
  for (const auto& [arg, link] : {std::pair{"base_link", base_link}, std::pair{"tip_link", tip_link}}) {
    if (!model->getLink(link)) {
      fail(arg, " '", link, "' is not a link of '", source, "'; links: ", link_list(*model));
    }
  }
  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree)) {
    throw std::runtime_error("kdl_parser could not build a KDL tree from '" + source + "'");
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
  Robot robot;
  robot.chain_ = std::make_shared<KDL::Chain>(merge_fixed_segments(chain));
  for (const KDL::Segment& seg : robot.chain_->segments) {
    robot.joint_names_.push_back(seg.getJoint().getName());
  }
  const int n = robot.n_joints();
  robot.lower_.resize(n);
  robot.upper_.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto joint = model->getJoint(robot.joint_names_[i]);
    if (joint) {
      const urdf::Vector3& axis = joint->axis;
      const double norm = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
      if (!(norm > 1e-12) || !std::isfinite(norm)) {
        fail("joint '", robot.joint_names_[i], "' in '", source, "' has axis (", axis.x, ", ", axis.y, ", ",
             axis.z, "): a movable joint needs a non-zero, finite axis");
      }
    }
    // Revolute and prismatic joints take the URDF's limits. A continuous joint
    // gets [-pi, pi] unless its <limit> gives a range (lower < upper).
    double lo = -M_PI, hi = M_PI;
    if (joint && joint->limits) {
      const bool continuous = joint->type == urdf::Joint::CONTINUOUS;
      if (!continuous || joint->limits->lower < joint->limits->upper) {
        lo = joint->limits->lower;
        hi = joint->limits->upper;
      }
    }
    if (!(lo <= hi)) {
      fail("joint '", robot.joint_names_[i], "' in '", source, "' has lower limit ", lo,
           " above upper limit ", hi);
    }
    robot.lower_[i] = lo;
    robot.upper_[i] = hi;
  }
  robot.rest_ = (robot.lower_.array() <= 0.0 && robot.upper_.array() >= 0.0)
                    .select(Eigen::VectorXd::Zero(n), 0.5 * (robot.lower_ + robot.upper_));
  robot.locked_.assign(n, false);
  robot.base_link_ = base_link;
  robot.tip_link_ = tip_link;
  robot.name_ = model->getName();
  robot.finish();
  return robot;
}

Robot Robot::planar(int n_joints, double length) {
  if (n_joints < 1 || n_joints > kMaxPlanarJoints) {
    fail("n_joints must be in [1, ", kMaxPlanarJoints, "], got ", n_joints);
  }
  detail::require_finite("length", length);
  if (length <= 0.0) fail("length must be > 0, got ", length);
  auto chain = std::make_shared<KDL::Chain>();
  const double link = length / n_joints;
  Robot robot;
  for (int i = 0; i < n_joints; ++i) {
    const std::string name = "joint" + std::to_string(i + 1);
    chain->addSegment(KDL::Segment("link" + std::to_string(i + 1),
                                   KDL::Joint(name, KDL::Joint::RotZ),
                                   KDL::Frame(KDL::Vector(link, 0.0, 0.0))));
    robot.joint_names_.push_back(name);
  }
  robot.chain_ = chain;
  robot.lower_ = Eigen::VectorXd::Constant(n_joints, -M_PI);
  robot.upper_ = Eigen::VectorXd::Constant(n_joints, M_PI);
  robot.rest_ = Eigen::VectorXd::Zero(n_joints);
  robot.locked_.assign(n_joints, false);
  robot.planar_ = true;
  robot.base_link_ = "base";
  robot.tip_link_ = "tip";
  robot.name_ = "planar-" + std::to_string(n_joints);
  robot.finish();
  return robot;
}

Robot Robot::baxter_left_arm() {
  Robot robot = from_urdf_string(baxter_left_arm_urdf(), "base", "left_gripper", "baxter_left_arm.urdf");
  robot.name_ = "baxter_left_arm";
  Eigen::VectorXd neutral(7);
  neutral << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0;
  return robot.with_rest(neutral).with_locked({"left_w2"});
}

Robot Robot::with_rest(const Eigen::VectorXd& rest) const {
  detail::require_size("rest", rest.size(), n_joints());
  detail::require_finite("rest", rest);
  for (int i = 0; i < n_joints(); ++i) {
    if (rest[i] < lower_[i] || rest[i] > upper_[i]) {
      fail("rest[", i, "] (", joint_names_[i], ") = ", rest[i], " is outside the joint limits [",
           lower_[i], ", ", upper_[i], "]");
    }
  }
  Robot copy = *this;
  copy.rest_ = rest;
  return copy;
}

Robot Robot::with_locked(const std::vector<std::string>& names) const {
  Robot copy = *this;
  copy.locked_.assign(n_joints(), false);
  for (const std::string& name : names) {
    const auto it = std::find(joint_names_.begin(), joint_names_.end(), name);
    if (it == joint_names_.end()) {
      std::string all;
      for (const auto& j : joint_names_) all += (all.empty() ? "" : ", ") + j;
      fail("locked joint '", name, "' is not a movable joint of the chain; joints: ", all);
    }
    copy.locked_[it - joint_names_.begin()] = true;
  }
  copy.finish();
  if (copy.n_active() == 0) fail("locked: every joint is locked; at least one must stay free");
  return copy;
}

Robot Robot::with_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) const {
  detail::require_size("lower", lower.size(), n_joints());
  detail::require_size("upper", upper.size(), n_joints());
  detail::require_finite("lower", lower);
  detail::require_finite("upper", upper);
  for (int i = 0; i < n_joints(); ++i) {
    if (lower[i] > upper[i]) {
      fail("lower[", i, "] (", joint_names_[i], ") = ", lower[i], " is above upper[", i, "] = ", upper[i]);
    }
  }
  Robot copy = *this;
  copy.lower_ = lower;
  copy.upper_ = upper;
  copy.rest_ = rest_.cwiseMax(lower).cwiseMin(upper);
  copy.finish();
  return copy;
}

void Robot::finish() {
  active_.clear();
  for (int i = 0; i < n_joints(); ++i) {
    if (!locked_[i]) active_.push_back(i);
  }
  // The first joint's origin, and a bound on the reach from it: the distance
  // between consecutive joint axes' origins does not change when a revolute
  // joint turns, so their sum (plus the stroke of prismatic joints) bounds how
  // far the tip can get. Works on a copy of the chain: KDL joints cache their
  // pose, and other threads may be evaluating the shared chain.
  const KDL::Chain chain = *chain_;
  KDL::Frame f = KDL::Frame::Identity();
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  reach_ = 0.0;
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i) {
    const KDL::Joint& joint = chain.getSegment(i).getJoint();
    const Eigen::Vector3d origin = to_eigen(f * joint.JointOrigin());
    if (i == 0) {
      first_joint_origin_ = origin;
    } else {
      reach_ += (origin - previous).norm();
    }
    if (!is_rotation(joint.getType())) reach_ += std::max(std::abs(lower_[i]), std::abs(upper_[i]));
    previous = origin;
    f = f * chain.getSegment(i).pose(0.0);
  }
  reach_ += (to_eigen(f.p) - previous).norm();
}

Eigen::Vector3d Robot::fk(const Eigen::VectorXd& q) const {
  detail::require_size("q", q.size(), n_joints());
  detail::require_finite("q", q);
  ForwardKinematics fk(*this);
  return fk.position(q);
}

ForwardKinematics::ForwardKinematics(const Robot& robot)
    : chain_(robot.chain()), solver_(chain_), q_(robot.n_joints()) {}

Eigen::Vector3d ForwardKinematics::position(const Eigen::VectorXd& q) {
  q_.data = q;
  solver_.JntToCart(q_, frame_);
  ++evaluations_;
  return to_eigen(frame_.p);
}

}  // namespace marl_ik
