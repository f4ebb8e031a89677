#pragma once
// Internal to the solver's sources: the precise pipeline, what a solve runs for a
// small target radius (SolverConfig::mode, docs/algorithm.md "Precision"). Its seam is
// PreciseInputs -> PreciseOutcome: the solver's attempt (solver.cpp) hands it the
// problem, the attempt's means and the arm, and reads back the best pose, the counts,
// the travel and the status. The pipeline is the model-free controller from what the
// experience offers (reaching.hpp); with precise_learners the agents first approach the
// handover radius in one learning stage (learning_stage.hpp's run_stage).

#include <Eigen/Core>

#include <optional>

#include "learning_stage.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/experience.hpp"
#include "marl_ik/learner.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/task.hpp"
#include "marl_ik/tile_coder.hpp"

namespace marl_ik::detail {

/// What the precise pipeline is given, all owned by the caller. The learners come from
/// the solver's workspace: their weights may carry over from the last target
/// (solve_sequence), and the caller has reset them otherwise.
struct PreciseInputs {
  const Robot& robot;
  const SolverConfig& config;     ///< max_evaluations, the controller and approach fields
  const Task& task;               ///< the target, its radius and tolerance
  ForwardKinematics& fk;          ///< every evaluation goes through it (counted there)
  Rng& rng;                       ///< every random draw of the attempt
  StopCheck& must_stop;           ///< the stop flag and the time budget
  SarsaTeam& learners;            ///< the agents of the approach (precise_learners)
  const TileCoder& coder;         ///< the agents' state
  std::optional<Eigen::Vector3d> rest_tip;  ///< [m] the tip at the rest pose if known
  Experience* experience = nullptr;         ///< a sequence's experience, or null for a lone solve
  int* confirmations = nullptr;             ///< the solve's confirmations so far (updated), or null
};

/// What the precise pipeline returns besides the arm and the best pose it moves.
struct PreciseOutcome {
  Status status = Status::NotReached;  ///< its status rule: only the final goal counts (no Converged)
  Tally tally;                         ///< the approach's episodes, actions, goal hits and stages (0 or 1)
};

/// Runs the precise pipeline from the arm's pose (`arm`, whose travel adds up every
/// motion) towards in.target; `best` keeps the closest observed pose.
PreciseOutcome run_precise(PreciseInputs& in, ArmState& arm, BestPose& best);

}  // namespace marl_ik::detail
