#include "learning_stage.hpp"

#include <algorithm>

#include "marl_ik/reward.hpp"
#include "reach_step.hpp"

namespace marl_ik::detail {

namespace {

/// One stage's run: what it carries from episode to episode.
class StageRun {
 public:
  StageRun(const StageContext& ctx, const Stage& stage, BestPose* stage_best)
      : ctx_(ctx),
        stage_(stage),
        stage_best_(stage_best),
        reward_{stage.radius, stage.quantum},
        s_(static_cast<std::size_t>(ctx.coder.tilings())),
        actions_(ctx.config.actions),
        start_q_(ctx.arm.q),
        start_p_(ctx.arm.p),
        start_R_(ctx.arm.R),
        best_q_(start_q_),
        best_p_(start_p_),
        best_R_(start_R_),
        best_reward_(start_reward()),  // reward of the start pose
        best_seen_(best_reward_),
        epsilon_(ctx.config.epsilon),
        q_(ctx.robot.n_joints()) {
    for (double& a : actions_) a *= stage.action_scale;
  }

  StageEnd run() {
    const SolverConfig& c = ctx_.config;
    StageEnd end;
    int goal_hits = 0;
    for (int episode = 0; episode < stage_.episodes && !end.diverged && !ctx_.must_stop(); ++episode) {
      if (end.converged && c.stop_on_convergence) break;
      if (end.reached && stage_.first_hit) break;
      const bool greedy = goal_hits >= c.greedy_after;
      if (greedy) epsilon_ = 0.0;
      EpisodeRecord record;
      end.diverged = !run_episode(greedy, record);
      ctx_.tally.actions += record.steps;
      ctx_.tally.history.push_back(record);
      if (record.reached_goal) {
        ++goal_hits;
        end.reached = true;
        end.converged = end.converged || greedy;
      }
    }
    ctx_.tally.goal_hits += goal_hits;
    return end;
  }

 private:
  /// One episode from the stage's start (reward-guided: its best pose). Returns false
  /// if the weights diverged.
  bool run_episode(bool greedy, EpisodeRecord& record) {
    const SolverConfig& c = ctx_.config;
    SarsaTeam& learners = ctx_.learners;
    Eigen::Vector3d p;
    Eigen::Matrix3d R;
    if (c.reward_guided) {
      q_ = best_q_;
      p = best_p_;
      R = best_R_;
    } else {
      q_ = start_q_;
      p = start_p_;
      R = start_R_;
    }
    ctx_.arm.move(q_, p, R);  // back to the episode's start: a motion whose tip is known
    ctx_.coder.active_features(p, s_.data());
    learners.begin_episode(s_.data(), epsilon_, ctx_.rng);

    record.epsilon = epsilon_;
    bool diverged = false;
    for (int step = 0; step < stage_.steps && !ctx_.must_stop(); ++step) {
      const std::vector<int>& a = learners.actions();
      const TaskStepOutcome step_out =
          task_step(ctx_.robot, ctx_.fk, reward_, ctx_.task, stage_.orientation, q_,
                    [&](std::size_t i) { return actions_[static_cast<std::size_t>(a[i])]; });
      p = step_out.tip.p;
      R = step_out.tip.R;
      ctx_.arm.move(q_, p, R);
      const double r = step_out.reward;
      record.accumulated_reward += r;
      ++record.steps;
      best_seen_ = std::max(best_seen_, r);
      offer(ctx_.best, step_out);
      if (stage_best_) offer(*stage_best_, step_out);
      if (step_out.reached) {  // the goal is terminal
        learners.learn_terminal(r);
        record.reached_goal = true;
        break;
      }
      if (c.reward_guided && r > best_reward_) {
        best_reward_ = r;
        best_q_ = q_;
        best_p_ = p;
        best_R_ = R;
        if (!greedy) epsilon_ *= 0.5;
      }
      ctx_.coder.active_features(p, s_.data());
      if (!learners.learn_step(r, s_.data(), epsilon_, ctx_.rng)) {
        diverged = true;
        break;
      }
    }
    record.best_reward = best_seen_;
    return !diverged;
  }

  /// The reward of the stage's start, whose tip the arm's state holds.
  double start_reward() const {
    const TipObservation start{start_p_, start_R_};
    const Task& task = ctx_.task;
    const double d = task.distance(start);
    if (!task.oriented() || !stage_.orientation) return reward_(d);
    return reward_.reached(d) && task.reached(0.0, task.angle(start)) ? 0.0 : std::min(-1.0, reward_(task.score(start)));
  }

  /// Offers a step's pose to `best` (for position tasks as the distance alone).
  void offer(BestPose& best, const TaskStepOutcome& o) const {
    if (ctx_.task.oriented()) {
      best.offer(q_, o.tip.p, o.tip.R, o.distance, o.angle, o.score);
    } else {
      best.offer(q_, o.tip.p, o.distance);
    }
  }

  const StageContext& ctx_;
  const Stage& stage_;
  BestPose* stage_best_;
  const Reward reward_;
  std::vector<int32_t> s_;        // the active features of the current state
  std::vector<double> actions_;   // config.actions * stage.action_scale
  const Eigen::VectorXd start_q_;  // the stage's start
  const Eigen::Vector3d start_p_;
  const Eigen::Matrix3d start_R_;
  Eigen::VectorXd best_q_;        // the start of later episodes (reward-guided mechanism)
  Eigen::Vector3d best_p_;
  Eigen::Matrix3d best_R_;
  double best_reward_;            // reward of best_q_
  double best_seen_;              // best reward of any step of the stage
  double epsilon_;
  Eigen::VectorXd q_;
};

}  // namespace

StageEnd run_stage(const StageContext& ctx, const Stage& stage, BestPose* stage_best) {
  return StageRun(ctx, stage, stage_best).run();
}

}  // namespace marl_ik::detail
