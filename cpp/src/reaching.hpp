#pragma once
// Internal to the solver's sources: the precise solve without learners (the default of
// precise solves, docs/algorithm.md "Precision"): the model-free controller from the
// arm's pose, or, in a sequence, from what the experience offers first: a pose found on
// the learnt forward model (confirmed and corrected on the arm), or the remembered
// observation nearest the target with its Jacobian estimate.

#include <Eigen/Core>

#include <functional>

#include "marl_ik/agent.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/controller.hpp"
#include "marl_ik/experience.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/task.hpp"

namespace marl_ik::detail {

/// What a reaching solve is given, all owned by the caller.
struct ReachingInputs {
  const Robot& robot;
  const SolverConfig& config;     ///< max_evaluations and the controller fields
  const Task& task;               ///< the target, its radius and tolerance
  ForwardKinematics& fk;          ///< every evaluation goes through it (counted there)
  Rng& rng;                       ///< the restarts' draws
  std::function<bool()> must_stop;  ///< asked before every evaluation (stop flag, time budget)
  Experience* experience = nullptr;  ///< a sequence's experience (updated), or null for a lone solve
  /// If set, run where the experience offers no start (a lone solve, or a sequence
  /// before the model and the memory can help): it moves the arm and offers every pose it
  /// observes to the best pose (the learners' approach); false ends the solve.
  std::function<bool(ArmState&, BestPose&)> approach;
  /// Under sensor noise: the confirmations the solve made before this run (updated at its
  /// end), so that its sessions share one budget of 1 - confidence; null: its own.
  int* confirmations = nullptr;
};

/// How a reaching solve ended.
enum class ReachingEnd { Reached, Budget, Stopped };

/// The settings of the controller from the config's fields.
ControllerSettings controller_settings(const SolverConfig& config);

/// Runs from the arm's pose (its tip observed, in `best` already) until the tip is within
/// target_radius, max_evaluations are spent or must_stop(). `arm` adds up every motion;
/// `best` keeps the closest observed pose. With an experience, every observation is
/// remembered (and added to the surrogate), and the experience's Jacobian estimate is
/// the controller's at the end.
ReachingEnd run_reaching(ReachingInputs& in, ArmState& arm, BestPose& best);

/// IK on a fitted surrogate from `seed` [rad or m], size n_joints: trust-region steps on
/// the model alone (no evaluation of the arm) towards `target` [m]. Returns the pose and
/// sets `distance` to the model's distance there [m].
Eigen::VectorXd solve_on_model(const Robot& robot, const SurrogateModel& model, const Eigen::Vector3d& target,
                               const Eigen::VectorXd& seed, const Eigen::VectorXd& unit, double& distance);

}  // namespace marl_ik::detail
