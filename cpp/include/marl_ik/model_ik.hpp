#pragma once
/// \file model_ik.hpp
/// Model-based position IK: the reference a model-free solver is measured against.
/// These solvers need the arm's forward model and differentiate it; the model they are
/// given is the nominal one, which a real arm only approximates (perturbation.hpp).
///
/// - kdl_lma_solve: KDL's Levenberg-Marquardt solver (ChainIkSolverPos_LMA, position-only
///   weights) on a KDL chain, the answer clipped to the joint limits (LMA ignores them).
/// - dls_solve: damped least squares within the limits on any forward model, with a
///   central-difference Jacobian of the model (the solver of the constant-curvature
///   continuum arm, models/continuum.hpp).
/// - model_ik_solve: the one of the two that fits the model (LMA for KDL chains).
/// - model_ik_corrected: the strongest fair model-based peer. It solves on the model,
///   moves the real arm there, observes its tip, and steps again with the model's
///   Jacobian on the observed error, until the observed tip is within a radius.
///
/// Every solve starts at the rest pose (or a given start) and, if that start ends
/// farther than `tolerance` on the model, from up to `restarts` random poses within the
/// limits (seeded): evaluations of the model are free, so the model-based reference
/// gets every chance to solve the nominal model. Locked joints stay at their rest value.

#include <Eigen/Core>

#include <cstdint>
#include <string>

#include "marl_ik/robot.hpp"

namespace marl_ik {

/// How a model-based solve ended.
enum class ModelIkStatus {
  Converged,     ///< the goal was met: on the model within `tolerance` (model_ik_corrected:
                 ///< the observed tip within `radius`)
  NotConverged,  ///< every start ended farther (a target the model cannot reach, limits, a
                 ///< local minimum), or the corrected steps stalled or spent their budget
};

/// "converged" / "not_converged".
std::string to_string(ModelIkStatus status);

/// Settings of the model-based solvers. Plain fields with defaults; validate() names the first bad one.
struct ModelIkSettings {
  double tolerance = 1e-5;    ///< [m] goal on the model (KDL LMA's default eps), > 0
  int max_iterations = 500;   ///< per start (KDL LMA's default), >= 1
  int restarts = 20;          ///< random starts after the first, >= 0
  std::uint64_t seed = 0;     ///< of the random starts
  double damping = 1e-4;      ///< dls: first relative damping mu (lambda^2 = mu * mean eigenvalue of J J^T), > 0
  double fd_step = 1e-6;      ///< dls, corrected: central-difference step of the model's Jacobian [rad or m], > 0
  double max_step = 0.2;      ///< dls, corrected: largest change of one joint per step [rad or m], > 0

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// What a model-based solve returns.
struct ModelIkResult {
  ModelIkStatus status = ModelIkStatus::NotConverged;
  Eigen::VectorXd q;                                  ///< [rad or m], size n_joints, within the limits
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< tip at q [m]: on the model (corrected: observed on the arm)
  double error = 0.0;              ///< |position - target| [m]
  int iterations = 0;              ///< solver iterations over all starts (corrected: of the first solve)
  int starts = 0;                  ///< starts tried (corrected: of the first solve)
  long long model_evaluations = 0; ///< FK evaluations of the model, Jacobians included
  long long observations = 0;      ///< tip observations of the real arm (0 but for model_ik_corrected)
  int corrections = 0;             ///< corrected steps taken on the real arm (model_ik_corrected)
  double joint_travel = 0.0;       ///< sum of |dq|_1 over the motions of the arm, from the start pose [rad or m]
  double seconds = 0.0;            ///< wall time [s]
};

/// Settings of model_ik_corrected's steps on the real arm.
struct CorrectionSettings {
  double radius = 0.001;     ///< [m] stop when the observed tip is within it, > 0
  int max_observations = 100;  ///< most tip observations of the real arm, >= 1
  int patience = 6;          ///< observations in a row without a new best before it stops, >= 1

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// KDL's ChainIkSolverPos_LMA with weights (1, 1, 1, 0, 0, 0) on `model`, a KDL-chain
/// robot without mimic joints (its locked joints become fixed), towards `target` [m],
/// size 3 (or 2 for a planar arm). `start`: size n_joints, or empty for the rest pose.
/// A start's answer is clipped to the limits; the next start follows if the clipped
/// answer is farther than settings.tolerance. Throws std::invalid_argument naming
/// `model` (not a KDL chain, or mimic joints), `target`, `start` or the settings field.
ModelIkResult kdl_lma_solve(const Robot& model, const Eigen::VectorXd& target, const ModelIkSettings& settings = {},
                            const Eigen::VectorXd& start = {});

/// Damped least squares within the limits on any robot's forward model: each iteration
/// estimates the Jacobian by central differences (2 n_active evaluations), steps
/// dq = J^T (J J^T + lambda^2 I)^-1 e over the joints not pushed against a limit (capped at
/// max_step), keeps the step if the tip got closer (lambda shrinks), else raises lambda.
/// Same arguments and errors as kdl_lma_solve (any model).
ModelIkResult dls_solve(const Robot& model, const Eigen::VectorXd& target, const ModelIkSettings& settings = {},
                        const Eigen::VectorXd& start = {});

/// kdl_lma_solve for a KDL chain without mimic joints, else dls_solve.
ModelIkResult model_ik_solve(const Robot& model, const Eigen::VectorXd& target, const ModelIkSettings& settings = {},
                             const Eigen::VectorXd& start = {});

/// The model-based solver allowed to observe the real arm: model_ik_solve on `model`
/// from the rest pose, the arm moved there and its tip observed; then, while the
/// observed tip is farther than correction.radius, a damped least-squares step on the
/// observed error with the model's Jacobian at the arm's pose, the arm moved and
/// observed again. A step that ends farther than the best pose returns the arm to it
/// (a motion, no observation) and raises the damping. Ends after patience observations
/// without a new best or max_observations. Returns the best observed pose; its
/// `observations` are the real arm's samples and `joint_travel` the arm's motion from
/// rest. `model` and `arm` must have the same joints and limits (std::invalid_argument
/// naming `arm`).
ModelIkResult model_ik_corrected(const Robot& model, const Robot& arm, const Eigen::VectorXd& target,
                                 const ModelIkSettings& settings = {}, const CorrectionSettings& correction = {});

}  // namespace marl_ik
