#include "precise.hpp"

#include <algorithm>
#include <cmath>

namespace marl_ik::detail {

namespace {

double smallest_action(const std::vector<double>& actions) {
  double m = 0.0;
  for (const double a : actions) {
    if (a != 0.0 && (m == 0.0 || std::abs(a) < m)) m = std::abs(a);
  }
  return m > 0.0 ? m : 1.0;
}

double largest_action(const std::vector<double>& actions) {
  double m = 0.0;
  for (const double a : actions) m = std::max(m, std::abs(a));
  return m > 0.0 ? m : 1.0;
}

/// The finish's settings in actuator units: probes and steps relative to the actions.
FinishSettings finish_settings(const SolverConfig& c) {
  FinishSettings finish;
  finish.probe = c.finish_probe * smallest_action(c.actions);
  finish.max_step = c.finish_max_step * largest_action(c.actions);
  finish.budget = c.finish_budget;
  finish.patience = c.finish_patience;
  return finish;
}

/// The pipeline's status rule: only the final goal counts; a stage's goal hits do not.
Status precise_status(const PreciseInputs& in, const BestPose& best, bool diverged) {
  if (diverged) return Status::Diverged;
  if (in.must_stop.interrupted()) return Status::Interrupted;
  if (in.must_stop.out_of_time()) return Status::TimeLimit;
  if (best.distance <= in.config.target_radius) return Status::Reached;
  if ((in.target - in.robot.origin()).norm() > in.robot.reach() + 1e-9) return Status::OutOfReach;
  return Status::NotReached;
}

/// The stage plan: the approach, the finish after each stage, and which stage comes next.
class Pipeline {
 public:
  Pipeline(PreciseInputs& in, ArmState& arm, BestPose& best)
      : in_(in),
        c_(in.config),
        arm_(arm),
        best_(best),
        handover_(std::max(c_.target_radius, c_.handover_radius)),
        approach_{handover_, c_.reward_quantum, c_.approach_action_scale, c_.approach_steps, c_.approach_episodes,
                  true},
        finish_(finish_settings(c_)),
        largest_(largest_action(c_.actions)) {}

  PreciseOutcome run() {
    PreciseOutcome out;
    out.tally.history.reserve(static_cast<std::size_t>(c_.episodes));
    const bool diverged = stages(out.tally);
    out.status = precise_status(in_, best_, diverged);
    return out;
  }

 private:
  /// Runs the stages and finishes; returns true if the learners diverged.
  bool stages(Tally& tally) {
    Stage stage = approach_;
    bool stage_reached = true;        // the last learning stage reached its radius
    Eigen::VectorXd from_q = arm_.q;  // where the stage starts: the arm's pose, the rest pose, ...
    Eigen::Vector3d from_p = arm_.p;
    const StageContext ctx{in_.robot, c_, in_.target, in_.fk, in_.learners, in_.coder, in_.rng, in_.must_stop,
                           arm_,      best_, tally};
    for (int k = 0; k < c_.stages; ++k) {
      // The stage's own best pose: a new approach from rest must not fall back on a dead end.
      BestPose local{from_q, from_p, (from_p - in_.target).norm()};
      if (local.distance > stage.radius) {
        arm_.move(from_q, from_p);
        if (k > 0) in_.learners.reset();  // a new stage is a new learning problem
        const StageEnd end = run_stage(ctx, stage, &local);
        stage_reached = end.reached;
        ++tally.stages;
        if (end.diverged) return true;
        if (in_.must_stop.interrupted() || in_.must_stop.out_of_time()) return false;
      }
      if (best_.distance <= c_.target_radius) return false;
      arm_.move(local.q, local.p);
      const FinishEnd end = in_.finish.run(in_.robot, in_.fk, arm_, local, in_.target, c_.target_radius, finish_,
                                           [this] { return in_.must_stop(); });
      best_.offer(local.q, local.p, local.distance);
      if (end == FinishEnd::Reached || end == FinishEnd::Interrupted) return false;
      in_.finish.reset();  // a fresh estimate after the next stage
      if (local.distance > handover_ || !stage_reached) {
        // Never got near, or a finer stage made no headway: a new approach from rest,
        // with episodes twice as long as the last approach's (up to config.steps): short
        // episodes are a local search, longer ones explore (the paper's 100 steps).
        approach_.steps = std::min(std::max(c_.steps, approach_.steps), 2 * approach_.steps);
        stage = approach_;
        from_q = in_.robot.rest();
        from_p = rest_tip();
      } else {
        const double radius = std::max(c_.target_radius, 0.5 * local.distance);
        const double shrink = radius / stage.radius;
        stage.radius = radius;
        stage.quantum *= shrink;
        stage.action_scale = std::max(stage.action_scale * shrink, finish_.probe / largest_);
        from_q = local.q;
        from_p = local.p;
      }
    }
    return false;
  }

  /// The tip at the rest pose: known, or observed now (one evaluation).
  const Eigen::Vector3d& rest_tip() {
    if (!in_.rest_tip) in_.rest_tip = in_.fk.position(in_.robot.rest());
    return *in_.rest_tip;
  }

  PreciseInputs& in_;
  const SolverConfig& c_;
  ArmState& arm_;
  BestPose& best_;
  const double handover_;  // [m] the approach's goal
  Stage approach_;
  const FinishSettings finish_;
  const double largest_;   // the largest |action|
};

}  // namespace

PreciseOutcome run_precise(PreciseInputs& in, ArmState& arm, BestPose& best) {
  return Pipeline(in, arm, best).run();
}

}  // namespace marl_ik::detail
