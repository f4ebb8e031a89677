// Reading a URDF for the KDL chain model and the checks before the parsers (urdf_loading.hpp).

#include "urdf_loading.hpp"

#include <kdl/tree.hpp>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_set>
#include <utility>

#include "../validation.hpp"
#include "xml_nesting.hpp"

namespace marl_ik::detail {

namespace {

bool finite(const urdf::Vector3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool is_rotation(KDL::Joint::JointType t) {
  return t == KDL::Joint::RotAxis || t == KDL::Joint::RotX || t == KDL::Joint::RotY || t == KDL::Joint::RotZ;
}

}  // namespace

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


}  // namespace marl_ik::detail
