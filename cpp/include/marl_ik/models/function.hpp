#pragma once
/// \file models/function.hpp
/// Forward model around a callable: a simulator, real hardware, a Python function
/// (Robot.from_function in the bindings). The solver only ever asks it for tip positions.

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>

#include "marl_ik/forward_model.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik {

/// A forward model that calls `fk(q)`. The callable returns the tip position [m],
/// size 3, or size 2 (x, y) for a planar arm (dims = 2); the model checks every
/// return and throws std::invalid_argument naming the function for a wrong size or
/// a non-finite value. Exceptions thrown by `fk` pass through unchanged and end the
/// solve. Not concurrent unless constructed so: one interpreter, or one real arm,
/// evaluates one pose at a time, so solve_many runs one solve after the other.
class FunctionModel : public ForwardModel {
 public:
  /// q [rad or m], size n_joints -> tip [m], size 3 (or 2 when dims = 2).
  using Fk = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

  /// n_joints >= 1; fk non-empty; dims 2 or 3; `name` names the function in errors.
  /// Throws std::invalid_argument naming the argument.
  FunctionModel(int n_joints, Fk fk, int dims = 3, std::string name = "fk", bool concurrent = false);

  int n_joints() const override { return n_joints_; }
  std::unique_ptr<ForwardModelWorkspace> workspace() const override;
  std::string kind() const override { return "function"; }
  bool concurrent() const override { return concurrent_; }

  /// The checked tip [m] of fk(q): a 2-vector gets z = 0; a 3-vector of a planar
  /// model must have |z| <= 1e-9. Throws std::invalid_argument naming the function.
  Eigen::Vector3d tip(const Eigen::VectorXd& q) const;
  const Fk& function() const { return fk_; }
  const std::string& name() const { return name_; }
  int dims() const { return dims_; }

 private:
  int n_joints_;
  Fk fk_;
  int dims_;
  std::string name_;
  bool concurrent_;
};

/// The model of a robot built on a FunctionModel, or nullptr for any other model.
const FunctionModel* function_model(const Robot& robot);

}  // namespace marl_ik
