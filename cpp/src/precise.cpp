#include "precise.hpp"

#include <algorithm>
#include <cmath>

#include "reaching.hpp"

namespace marl_ik::detail {

namespace {

/// The pipeline's status rule: only the final goal counts; a stage's goal hits do not.
Status precise_status(const PreciseInputs& in, const BestPose& best, bool diverged) {
  if (diverged) return Status::Diverged;
  // Under sensor noise only a confirmed pose is reached (sensing.hpp).
  if (in.config.sensor_noise > 0.0 ? best.confirmed : in.task.reached(best.distance, best.angle)) return Status::Reached;
  if (in.must_stop.interrupted()) return Status::Interrupted;
  if (in.must_stop.out_of_time()) return Status::TimeLimit;
  if ((in.task.target().position - in.robot.origin()).norm() > in.robot.reach() + 1e-9) return Status::OutOfReach;
  return Status::NotReached;
}

}  // namespace

PreciseOutcome run_precise(PreciseInputs& in, ArmState& arm, BestPose& best) {
  PreciseOutcome out;
  bool diverged = false;
  ReachingInputs reaching{in.robot, in.config, in.task, in.fk, in.rng, [&in] { return in.must_stop(); },
                          in.experience, {}, in.confirmations};
  if (in.config.precise_learners) {
    // The agents approach handover_radius with coarse actions and short episodes,
    // ending at the first hit; the controller takes over from their best pose.
    reaching.approach = [&](ArmState& a, BestPose& b) {
      const SolverConfig& c = in.config;
      // The approach is to a position: the controller turns the tip of an oriented target.
      const Stage stage{std::max(c.target_radius, c.handover_radius), c.reward_quantum, c.approach_action_scale,
                        c.approach_steps, c.approach_episodes, true, false};
      out.tally.history.reserve(static_cast<std::size_t>(c.approach_episodes));
      const StageContext ctx{in.robot, c, in.task, in.fk, in.learners, in.coder, in.rng, in.must_stop, a, b,
                             out.tally};
      const StageEnd end = run_stage(ctx, stage);
      out.tally.stages = 1;
      diverged = end.diverged;
      return !diverged;
    };
  }
  run_reaching(reaching, arm, best);
  out.status = precise_status(in, best, diverged);
  return out;
}

}  // namespace marl_ik::detail
