#pragma once
// Internal to the KDL chain model (kdl_chain.cpp): reading a URDF and the checks that
// refuse, by name, what the parsers or the solver cannot take, before they see it.

#include <kdl/chain.hpp>
#include <urdf_model/model.h>
#include <urdf_world/types.h>

#include <string>
#include <vector>

#include "marl_ik/models/kdl_chain.hpp"
#include "marl_ik/robot.hpp"
#include "../console_capture.hpp"

namespace marl_ik::detail {

/// NUL bytes TinyXML may read past the end of the text (up to 4, after a UTF-8 lead
/// byte or an unterminated attribute value at the end): the parser gets the text
/// followed by these, so that it stops there instead of reading other memory.
constexpr std::size_t kParserPadding = 8;

/// Parses URDF text; throws std::runtime_error with the source and urdfdom's
/// message, which `capture` (alive for the whole load) has collected.
urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& source,
                                         detail::ConsoleCapture& capture);

/// The model's link names, sorted, comma-separated (for messages).
std::string link_list(const urdf::ModelInterface& model);

/// The same kinematics with every fixed segment folded into its movable
/// neighbour: leading fixed frames move into the first joint's origin and
/// axis, later ones into the tip frame of the movable segment before them.
/// FK visits one segment per movable joint instead of one per URDF joint.
KDL::Chain merge_fixed_segments(const KDL::Chain& chain);

/// Refuses text that would crash or mislead the parsers before they see it: more
/// than kMaxUrdfBytes, a NUL byte (TinyXML stops at the first NUL, and can step over
/// it into the rest of the text), and nesting deeper than Robot::kMaxUrdfNesting.
void check_urdf_text(const std::string& xml, const std::string& source);

/// Refuses a link tree with more than Robot::kMaxUrdfDepth links on one path from the
/// root (kdl_parser recurses once per link), a link reached twice (a link with two
/// parents, or a loop), without recursion.
void check_link_tree(const urdf::ModelInterface& model, const std::string& source);

/// Refuses joints of the chain the solver cannot model (floating, planar: KDL would
/// make them fixed) and joint origins that are not finite or beyond Robot::kMaxReach.
void check_chain_joints(const KDL::Chain& chain, const urdf::ModelInterface& model, const std::string& source);

/// The actuators of the compact chain and how each of its joints follows them: the
/// joints without <mimic> are the actuators, in chain order; a mimic joint follows
/// the actuator at the end of its chain of leaders (refused outside the chain, or in
/// a loop). `coupling` is left empty when no joint mimics another.
void resolve_mimic_joints(const std::vector<std::string>& chain_joints, const urdf::ModelInterface& model,
                          const std::string& source, std::vector<std::string>& actuators,
                          std::vector<JointCoupling>& coupling);

/// Every movable joint of the chain needs a non-zero, finite axis.
void check_joint_axes(const std::vector<std::string>& chain_joints, const urdf::ModelInterface& model,
                      const std::string& source);

/// arm.lower and arm.upper of arm.joint_names from the URDF: revolute and prismatic
/// joints take the URDF's limits; a continuous joint gets [-pi, pi] unless its <limit>
/// gives a range (lower < upper).
void set_joint_limits(const urdf::ModelInterface& model, const std::string& source, ArmDescription& arm);

/// Breaks the links' references to their children when it goes out of scope: a loop
/// below the root link is a cycle of shared_ptrs that urdfdom's model never frees.
struct LinkCycleBreaker {
  const urdf::ModelInterface& model;
  ~LinkCycleBreaker() {
    for (const auto& [name, link] : model.links_) link->child_links.clear();
  }
};

}  // namespace marl_ik::detail
