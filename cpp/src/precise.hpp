#pragma once
// Internal to the solver's sources: the precise pipeline, what a solve runs for a
// small target radius (SolverConfig::mode, docs/algorithm.md "Precision"). Its seam is
// PreciseInputs -> PreciseOutcome: the solver's attempt (solver.cpp) hands it the
// problem, the attempt's means and the arm, and reads back the best pose, the counts,
// the travel and the status. The paper's single stage does not go through here; the
// pipeline's stages run learning_stage.hpp's run_stage, as the paper's stage does.

#include <Eigen/Core>

#include <optional>

#include "learning_stage.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/finish.hpp"
#include "marl_ik/learner.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/tile_coder.hpp"

namespace marl_ik::detail {

/// What the precise pipeline is given, all owned by the caller. The learners and the
/// finish come from the solver's workspace: their weights and estimate may carry over
/// from the last target (solve_sequence), and the caller has reset them otherwise.
struct PreciseInputs {
  const Robot& robot;
  const SolverConfig& config;     ///< target_radius, the handover, approach, finish and stage fields
  const Eigen::Vector3d& target;  ///< [m]
  ForwardKinematics& fk;          ///< every evaluation goes through it (counted there)
  Rng& rng;                       ///< every random draw of the attempt
  StopCheck& must_stop;           ///< the stop flag and the time budget
  SarsaTeam& learners;            ///< the agents of the learning stages
  const TileCoder& coder;         ///< the agents' state
  ModelFreeFinish& finish;        ///< the model-free finish and its Jacobian estimate
  std::optional<Eigen::Vector3d> rest_tip;  ///< [m] the tip at the rest pose if known; else observed when needed
};

/// What the precise pipeline returns besides the arm and the best pose it moves.
struct PreciseOutcome {
  Status status = Status::NotReached;  ///< its status rule: only the final goal counts (no Converged)
  Tally tally;                         ///< its episodes, actions, goal hits and learning stages
};

/// Runs the precise pipeline from the arm's pose (`arm`, whose travel adds up every
/// motion) towards in.target; `best` (the attempt's closest pose, the arm's pose at
/// the start) keeps the closest pose seen. The agents approach to handover_radius with
/// coarse actions and short episodes; the model-free finish takes the arm from the
/// stage's best pose to the target. When the finish stalls, the learners take over
/// again: near the target, a finer stage from the best pose (half the remaining
/// distance, actions and reward quantum shrunk alike); still outside the handover
/// radius, a new approach from the rest pose. At most config.stages learning stages.
PreciseOutcome run_precise(PreciseInputs& in, ArmState& arm, BestPose& best);

}  // namespace marl_ik::detail
