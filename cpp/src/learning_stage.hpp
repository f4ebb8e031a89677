#pragma once
// Internal to the solver's sources: one learning stage, the piece that the paper's
// single stage (solver.cpp) and the precise pipeline (precise.cpp) both run. The
// agents learn to reach a radius, episode after episode, from the arm's pose; every
// step is the reach step of reach_step.hpp followed by the TD update.

#include <Eigen/Core>

#include <atomic>
#include <chrono>
#include <vector>

#include "marl_ik/config.hpp"
#include "marl_ik/learner.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/task.hpp"
#include "marl_ik/tile_coder.hpp"

namespace marl_ik::detail {

/// The caller's stop flag and the time budget of one attempt, asked before every FK
/// call. The flag is read at every call (a relaxed load: free, and an arm whose fk is
/// slow, a simulator or hardware, stops after the current step). The clock is read at
/// every call for a model that is not concurrent (a Python function, a simulator, an
/// arm) or once calls turn out slow (kCheckEvery of them took more than kSlowCheck),
/// else every kCheckEvery calls: the budget holds to within one FK call, or within
/// kSlowCheck where calls are fast.
class StopCheck {
 public:
  using Clock = std::chrono::steady_clock;
  /// `stop` may be null; `max_seconds` [s] counts from `start`, 0 = no budget;
  /// `every_call`: read the clock at every call from the first.
  StopCheck(const std::atomic<bool>* stop, Clock::time_point start, double max_seconds, bool every_call = false)
      : stop_(stop), start_(start), max_seconds_(max_seconds), last_check_(start), every_call_(every_call) {}

  /// True once the flag has been seen set or the budget has run out (and from then on).
  bool operator()() {
    if (interrupted_ || out_of_time_) return true;
    if (stop_ && stop_->load(std::memory_order_relaxed)) interrupted_ = true;
    if (max_seconds_ <= 0.0) return interrupted_;
    if (!every_call_ && --until_check_ > 0) return interrupted_;
    until_check_ = kCheckEvery;
    const Clock::time_point now = Clock::now();
    if (now - last_check_ > kSlowCheck) every_call_ = true;  // slow calls: from now on at every one
    last_check_ = now;
    if (std::chrono::duration<double>(now - start_).count() > max_seconds_) out_of_time_ = true;
    return interrupted_ || out_of_time_;
  }
  /// The stop flag was seen set.
  bool interrupted() const { return interrupted_; }
  /// The time budget ran out.
  bool out_of_time() const { return out_of_time_; }

  /// Calls between two reads of the clock while calls are fast.
  static constexpr int kCheckEvery = 128;
  /// kCheckEvery calls that take longer than this are slow [1 ms: 8 us a call].
  static constexpr std::chrono::milliseconds kSlowCheck{1};

 private:
  const std::atomic<bool>* stop_;
  Clock::time_point start_;
  double max_seconds_;
  Clock::time_point last_check_;
  bool every_call_;
  int until_check_ = 0;
  bool interrupted_ = false, out_of_time_ = false;
};

/// What one learning stage asks of the agents: reach `radius` from the arm's pose.
struct Stage {
  double radius;        ///< [m] goal of the stage
  double quantum;       ///< [m] distance per reward level
  double action_scale;  ///< multiplies config.actions
  int steps;            ///< actions per episode
  int episodes;         ///< episode budget
  bool first_hit;       ///< end at the first goal hit; else the paper's greedy convergence
  bool orientation = true;  ///< an oriented task's reward and goal include its orientation (false: the position's)
};

/// What the stages of an attempt add up.
struct Tally {
  std::vector<EpisodeRecord> history;  ///< one record per episode
  long long actions = 0;               ///< actions over all episodes
  int goal_hits = 0;                   ///< episodes that ended in the goal
  int stages = 0;                      ///< learning stages run
};

/// What a learning stage works on, all owned by the caller (the attempt): the problem,
/// the agents with the state coding and the RNG, the checks, and what the stage moves.
struct StageContext {
  const Robot& robot;
  const SolverConfig& config;     ///< actions, epsilon, greedy_after, reward_guided, stop_on_convergence
  const Task& task;               ///< the target (position, pose or direction)
  ForwardKinematics& fk;          ///< every evaluation goes through it (counted there)
  SarsaTeam& learners;            ///< one agent per unlocked joint
  const TileCoder& coder;         ///< the agents' state: the tip's tile features
  Rng& rng;                       ///< every random draw of the attempt
  StopCheck& must_stop;           ///< the stop flag and the time budget
  ArmState& arm;                  ///< where the arm is; every motion adds to its travel
  BestPose& best;                 ///< the closest pose of the attempt
  Tally& tally;                   ///< each episode's record, actions and goal hits are added here
};

/// How a stage ended.
struct StageEnd {
  bool converged = false;  ///< a greedy episode reached the goal (the paper's convergence)
  bool reached = false;    ///< some episode reached the goal
  bool diverged = false;   ///< the weights blew up (the attempt ends as Diverged)
};

/// The agents learn to reach stage.radius, episode after episode, from the arm's pose.
/// With the reward-guided mechanism each episode starts from the best pose of the
/// stage and each improvement halves epsilon. Ends at the episode budget, at
/// divergence, when ctx.must_stop() is true, at convergence (stop_on_convergence) or,
/// with stage.first_hit, at the first goal hit. `stage_best`, if given, keeps the
/// stage's own closest pose besides ctx.best.
StageEnd run_stage(const StageContext& ctx, const Stage& stage, BestPose* stage_best = nullptr);

}  // namespace marl_ik::detail
