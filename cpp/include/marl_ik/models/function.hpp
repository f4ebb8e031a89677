#pragma once
/// \file models/function.hpp
/// Forward model around a callable: a simulator, real hardware, a Python function
/// (Robot.from_function in the bindings). The callable returns the tip position, or
/// (FunctionModel::returning_pose) the tip frame as a 4 x 4 homogeneous transform.

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>

#include "marl_ik/forward_model.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik {

/// What the callable of a FunctionModel returns.
enum class FunctionReturns {
  Position,  ///< the tip position [m], size 3 (or 2)
  Pose,      ///< the tip frame: a 4 x 4 homogeneous transform [R p; 0 0 0 1], p [m]
};

/// "position" / "pose" and back; parse throws std::invalid_argument naming `returns`.
std::string to_string(FunctionReturns returns);
FunctionReturns parse_function_returns(const std::string& text);

/// A forward model that calls `fk(q)`. The callable returns the tip position [m],
/// size 3, or size 2 (x, y) for a planar arm (dims = 2); the model checks every
/// return and throws std::invalid_argument naming the function for a wrong size or
/// a non-finite value. Built by returning_pose, it returns the tip frame instead
/// (has_orientation() is true), checked as check_pose (pose.hpp) does. Exceptions
/// thrown by `fk` pass through unchanged and end the solve. Not concurrent unless
/// constructed so: one interpreter, or one real arm, evaluates one pose at a time,
/// so solve_many runs one solve after the other.
class FunctionModel : public ForwardModel {
 public:
  /// q [rad or m], size n_joints -> tip [m], size 3 (or 2 when dims = 2).
  using Fk = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
  /// q [rad or m], size n_joints -> tip frame, shape 4 x 4 (translation [m]).
  using PoseFk = std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>;

  /// The most joints of a function arm: 1024, as Robot::kMaxPlanarJoints (each unlocked
  /// joint is an agent with a learner of its own; Solver::kMaxLearnerBytes bounds them all).
  static constexpr int kMaxJoints = 1024;

  /// n_joints in [1, kMaxJoints]; fk non-empty; dims 2 or 3; `name` names the function in errors.
  /// Throws std::invalid_argument naming the argument.
  FunctionModel(int n_joints, Fk fk, int dims = 3, std::string name = "fk", bool concurrent = false);
  /// A model whose `fk` returns the 4 x 4 tip frame (dims 3). `name` names the function and
  /// `robot` the robot in the errors of a bad frame. Throws std::invalid_argument naming
  /// the argument (n_joints >= 1, fk non-empty).
  static std::shared_ptr<FunctionModel> returning_pose(int n_joints, PoseFk fk, std::string name = "fk",
                                                       std::string robot = "robot", bool concurrent = false);

  int n_joints() const override { return n_joints_; }
  std::unique_ptr<ForwardModelWorkspace> workspace() const override;
  std::string kind() const override { return "function"; }
  bool concurrent() const override { return concurrent_; }
  /// True if built by returning_pose.
  bool has_orientation() const override { return returns_ == FunctionReturns::Pose; }

  /// The checked tip [m] of fk(q): a 2-vector gets z = 0; a 3-vector of a planar
  /// model must have |z| <= 1e-9. Throws std::invalid_argument naming the function.
  /// A pose model: the translation of frame(q) (one call of fk).
  Eigen::Vector3d tip(const Eigen::VectorXd& q) const;
  /// The tip frame of fk(q), entries unchanged, for a pose model (std::logic_error otherwise).
  /// Throws std::invalid_argument naming the function, the robot and q for a return that
  /// is not a homogeneous transform: shape other than 4 x 4, a non-finite entry, a last row
  /// other than (0, 0, 0, 1), a rotation block off orthonormal by more than
  /// kRotationTolerance (1e-6, pose.hpp) or with det < 0.
  Eigen::Isometry3d frame(const Eigen::VectorXd& q) const;
  /// What fk returns.
  FunctionReturns returns() const { return returns_; }
  /// The position callable (empty for a pose model).
  const Fk& function() const { return fk_; }
  /// The pose callable (empty for a position model).
  const PoseFk& pose_function() const { return pose_fk_; }
  const std::string& name() const { return name_; }
  int dims() const { return dims_; }

 private:
  int n_joints_;
  Fk fk_;
  int dims_;
  std::string name_;
  bool concurrent_;
  FunctionReturns returns_ = FunctionReturns::Position;
  PoseFk pose_fk_;
  std::string robot_;  // names the robot in the errors of a pose model
};

/// The model of a robot built on a FunctionModel, or nullptr for any other model.
const FunctionModel* function_model(const Robot& robot);

}  // namespace marl_ik
