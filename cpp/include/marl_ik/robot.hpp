#pragma once
/// \file robot.hpp
/// The robot model: a KDL chain with joint limits, a rest pose and locked joints.

#include <Eigen/Core>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/jntarray.hpp>

#include <memory>
#include <string>
#include <vector>

namespace marl_ik {

/// An immutable serial manipulator. Cheap to copy (the chain is shared) and
/// safe to share between threads: every method is const and FK builds its
/// own KDL solver. Joint vectors always have size n_joints(), locked joints
/// included; a locked joint stays at its rest value.
class Robot {
 public:
  /// The most joints planar() builds.
  static constexpr int kMaxPlanarJoints = 1024;

  /// Load the chain base_link -> tip_link from a URDF file.
  /// Limits come from the URDF; continuous joints get [-pi, pi] [rad] unless
  /// their <limit> gives a range. Fixed joints are folded into a compact chain.
  /// Throws FileNotFoundError (errors.hpp) for a missing file, std::runtime_error
  /// naming the path and quoting the parser for a malformed one,
  /// and std::invalid_argument for unknown links or a chain with no joint.
  static Robot from_urdf(const std::string& path, const std::string& base_link,
                         const std::string& tip_link);
  /// Same as from_urdf, from URDF text; `source` names it in error messages.
  static Robot from_urdf_string(const std::string& xml, const std::string& base_link,
                                const std::string& tip_link,
                                const std::string& source = "<urdf string>");
  /// A planar arm in the x-y plane: n_joints revolute z-axis joints, equal links of
  /// total `length` [m], base at the origin, joints in [-pi, pi], rest all zeros.
  static Robot planar(int n_joints = 6, double length = 1.0);
  /// The shipped Baxter left arm (base -> left_gripper), rest = the neutral pose
  /// (0, -0.55, 0, 0.75, 0, 1.26, 0) [rad], left_w2 locked (it does not move the tip).
  static Robot baxter_left_arm();
  /// The shipped Baxter left arm URDF text.
  static const std::string& baxter_left_arm_urdf();

  /// Copy with another rest pose [rad], size n_joints, inside the limits.
  Robot with_rest(const Eigen::VectorXd& rest) const;
  /// Copy in which the named joints are locked (held at rest) and all others free.
  Robot with_locked(const std::vector<std::string>& joint_names) const;
  /// Copy with other joint limits [rad or m], each of size n_joints, lower <= upper.
  Robot with_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) const;

  /// Tip position [m] in the base frame for joint values q, size n_joints.
  /// Throws std::invalid_argument (naming `q`) on a wrong size or a non-finite value.
  Eigen::Vector3d fk(const Eigen::VectorXd& q) const;

  /// Number of movable joints in the chain (locked ones included).
  int n_joints() const { return static_cast<int>(joint_names_.size()); }
  /// Number of unlocked joints, one learning agent each.
  int n_active() const { return static_cast<int>(active_.size()); }
  /// Joint names in chain order, size n_joints.
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Lower / upper joint limits [rad], size n_joints.
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  /// Rest pose [rad], size n_joints: where every episode without a better start begins.
  const Eigen::VectorXd& rest() const { return rest_; }
  /// Locked flag per joint, size n_joints.
  const std::vector<bool>& locked() const { return locked_; }
  /// Indices of the unlocked joints, in chain order, size n_active.
  const std::vector<int>& active_joints() const { return active_; }
  /// True for arms built by planar(): tip motion stays in the x-y plane.
  bool is_planar() const { return planar_; }
  /// Origin of the first movable joint [m] in the base frame.
  const Eigen::Vector3d& first_joint_origin() const { return first_joint_origin_; }
  /// An upper bound on the distance [m] from first_joint_origin() to the tip over
  /// all joint values: the sum of the distances between consecutive joint axes
  /// (exact for the planar arm), plus the stroke of prismatic joints.
  double reach() const { return reach_; }
  /// Base and tip link names (planar arms: "base" and "tip").
  const std::string& base_link() const { return base_link_; }
  const std::string& tip_link() const { return tip_link_; }
  /// A short human-readable name ("planar-6", "baxter_left_arm", file stem, ...).
  const std::string& name() const { return name_; }
  /// The underlying KDL chain: one segment per movable joint (fixed URDF joints
  /// are folded into their neighbours), so FK does no work for fixed frames.
  const KDL::Chain& chain() const { return *chain_; }

 private:
  Robot() = default;
  void finish();  // derives active_, first_joint_origin_ and reach_ after construction

  std::shared_ptr<const KDL::Chain> chain_;
  std::vector<std::string> joint_names_;
  Eigen::VectorXd lower_, upper_, rest_;
  std::vector<bool> locked_;
  std::vector<int> active_;
  Eigen::Vector3d first_joint_origin_ = Eigen::Vector3d::Zero();
  double reach_ = 0.0;
  bool planar_ = false;
  std::string base_link_, tip_link_, name_;
};

/// Forward kinematics workspace for one thread: holds its own copy of the KDL
/// chain, its own KDL solver and joint buffer, so the hot loop allocates
/// nothing. The chain is copied because KDL joints cache their last pose in
/// mutable members, so two threads must never evaluate the same KDL::Chain.
/// Not thread-safe; make one per solve. No input checks: the caller passes
/// vectors of size n_joints.
class ForwardKinematics {
 public:
  explicit ForwardKinematics(const Robot& robot);
  /// Tip position [m] for q, size n_joints.
  Eigen::Vector3d position(const Eigen::VectorXd& q);
  /// Number of FK evaluations made by this workspace.
  long long evaluations() const { return evaluations_; }

 private:
  KDL::Chain chain_;  // this workspace's own copy; declared before solver_, which refers to it
  KDL::ChainFkSolverPos_recursive solver_;
  KDL::JntArray q_;
  KDL::Frame frame_;
  long long evaluations_ = 0;
};

}  // namespace marl_ik
