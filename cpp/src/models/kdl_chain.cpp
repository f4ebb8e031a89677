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
#include <sstream>

#include "marl_ik/errors.hpp"
#include "marl_ik/log.hpp"
#include "../console_capture.hpp"
#include "../validation.hpp"

namespace marl_ik {

namespace {

using detail::fail;

Eigen::Vector3d to_eigen(const KDL::Vector& v) { return {v.x(), v.y(), v.z()}; }

bool is_rotation(KDL::Joint::JointType t) {
  return t == KDL::Joint::RotAxis || t == KDL::Joint::RotX || t == KDL::Joint::RotY ||
         t == KDL::Joint::RotZ;
}

/// One thread's evaluation state: its own chain copy, FK solver and buffers.
class KdlWorkspace : public ForwardModelWorkspace {
 public:
  explicit KdlWorkspace(const KDL::Chain& chain) : chain_(chain), solver_(chain_), q_(chain.getNrOfJoints()) {}

  Eigen::Vector3d tip(const Eigen::VectorXd& q) override {
    q_.data = q;
    solver_.JntToCart(q_, frame_);
    return to_eigen(frame_.p);
  }

  Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int) override {
    const unsigned n = chain_.getNrOfSegments();
    Eigen::Matrix3Xd out(3, n + 2);
    out.col(0).setZero();
    KDL::Frame f = KDL::Frame::Identity();
    for (unsigned i = 0; i < n; ++i) {
      const KDL::Segment& seg = chain_.getSegment(i);
      out.col(i + 1) = to_eigen(f * seg.getJoint().JointOrigin());
      f = f * seg.pose(q[i]);
    }
    out.col(n + 1) = to_eigen(f.p);
    return out;
  }

 private:
  KDL::Chain chain_;  // this workspace's own copy; declared before solver_, which refers to it
  KDL::ChainFkSolverPos_recursive solver_;
  KDL::JntArray q_;
  KDL::Frame frame_;
};

/// Parses URDF text; throws std::runtime_error with the source and urdfdom's
/// message, which `capture` (alive for the whole load) has collected.
urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source,
                                         detail::ConsoleCapture& capture) {
  urdf::ModelInterfaceSharedPtr model;
  std::string error;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!model) {
    std::string messages = capture.take();
    if (!error.empty()) messages += (messages.empty() ? "" : "; ") + error;
    throw std::runtime_error("failed to parse URDF '" + source + "': " +
                             (messages.empty() ? "unknown parser error" : messages));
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

KdlChainModel::KdlChainModel(KDL::Chain chain, std::string content)
    : chain_(std::move(chain)), content_(std::move(content)) {}

std::unique_ptr<ForwardModelWorkspace> KdlChainModel::workspace() const {
  return std::make_unique<KdlWorkspace>(chain_);
}

std::optional<ReachBound> KdlChainModel::reach_bound(const Eigen::VectorXd& lower,
                                                     const Eigen::VectorXd& upper) const {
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
  detail::ConsoleCapture capture;  // console_bridge output of the whole load goes to log_message()
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, source, capture);
  for (const auto& [arg, link] : {std::pair{"base_link", base_link}, std::pair{"tip_link", tip_link}}) {
    if (!model->getLink(link)) {
      fail(arg, " '", link, "' is not a link of '", source, "'; links: ", link_list(*model));
    }
  }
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
  KDL::Chain compact = merge_fixed_segments(chain);
  ArmDescription arm;
  for (const KDL::Segment& seg : compact.segments) arm.joint_names.push_back(seg.getJoint().getName());
  const int n = static_cast<int>(arm.joint_names.size());
  arm.lower.resize(n);
  arm.upper.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto joint = model->getJoint(arm.joint_names[i]);
    if (joint) {
      const urdf::Vector3& axis = joint->axis;
      const double norm = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
      if (!(norm > 1e-12) || !std::isfinite(norm)) {
        fail("joint '", arm.joint_names[i], "' in '", source, "' has axis (", axis.x, ", ", axis.y, ", ",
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
      fail("joint '", arm.joint_names[i], "' in '", source, "' has lower limit ", lo,
           " above upper limit ", hi);
    }
    arm.lower[i] = lo;
    arm.upper[i] = hi;
  }
  arm.base_link = base_link;
  arm.tip_link = tip_link;
  arm.name = model->getName();
  auto kdl = std::make_shared<KdlChainModel>(std::move(compact),
                                             "urdf\n" + base_link + "\n" + tip_link + "\n" + xml);
  return from_model(std::move(kdl), std::move(arm));
}

Robot Robot::planar(int n_joints, double length) {
  if (n_joints < 1 || n_joints > kMaxPlanarJoints) {
    fail("n_joints must be in [1, ", kMaxPlanarJoints, "], got ", n_joints);
  }
  detail::require_finite("length", length);
  if (length <= 0.0) fail("length must be > 0, got ", length);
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
