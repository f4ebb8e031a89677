#pragma once
/// \file robot.hpp
/// An arm as the solver sees it: actuator names, limits, a rest pose, locked
/// actuators, a reach bound, a task-space dimension and a tool axis, around a forward
/// model (forward_model.hpp) that maps actuator values to the tip position (and, where
/// it knows it, the tip frame).

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "marl_ik/errors.hpp"
#include "marl_ik/forward_model.hpp"

namespace marl_ik {

/// What every arm has besides its forward model; the input of Robot::from_model.
struct ArmDescription {
  std::vector<std::string> joint_names;  ///< actuator names, size n_joints, distinct
  Eigen::VectorXd lower;                 ///< lower limits [rad or m], size n_joints
  Eigen::VectorXd upper;                 ///< upper limits [rad or m], size n_joints
  Eigen::VectorXd rest;                  ///< [rad or m]; empty: 0 where the limits allow it, else mid-range
  int dims = 3;                          ///< task space: 3, or 2 for an arm moving in the x-y plane
  std::optional<Eigen::Vector3d> origin;  ///< [m] centre of the tile coding and the reach bound
  std::optional<double> reach;            ///< [m] bound on |tip - origin|
  std::string name = "robot";             ///< short name for messages and reports
  std::string base_link = "base";         ///< base frame name
  std::string tip_link = "tip";           ///< tip frame name
};

/// Parameters of Robot::continuum, a constant-curvature continuum arm (models/continuum.hpp).
struct ContinuumParams;

/// An immutable arm. Cheap to copy (the model is shared) and safe to share
/// between threads: every method is const and each FK evaluation uses its own
/// workspace. Joint vectors always have size n_joints(), locked joints included;
/// a locked joint stays at its rest value.
class Robot {
 public:
  /// The most joints planar() builds.
  static constexpr int kMaxPlanarJoints = 1024;
  /// FK samples behind an estimated origin and reach (from_model without them).
  static constexpr int kEstimateSamples = 1024;
  /// [m] The largest reach, and distance of origin() from the base, an arm may have:
  /// beyond it distances between tip positions lose their precision (and 1e300 m
  /// links overflow to inf). Arms farther out are refused when they are built.
  static constexpr double kMaxReach = 1e6;
  /// The deepest element nesting a URDF may have (real ones nest less than 10 deep).
  /// urdfdom's XML parser (TinyXML) recurses once per level, about 220 bytes of stack
  /// each: 50,000 levels overflow an 8 MB stack. Deeper files are refused unparsed.
  static constexpr int kMaxUrdfNesting = 1024;
  /// The most links on one path from a URDF's root link to a leaf. kdl_parser
  /// recurses once per link (about 1.1 KB of stack each): a chain of 10,000 links
  /// overflows an 8 MB stack. Deeper trees are refused before kdl_parser sees them.
  static constexpr int kMaxUrdfDepth = 1024;
  /// The largest URDF text [bytes] from_urdf reads (16 MiB; real ones are well under
  /// 1 MB, meshes being separate files): /dev/zero or a runaway file ends there.
  static constexpr std::size_t kMaxUrdfBytes = std::size_t{16} << 20;

  // --- KDL chains (models/kdl_chain.cpp) ---

  /// Load the chain base_link -> tip_link from a URDF file (a regular file, a pipe, ...).
  /// Limits come from the URDF; continuous joints get [-pi, pi] [rad] unless
  /// their <limit> gives a range. Fixed joints are folded into a compact chain.
  /// A <mimic> joint is not an actuator: it follows its leader (multiplier * leader +
  /// offset, not clipped to its own limits), so n_joints() counts the other joints;
  /// its leader must be a movable joint of the same chain. Floating and planar joints
  /// in the chain are refused (one agent per joint cannot move them).
  /// Throws FileNotFoundError / IsADirectoryError (errors.hpp) for a missing path or a
  /// folder, std::runtime_error naming the path and quoting the parser for a malformed
  /// file, and std::invalid_argument for unknown links, a chain with no joint, a joint
  /// that cannot be modelled (named), non-finite or farther than kMaxReach joint
  /// origins, NUL bytes, more than kMaxUrdfBytes, and nesting or tree depth beyond
  /// kMaxUrdfNesting / kMaxUrdfDepth (limits checked without recursion, before the
  /// recursive parsers run, so any stack of 2 MB or more suffices; docs/reliability.md).
  static Robot from_urdf(const std::string& path, const std::string& base_link,
                         const std::string& tip_link);
  /// Same as from_urdf, from URDF text; `source` names it in error messages.
  static Robot from_urdf_string(const std::string& xml, const std::string& base_link,
                                const std::string& tip_link,
                                const std::string& source = "<urdf string>");
  /// A planar arm in the x-y plane (dims() == 2): n_joints revolute z-axis joints, equal
  /// links of total `length` [m] in (0, kMaxReach], base at the origin, joints in [-pi, pi], rest all zeros.
  static Robot planar(int n_joints = 6, double length = 1.0);
  /// The shipped Baxter left arm (base -> left_gripper), rest = the neutral pose
  /// (0, -0.55, 0, 0.75, 0, 1.26, 0) [rad], left_w2 locked (it does not move the tip).
  static Robot baxter_left_arm();
  /// The shipped Baxter left arm URDF text.
  static const std::string& baxter_left_arm_urdf();

  // --- any other forward model ---

  /// A constant-curvature continuum arm (models/continuum.cpp).
  static Robot continuum(const ContinuumParams& params);
  /// An arm around any forward model. Throws std::invalid_argument naming the
  /// field of `arm` that does not fit the model (sizes, limits, rest, dims,
  /// origin, reach). Without arm.origin / arm.reach they come from the model's
  /// proven bound, else they are estimated from kEstimateSamples FK samples
  /// (reach_estimated() is then true; see docs/arms.md). The reach and |origin|
  /// must be finite and at most kMaxReach, whichever way they were found.
  static Robot from_model(std::shared_ptr<const ForwardModel> model, ArmDescription arm);

  // --- copies ---

  /// Copy with another rest pose [rad], size n_joints, inside the limits.
  Robot with_rest(const Eigen::VectorXd& rest) const;
  /// Copy in which the named joints are locked (held at rest) and all others free.
  Robot with_locked(const std::vector<std::string>& joint_names) const;
  /// Copy with other joint limits [rad or m], each of size n_joints, lower <= upper.
  Robot with_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) const;
  /// Copy with another name() (not part of the fingerprint).
  Robot with_name(std::string name) const;
  /// Copy with another tool_axis(): `axis` in the tip frame, size 3, finite, not of length 0;
  /// it is normalised. Throws std::invalid_argument naming `tool_axis`.
  Robot with_tool_axis(const Eigen::VectorXd& axis) const;

  // --- forward kinematics ---

  /// Tip position [m] in the base frame for joint values q, size n_joints.
  /// Throws std::invalid_argument (naming `q`) on a wrong size or a non-finite value.
  Eigen::Vector3d fk(const Eigen::VectorXd& q) const;
  /// Tip frame in the base frame for joint values q, size n_joints: shape 4 x 4, [R p; 0 0 0 1]
  /// with R the tip's axes as columns and p [m] the position fk(q) gives. Checks q as fk does;
  /// throws std::invalid_argument naming the robot if it has no orientation (has_orientation()).
  Eigen::Matrix4d fk_pose(const Eigen::VectorXd& q) const;
  /// The arm's shape at q [m], shape 3 x K: base, joint origins / section ends, tip
  /// (see ForwardModelWorkspace::points). Checks q as fk does.
  Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int per_section = 1) const;

  // --- what every arm has ---

  /// Number of actuators (locked ones included).
  int n_joints() const { return static_cast<int>(joint_names_.size()); }
  /// Number of unlocked joints, one learning agent each.
  int n_active() const { return static_cast<int>(active_.size()); }
  /// Joint (actuator) names, size n_joints.
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Lower / upper joint limits [rad or m], size n_joints.
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  /// Rest pose [rad or m], size n_joints: where every episode without a better start begins.
  const Eigen::VectorXd& rest() const { return rest_; }
  /// Locked flag per joint, size n_joints.
  const std::vector<bool>& locked() const { return locked_; }
  /// Indices of the unlocked joints, in order, size n_active.
  const std::vector<int>& active_joints() const { return active_; }
  /// Task-space dimension: 2 (the tip moves in the x-y plane, z = 0) or 3.
  int dims() const { return dims_; }
  /// dims() == 2.
  bool is_planar() const { return dims_ == 2; }
  /// Centre [m] of the spherical tile coding and of the reach bound (KDL chains:
  /// the first movable joint's origin; continuum arms: the base).
  const Eigen::Vector3d& origin() const { return origin_; }
  /// A bound on |tip - origin()| [m] over all joint values within the limits.
  double reach() const { return reach_; }
  /// True if origin() and reach() were estimated from FK samples, not proven.
  bool reach_estimated() const { return reach_estimated_; }
  /// FK evaluations building this robot made: kEstimateSamples + 1 for an estimated origin
  /// or reach (the last from_model or with_limits), else 0. On an arm that moves, each
  /// was a motion and a measurement: benchmarks charge them to the targets they served.
  long long setup_evaluations() const { return setup_evaluations_; }
  /// Base and tip frame names (planar arms: "base" and "tip").
  const std::string& base_link() const { return base_link_; }
  const std::string& tip_link() const { return tip_link_; }
  /// A short human-readable name ("planar-6", "baxter_left_arm", file stem, ...).
  const std::string& name() const { return name_; }
  /// The forward model.
  const ForwardModel& model() const { return *model_; }
  /// The shared forward model (for workspaces that outlive a Robot copy).
  const std::shared_ptr<const ForwardModel>& model_ptr() const { return model_; }
  /// False if solves on this robot must run one at a time (see ForwardModel::concurrent).
  bool concurrent() const { return model_->concurrent(); }
  /// True if the model gives the tip frame (fk_pose): KDL chains, continuum arms, functions
  /// returning 4 x 4 frames (FunctionModel::returning_pose).
  bool has_orientation() const { return model_->has_orientation(); }
  /// The tool's pointing axis in the tip frame, unit, size 3 (default +z): what a direction
  /// target points. Not part of the fingerprint (it changes no forward kinematics).
  const Eigen::Vector3d& tool_axis() const { return tool_axis_; }
  /// 16 hex digits identifying the model's content (URDF text, parameters), the names,
  /// limits, rest, locks, dims, origin and reach: equal robots, equal fingerprints.
  /// Empty for a model without content (a function).
  std::string fingerprint() const;

 private:
  Robot() = default;
  void finish();  // derives active_ after a change of locks

  std::shared_ptr<const ForwardModel> model_;
  std::vector<std::string> joint_names_;
  Eigen::VectorXd lower_, upper_, rest_;
  std::vector<bool> locked_;
  std::vector<int> active_;
  int dims_ = 3;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double reach_ = 0.0;
  bool reach_estimated_ = false;
  long long setup_evaluations_ = 0;
  bool origin_given_ = false, reach_given_ = false;  // kept when the limits change
  std::string base_link_, tip_link_, name_;
  Eigen::Vector3d tool_axis_ = Eigen::Vector3d::UnitZ();

  void derive_reach();  // origin_ and reach_ from the description, the model, or FK samples
};

/// Forward kinematics workspace for one thread: the model's own workspace and an
/// evaluation counter, so the hot loop allocates nothing. Not thread-safe; make
/// one per solve. No input checks: the caller passes vectors of size n_joints.
class ForwardKinematics {
 public:
  explicit ForwardKinematics(const Robot& robot);
  /// Tip position [m] for q, size n_joints.
  Eigen::Vector3d position(const Eigen::VectorXd& q) {
    for (int lost = 0;; ++lost) {
      ++evaluations_;
      try {
        return ws_->tip(q);
      } catch (const LostMeasurement&) {
        if (lost >= lost_retries_) throw;
        ++lost_;
      }
    }
  }
  /// Tip frame for q, size n_joints: one evaluation of the model, counted as position() is
  /// (its translation is position(q)). Only for a robot with has_orientation(); a model
  /// without orientation throws std::logic_error.
  Eigen::Isometry3d pose(const Eigen::VectorXd& q) {
    for (int lost = 0;; ++lost) {
      ++evaluations_;
      try {
        return ws_->frame(q);
      } catch (const LostMeasurement&) {
        if (lost >= lost_retries_) throw;
        ++lost_;
      }
    }
  }
  /// The arm's shape at q [m], shape 3 x K (not counted as an evaluation of the tip).
  Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int per_section = 1) { return ws_->points(q, per_section); }
  /// Number of tip evaluations (position and pose) made by this workspace.
  long long evaluations() const { return evaluations_; }
  /// A non-finite tip (LostMeasurement) is retried up to `retries` times in a row, each try
  /// counted as an evaluation, before it throws (0, the default: it throws at once).
  /// Solves with SolverConfig::sensor_noise > 0 set kLostRetries.
  void set_lost_retries(int retries) { lost_retries_ = retries; }
  /// Lost measurements retried so far.
  long long lost() const { return lost_; }
  /// The retries of a lost measurement under sensor noise.
  static constexpr int kLostRetries = 20;

 private:
  std::shared_ptr<const ForwardModel> model_;  // keeps the model alive for ws_
  std::unique_ptr<ForwardModelWorkspace> ws_;
  long long evaluations_ = 0;
  long long lost_ = 0;
  int lost_retries_ = 0;
};

}  // namespace marl_ik
