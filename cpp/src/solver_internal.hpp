#pragma once
// Internal to the solver's sources (solver.cpp, sequence.cpp, solver_io.cpp): the
// mutable state of solves, which solver.hpp only declares.

#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "marl_ik/controller.hpp"
#include "marl_ik/experience.hpp"
#include "marl_ik/learner.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/sensing.hpp"
#include "marl_ik/solver.hpp"

namespace marl_ik {

inline SarsaParams sarsa_params(const SolverConfig& c) {
  return {c.alpha, c.gamma, c.lambda, c.trace_cutoff, c.divergence_limit};
}

inline SarsaTeam make_learner(const Solver& solver) {
  const SolverConfig& c = solver.config();
  return SarsaTeam(solver.robot().n_active(), solver.tile_coder().n_features(), static_cast<int>(c.actions.size()),
                   solver.tile_coder().tilings(), c.trace_mode, sarsa_params(c));
}


/// Throws std::invalid_argument if `tip` [m], observed at the rest pose, is farther from the
/// origin than a proven reach bound by more than `margin` [m] (a from_function arm given a
/// reach smaller than its arm): such a bound would make targets out_of_reach untried.
inline void check_rest_tip_within_reach(const Robot& robot, const Eigen::Vector3d& tip, double margin = 0.0) {
  const double d = (tip - robot.origin()).norm();
  if (!robot.reach_estimated() && d > robot.reach() * (1.0 + 1e-9) + 1e-12 + margin) {
    throw std::invalid_argument("the tip of robot '" + robot.name() + "' at its rest pose is " + std::to_string(d) +
                                " m from its origin, beyond its reach of " + std::to_string(robot.reach()) +
                                " m: reach must bound |tip - origin| for every pose");
  }
}

/// The rest pose's observation `first`, checked against the reach. Exact measurements
/// (sigma = 0): check_rest_tip_within_reach. Under sensor noise sigma [m] a measured tip lies
/// up to a few sigma beyond a true bound, and a glitch anywhere: the margin is 6 sigma, and a
/// tip beyond it is observed twice more with `observe()`; the observation nearest the other
/// two (the medoid of the three) is checked with the margin, and returned.
template <typename Observe>
TipObservation checked_rest_observation(const Robot& robot, const TipObservation& first, double sigma,
                                        Observe&& observe) {
  if (!(sigma > 0.0)) {
    check_rest_tip_within_reach(robot, first.p);
    return first;
  }
  const double margin = 6.0 * sigma;
  if (robot.reach_estimated() || (first.p - robot.origin()).norm() <= robot.reach() * (1.0 + 1e-9) + 1e-12 + margin)
    return first;
  const TipObservation looks[3] = {first, observe(), observe()};
  int medoid = 0;
  double best = INFINITY;
  for (int i = 0; i < 3; ++i) {
    double sum = 0.0;
    for (int j = 0; j < 3; ++j) sum += (looks[i].p - looks[j].p).norm();
    if (sum < best) best = sum, medoid = i;
  }
  check_rest_tip_within_reach(robot, looks[medoid].p, margin);
  return looks[medoid];
}

/// The learners' goal hits are single observations: under sensor noise the best pose is
/// confirmed at the end, as the solve's next confirmation (`confirmations`, updated).
/// Moves the arm there; true if it was confirmed.
inline bool confirm_best(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best, const Task& task,
                  const Sensing& sensing, int& confirmations) {
  arm.move(best.q, best.p, best.R);
  ArmSession check(robot, fk, arm, best, task, 0, nullptr);
  Sensing next = sensing;
  next.attempt = confirmations + 1;
  check.set_sensing(next);
  check.confirm(best.q);
  confirmations = check.sensing().attempt - 1;
  return best.confirmed;
}

/// The learner state one thread reuses from solve to solve: its FK workspace
/// and the team of agents. Agents are reset between solves, which costs only
/// the features the last solve visited.
struct Solver::Workspace {
  explicit Workspace(const Solver& solver) : fk(solver.robot()), learner(make_learner(solver)) { sense(solver); }
  /// A copy of other's learners with a workspace of its own for FK.
  Workspace(const Solver& solver, const Workspace& other) : fk(solver.robot()), learner(other.learner) {
    sense(solver);
  }
  /// Under sensor noise a lost measurement (NaN from fk) is retried, not an error.
  void sense(const Solver& solver) {
    if (solver.config().sensor_noise > 0.0) fk.set_lost_retries(ForwardKinematics::kLostRetries);
  }
  ForwardKinematics fk;
  SarsaTeam learner;
  /// Confirmations made so far in the current solve (under sensor noise): every session of
  /// one solve (attempts, the final check) spends one budget of 1 - confidence (sensing.hpp).
  int confirmations = 0;
};

/// Where an attempt starts and what it keeps. The default is a solve from scratch:
/// the arm at rest (its tip observed), fresh learners, no estimate, and the
/// pipeline config.mode asks for.
struct Solver::Begin {
  const ArmState* arm = nullptr;              ///< where the arm is and its tip; null: at rest
  const Eigen::Vector3d* rest_tip = nullptr;  ///< the tip at rest, if known
  bool in_sequence = false;    ///< solve_sequence: mode auto runs the precise pipeline whatever the radius
  bool keep_learners = false;  ///< the learners' weights carry over
  Experience* experience = nullptr;  ///< a sequence's experience: remembered, and offered to the solve
};

/// What solve_sequence carries over: the experience and the workspace that holds the
/// learners, behind a mutex (one sequence at a time).
struct Solver::Sequence {
  explicit Sequence(const Solver& solver) : experience(solver.fresh_experience()), ws(solver) {}
  Sequence(const Solver& solver, const Sequence& other) : experience(other.experience), ws(solver, other.ws) {}
  std::mutex mutex;
  std::atomic<std::thread::id> runner{};  ///< the thread running solve_sequence (none: no thread)
  Experience experience;
  Workspace ws;
};


struct Sensing;
class Task;

namespace detail {
/// The result's pose fields from the best pose: q, position, errors, reached (under sensor
/// noise: confirmed, with the estimate's standard error, observations, `lost`
/// measurements and the reason of an unconfirmed end). solve_result.cpp.
void write_best(SolveResult& res, const Task& task, const BestPose& best, const SolverConfig& c,
                const Sensing& sensing, long long lost);
}  // namespace detail

}  // namespace marl_ik
