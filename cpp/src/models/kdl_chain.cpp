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
#include "xml_nesting.hpp"

namespace marl_ik {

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

/// NUL bytes TinyXML may read past the end of the text (up to 4, after a UTF-8 lead
/// byte or an unterminated attribute value at the end): the parser gets the text
/// followed by these, so that it stops there instead of reading other memory.
constexpr std::size_t kParserPadding = 8;

/// Refuses text that would crash or mislead the parsers before they see it: more
/// than kMaxUrdfBytes, a NUL byte (TinyXML stops at the first NUL, and can step over
/// it into the rest of the text), and nesting deeper than Robot::kMaxUrdfNesting.
void check_urdf_text(const std::string& xml, const std::string& source) {
  if (xml.size() > Robot::kMaxUrdfBytes) {
    fail("URDF '", source, "' has ", xml.size(), " bytes, more than the ", Robot::kMaxUrdfBytes, " allowed");
  }
  const std::size_t nul = xml.find('\0');
  if (nul != std::string::npos) {
    fail("URDF '", source, "' has a NUL byte at offset ", nul, ": it is not XML text");
  }
  if (detail::xml_nesting_depth(xml, Robot::kMaxUrdfNesting) > Robot::kMaxUrdfNesting) {
    fail("URDF '", source, "' nests its XML elements more than ", Robot::kMaxUrdfNesting,
         " deep (Robot::kMaxUrdfNesting); the XML parser would overflow its stack");
  }
}

/// Refuses a link tree with more than Robot::kMaxUrdfDepth links on one path from the
/// root (kdl_parser recurses once per link), a link reached twice (a link with two
/// parents, or a loop), without recursion.
void check_link_tree(const urdf::ModelInterface& model, const std::string& source) {
  std::vector<std::pair<const urdf::Link*, int>> todo{{model.getRoot().get(), 1}};
  std::unordered_set<const urdf::Link*> seen;
  while (!todo.empty()) {
    const auto [link, depth] = todo.back();
    todo.pop_back();
    if (!link) continue;
    if (!seen.insert(link).second) {
      fail("link '", link->name, "' of '", source, "' is reached twice from the root link: it has two parent ",
           "joints, or the joints form a loop");
    }
    if (depth > Robot::kMaxUrdfDepth) {
      fail("the link tree of '", source, "' is more than ", Robot::kMaxUrdfDepth, " links deep (at link '",
           link->name, "', Robot::kMaxUrdfDepth); kdl_parser would overflow its stack");
    }
    for (const auto& child : link->child_links) todo.emplace_back(child.get(), depth + 1);
  }
}

/// Breaks the links' references to their children when it goes out of scope: a loop
/// below the root link is a cycle of shared_ptrs that urdfdom's model never frees.
struct LinkCycleBreaker {
  const urdf::ModelInterface& model;
  ~LinkCycleBreaker() {
    for (const auto& [name, link] : model.links_) link->child_links.clear();
  }
};

bool finite(const urdf::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

/// Refuses joints of the chain the solver cannot model (floating, planar: KDL would
/// make them fixed) and joint origins that are not finite or beyond Robot::kMaxReach.
void check_chain_joints(const KDL::Chain& chain, const urdf::ModelInterface& model, const std::string& source) {
  for (const KDL::Segment& seg : chain.segments) {
    const urdf::JointConstSharedPtr joint = model.getJoint(seg.getJoint().getName());
    if (!joint) continue;
    if (joint->type == urdf::Joint::FLOATING || joint->type == urdf::Joint::PLANAR) {
      fail("joint '", joint->name, "' in '", source, "' is a ", joint->type == urdf::Joint::FLOATING ? "floating" : "planar",
           " joint: the solver moves revolute, continuous and prismatic joints only (one agent per joint); ",
           "make it fixed, or end the chain before it");
    }
    const urdf::Pose& origin = joint->parent_to_joint_origin_transform;
    const urdf::Vector3& xyz = origin.position;
    const urdf::Rotation& r = origin.rotation;
    const bool rotation_finite = std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.z) && std::isfinite(r.w);
    const double distance = std::hypot(xyz.x, xyz.y, xyz.z);
    if (!finite(xyz) || !rotation_finite || !(distance <= Robot::kMaxReach)) {
      fail("joint '", joint->name, "' in '", source, "' has origin xyz (", xyz.x, ", ", xyz.y, ", ", xyz.z,
           ") and rotation (", r.x, ", ", r.y, ", ", r.z, ", ", r.w, "): it must be finite and within ",
           Robot::kMaxReach, " m (Robot::kMaxReach) of its parent link");
    }
  }
}

/// The actuators of the compact chain and how each of its joints follows them: the
/// joints without <mimic> are the actuators, in chain order; a mimic joint follows
/// the actuator at the end of its chain of leaders (refused outside the chain, or in
/// a loop). `coupling` is left empty when no joint mimics another.
void resolve_mimic_joints(const std::vector<std::string>& chain_joints, const urdf::ModelInterface& model,
                          const std::string& source, std::vector<std::string>& actuators,
                          std::vector<JointCoupling>& coupling) {
  std::map<std::string, int> actuator_index;
  for (const std::string& name : chain_joints) {
    const urdf::JointConstSharedPtr joint = model.getJoint(name);
    if (joint && joint->mimic) continue;
    actuator_index[name] = static_cast<int>(actuators.size());
    actuators.push_back(name);
  }
  if (actuators.size() == chain_joints.size()) return;
  for (const std::string& name : chain_joints) {
    JointCoupling c;  // value(name) = multiplier * value(leader) + offset
    std::set<std::string> followed;
    std::string leader = name;
    for (urdf::JointConstSharedPtr j = model.getJoint(leader); j && j->mimic; j = model.getJoint(leader)) {
      if (!followed.insert(leader).second) {
        fail("the <mimic> joints of '", source, "' form a loop through joint '", leader, "'");
      }
      const urdf::JointMimic& m = *j->mimic;
      if (!std::isfinite(m.multiplier) || !std::isfinite(m.offset)) {
        fail("joint '", leader, "' in '", source, "' has <mimic multiplier=", m.multiplier, " offset=", m.offset,
             ">: both must be finite");
      }
      c.offset += c.multiplier * m.offset;
      c.multiplier *= m.multiplier;
      leader = m.joint_name;
    }
    const auto it = actuator_index.find(leader);
    if (it == actuator_index.end()) {
      fail("joint '", name, "' in '", source, "' mimics joint '", leader, "', which is not a movable joint of the ",
           "chain: a <mimic> joint needs its leader in the same chain");
    }
    c.actuator = it->second;
    coupling.push_back(c);
  }
}

/// Every movable joint of the chain needs a non-zero, finite axis.
void check_joint_axes(const std::vector<std::string>& chain_joints, const urdf::ModelInterface& model,
                      const std::string& source) {
  for (const std::string& name : chain_joints) {
    const urdf::JointConstSharedPtr joint = model.getJoint(name);
    if (!joint) continue;
    const urdf::Vector3& axis = joint->axis;
    const double norm = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
    if (!(norm > 1e-12) || !std::isfinite(norm)) {
      fail("joint '", name, "' in '", source, "' has axis (", axis.x, ", ", axis.y, ", ", axis.z,
           "): a movable joint needs a non-zero, finite axis");
    }
  }
}

/// arm.lower and arm.upper of arm.joint_names from the URDF: revolute and prismatic
/// joints take the URDF's limits; a continuous joint gets [-pi, pi] unless its <limit>
/// gives a range (lower < upper).
void set_joint_limits(const urdf::ModelInterface& model, const std::string& source, ArmDescription& arm) {
  const int n = static_cast<int>(arm.joint_names.size());
  arm.lower.resize(n);
  arm.upper.resize(n);
  for (int i = 0; i < n; ++i) {
    const urdf::JointConstSharedPtr joint = model.getJoint(arm.joint_names[i]);
    double lo = -M_PI, hi = M_PI;
    if (joint && joint->limits) {
      const bool continuous = joint->type == urdf::Joint::CONTINUOUS;
      if (!continuous || joint->limits->lower < joint->limits->upper) {
        lo = joint->limits->lower;
        hi = joint->limits->upper;
      }
    }
    if (!(lo <= hi)) {
      fail("joint '", arm.joint_names[i], "' in '", source, "' has lower limit ", lo, " above upper limit ", hi);
    }
    arm.lower[i] = lo;
    arm.upper[i] = hi;
  }
}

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
