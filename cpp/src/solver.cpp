#include "marl_ik/solver.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>

#include "marl_ik/agent.hpp"
#include "marl_ik/finish.hpp"
#include "reaching.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/learner.hpp"
#include "marl_ik/reward.hpp"
#include "solver_internal.hpp"
#include "validation.hpp"

namespace marl_ik {

std::string to_string(Status status) {
  switch (status) {
    case Status::Converged: return "converged";
    case Status::Reached: return "reached";
    case Status::NotReached: return "not_reached";
    case Status::Diverged: return "diverged";
    case Status::OutOfReach: return "out_of_reach";
    case Status::TimeLimit: return "time_limit";
    case Status::Interrupted: return "interrupted";
  }
  return "unknown";
}

namespace {

/// The agents' tile coder. Ranges are estimated (kRangeSamples + 1 evaluations, added to
/// `evaluations`) only if the config asks for it and its solves can run learners; a
/// solver whose solves never do codes the reach bound's ball instead and spends none.
TileCoder make_coder(const Robot& robot, const SolverConfig& c, long long& evaluations) {
  c.validate();
  const Eigen::Vector3d origin = robot.origin();
  SphericalRanges ranges;
  if (c.ranges == RangeMode::Given) {
    ranges = {c.r_min, c.r_max, c.theta_min, c.theta_max};
  } else if (c.runs_learners()) {
    ranges = SphericalRanges::estimate(robot, origin, Solver::kRangeSamples);
    evaluations += Solver::kRangeSamples + 1;
  } else {
    ranges = {0.0, std::max(robot.reach(), 1e-9), 0.0, M_PI};
  }
  return TileCoder(c.tilings, c.tiles, ranges, origin, robot.is_planar(), c.offsets);
}

}  // namespace

/// Workspaces not in use, kept for the next solve so that a solve does not
/// allocate (and the kernel zero) megabytes of weights each time. A solve
/// borrows one for its duration; at most max_idle_learners() are kept, so that
/// many solves at once (500 threads) leave at most that many behind.
struct Solver::WorkspacePool {
  std::mutex mutex;
  std::vector<std::unique_ptr<Workspace>> idle;
};

/// A workspace borrowed from the pool for one scope.
class Solver::Lease {
 public:
  explicit Lease(const Solver& solver) : pool_(*solver.pool_) {
    {
      std::lock_guard<std::mutex> lock(pool_.mutex);
      if (!pool_.idle.empty()) {
        ws_ = std::move(pool_.idle.back());
        pool_.idle.pop_back();
      }
    }
    if (!ws_) ws_ = std::make_unique<Workspace>(solver);
  }
  ~Lease() {
    std::unique_lock<std::mutex> lock(pool_.mutex);
    if (pool_.idle.size() < max_idle_learners()) {
      pool_.idle.push_back(std::move(ws_));
      return;
    }
    lock.unlock();
    ws_.reset();  // beyond what the next solves can use: freed, outside the lock
  }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  Workspace& operator*() { return *ws_; }

 private:
  WorkspacePool& pool_;
  std::unique_ptr<Workspace> ws_;
};

Solver::Solver(Robot robot, SolverConfig config)
    : robot_(std::move(robot)),
      config_(std::move(config)),
      coder_(make_coder(robot_, config_, setup_evaluations_)),
      pool_(std::make_shared<WorkspacePool>()) {
  // Weight indices are feature * n_actions + action, in 32 bits.
  const int64_t weights = int64_t{coder_.n_features()} * static_cast<int64_t>(config_.actions.size());
  if (weights > int64_t{std::numeric_limits<int32_t>::max()}) {
    detail::fail("tilings x tiles x actions = ", weights, " weights per agent, more than an int32 index holds");
  }
}

Solver::Solver(const Solver& other)
    : robot_(other.robot_),
      config_(other.config_),
      setup_evaluations_(other.setup_evaluations_),
      coder_(other.coder_),
      pool_(other.pool_) {
  if (other.sequence_) {
    std::lock_guard<std::mutex> lock(other.sequence_->mutex);
    sequence_ = std::make_unique<Sequence>(*this, *other.sequence_);
  }
}

Solver& Solver::operator=(const Solver& other) {
  if (this != &other) *this = Solver(other);
  return *this;
}

Solver::Solver(Solver&&) noexcept = default;
Solver& Solver::operator=(Solver&&) noexcept = default;
Solver::~Solver() = default;

std::size_t Solver::learner_bytes() const { return make_learner(*this).memory_bytes(); }

int Solver::cores() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::size_t Solver::max_idle_learners() { return static_cast<std::size_t>(cores()); }

std::size_t Solver::idle_learners() const {
  std::lock_guard<std::mutex> lock(pool_->mutex);
  return pool_->idle.size();
}

int Solver::workers(int threads, int n_targets) const {
  if (threads < 0) detail::fail("threads must be >= 0, got ", threads);
  if (!robot_.concurrent()) return 1;
  const int asked = threads > 0 ? std::min(threads, cores()) : cores();
  return std::max(1, std::min(asked, n_targets));
}

Eigen::Vector3d Solver::check_target(const Eigen::VectorXd& target, const std::string& name) const {
  detail::require_finite(name, target);
  Eigen::Vector3d out;
  if (robot_.is_planar() && target.size() == 2) {
    out = {target[0], target[1], 0.0};
  } else if (robot_.is_planar()) {
    if (target.size() != 3) detail::fail(name, " must have size 2 or 3 for a planar arm, got ", target.size());
    if (std::abs(target[2]) > 1e-9) {
      detail::fail(name, "[2] must be 0 for a planar arm (it moves in the x-y plane), got ", target[2]);
    }
    out = target.head<3>();
  } else {
    detail::require_size(name, target.size(), 3);
    out = target.head<3>();
  }
  // Any finite target is solved (one beyond the reach is out_of_reach), but its
  // distance from the origin must be a finite number too.
  if (!std::isfinite((out - robot_.origin()).stableNorm())) {
    detail::fail(name, " is too far from the origin of '", robot_.name(), "' for its distance to be a finite number");
  }
  return out;
}

SolveResult Solver::solve(const Eigen::VectorXd& target, uint64_t seed,
                          const std::atomic<bool>* stop) const {
  const Eigen::Vector3d checked = check_target(target, "target");
  Lease ws(*this);
  return run(checked, seed, *ws, stop, Begin{});
}

std::vector<SolveResult> Solver::solve_many(const Eigen::MatrixXd& targets, uint64_t seed,
                                            int threads, const std::atomic<bool>* stop) const {
  const int n = static_cast<int>(targets.rows());
  const int n_workers = workers(threads, n);
  std::vector<Eigen::Vector3d> checked(n);
  for (int i = 0; i < n; ++i) {
    checked[i] = check_target(targets.row(i).transpose(), "targets[" + std::to_string(i) + "]");
  }
  std::vector<SolveResult> results(n);
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  auto work = [&]() {
    try {
      Lease ws(*this);
      for (int i = next++; i < n && !failed; i = next++) {
        results[i] = run(checked[i], seed + static_cast<uint64_t>(i), *ws, stop, Begin{});
      }
    } catch (...) {
      if (!failed.exchange(true)) error = std::current_exception();
    }
  };
  if (n_workers <= 1) {
    work();
  } else {
    // A thread that cannot start (no memory for its stack, a process limit) stops the
    // call: the started workers end after their current target and are joined.
    std::vector<std::thread> pool;
    pool.reserve(n_workers);
    std::string start_error;
    for (int w = 0; w < n_workers && start_error.empty(); ++w) {
      try {
        pool.emplace_back(work);
      } catch (const std::system_error& e) {
        failed = true;
        start_error = e.what();
      }
    }
    for (auto& t : pool) t.join();
    if (!start_error.empty()) {
      throw std::runtime_error("solve_many could not start worker thread " + std::to_string(pool.size() + 1) +
                               " of " + std::to_string(n_workers) + " (threads = " + std::to_string(threads) +
                               "): " + start_error + "; use fewer threads or free memory");
    }
  }
  if (error) std::rethrow_exception(error);
  return results;
}

namespace {

/// The seed of attempt k of a solve seeded `seed`: attempt 0 uses the seed
/// itself; later ones a SplitMix64 mix of it, so that they do not collide with
/// the seed + i of neighbouring targets in solve_many.
uint64_t attempt_seed(uint64_t seed, int attempt) {
  if (attempt == 0) return seed;
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<uint64_t>(attempt);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

bool ends_the_solve(Status s) {
  return s == Status::Converged || s == Status::Reached || s == Status::Interrupted ||
         s == Status::TimeLimit || s == Status::OutOfReach;
}

}  // namespace

SolveResult Solver::run(const Eigen::Vector3d& target, uint64_t seed, Workspace& ws,
                        const std::atomic<bool>* stop, const Begin& begin) const {
  const Clock::time_point start = Clock::now();
  // A target farther than a proven reach bound plus the goal radius: no pose gets
  // within the radius, so no learning either. The rest pose is the closest one seen.
  // stableNorm keeps a 1e300 m distance finite.
  const double distance = (target - robot_.origin()).stableNorm();
  if (!robot_.reach_estimated() && distance > robot_.reach() + config_.target_radius + 1e-9) {
    SolveResult out;
    out.status = Status::OutOfReach;
    if (begin.arm) {  // a sequence: the arm stays where it is, its tip known
      out.q = begin.arm->q;
      out.position = begin.arm->p;
    } else {
      out.q = robot_.rest();
      const long long fk_before = ws.fk.evaluations();
      out.position = ws.fk.position(out.q);
      out.fk_evaluations = ws.fk.evaluations() - fk_before;
    }
    out.target = target;
    out.error = (out.position - target).stableNorm();
    out.target_distance = distance;
    out.reach = robot_.reach();
    out.episodes = 0;
    out.attempts = 0;
    out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
  }
  SolveResult res;
  for (int attempt = 0; attempt < config_.attempts; ++attempt) {
    SolveResult next = run_attempt(target, attempt_seed(seed, attempt), ws, stop, start, begin);
    for (EpisodeRecord& e : next.history) e.attempt = attempt;
    if (attempt == 0) {
      res = std::move(next);
    } else {
      // Keep the closer pose with its status; add up the work of every attempt.
      res.episodes += next.episodes;
      res.actions += next.actions;
      res.fk_evaluations += next.fk_evaluations;
      res.goal_hits += next.goal_hits;
      res.joint_travel += next.joint_travel;
      res.stages += next.stages;
      res.history.insert(res.history.end(), next.history.begin(), next.history.end());
      const bool interrupted = next.status == Status::Interrupted || next.status == Status::TimeLimit;
      if (next.error < res.error || next.reached) {
        res.q = next.q;
        res.position = next.position;
        res.error = next.error;
        res.reached = next.reached;
        res.status = next.status;
      } else if (interrupted) {
        res.status = next.status;
      }
    }
    res.attempts = attempt + 1;
    if (ends_the_solve(res.status)) break;
  }
  res.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return res;
}

namespace {

/// What one learning stage asks of the agents: reach `radius` from the arm's pose.
struct Stage {
  double radius;        ///< [m] goal of the stage
  double quantum;       ///< [m] distance per reward level
  double action_scale;  ///< multiplies config.actions
  int steps;            ///< actions per episode
  int episodes;         ///< episode budget
  bool first_hit;       ///< end at the first goal hit; else the paper's greedy convergence
};

}  // namespace

/// One attempt of a solve: a fresh learner seeded `seed`, run as the paper's
/// single stage, or as the precise pipeline (approach stage, model-free finish,
/// finer stages when the finish stalls). Owns the attempt's bookkeeping; the
/// TD step is the learner's, the goal test the reward's.
class Solver::Attempt {
 public:
  Attempt(const Solver& solver, const Eigen::Vector3d& target, uint64_t seed, Workspace& ws,
          const std::atomic<bool>* stop, Clock::time_point start, const Begin& begin)
      : s_(solver), c_(solver.config_), target_(target), rng_(seed), ws_(ws), stop_(stop), start_(start),
        begin_(begin) {}

  SolveResult run() {
    if (!begin_.keep_learners) ws_.learner.reset();
    if (!begin_.keep_estimate) ws_.finish.reset();
    fk_before_ = ws_.fk.evaluations();
    res_.target = target_;
    res_.history.reserve(c_.episodes);
    res_.reach = s_.robot_.reach();
    res_.target_distance = (target_ - s_.robot_.origin()).norm();
    if (begin_.arm) {
      arm_ = *begin_.arm;
      arm_.travel = 0.0;
    } else {  // the arm starts at rest; observing its tip is the first sample
      arm_.q = s_.robot_.rest();
      arm_.p = ws_.fk.position(arm_.q);
    }
    if (begin_.rest_tip) {
      rest_p_ = *begin_.rest_tip;
      rest_known_ = true;
    } else if (!begin_.arm) {
      rest_p_ = arm_.p;
      rest_known_ = true;
    }
    best_ = {arm_.q, arm_.p, (arm_.p - target_).norm()};
    // In a sequence the arm's tip is remembered, not observed: only an observation of
    // this solve may reach the target.
    if (begin_.experience) best_.distance = std::numeric_limits<double>::infinity();

    const Reward goal{c_.target_radius, c_.reward_quantum};
    bool converged = false;
    if (goal.reached(best_.distance)) {
      converged = !begin_.staged;  // the start is already inside the target radius
    } else if (begin_.staged || c_.target_radius < c_.refine_below) {
      precise_ = true;
      if (c_.precise_learners) {
        run_precise();
      } else {
        run_controller();
      }
    } else {
      const Stage paper{c_.target_radius, c_.reward_quantum, 1.0, c_.steps, c_.episodes, false};
      converged = learn(paper).converged;
      res_.stages = 1;
    }
    return result(converged, goal);
  }

 private:
  /// The caller's stop flag is read every step (a relaxed load: free, and an arm whose
  /// fk is slow, a simulator or hardware, stops after the current step); the time
  /// budget every kCheckEvery steps.
  bool must_stop() {
    if (interrupted_ || out_of_time_) return true;
    if (stop_ && stop_->load(std::memory_order_relaxed)) interrupted_ = true;
    if (--until_check_ > 0) return interrupted_;
    until_check_ = kCheckEvery;
    if (c_.max_seconds > 0.0 && std::chrono::duration<double>(Clock::now() - start_).count() > c_.max_seconds) {
      out_of_time_ = true;
    }
    return interrupted_ || out_of_time_;
  }

  /// The agents learn to reach stage.radius, episode after episode, from the arm's
  /// pose. With the reward-guided mechanism each episode starts from the best pose
  /// of the stage and each improvement halves epsilon. Returns true if a greedy
  /// episode reached the goal (the paper's convergence) and whether any step did.
  struct Learnt {
    bool converged = false;
    bool reached = false;
  };
  Learnt learn(const Stage& stage, BestPose* stage_best = nullptr) {
    const Robot& robot = s_.robot_;
    const std::vector<int>& joints = robot.active_joints();
    const int n_agents = robot.n_active();
    const Eigen::VectorXd& lower = robot.lower();
    const Eigen::VectorXd& upper = robot.upper();
    const Reward reward{stage.radius, stage.quantum};
    SarsaTeam& learner = ws_.learner;
    std::vector<int32_t> s(s_.coder_.tilings());
    std::vector<double> actions = c_.actions;
    for (double& a : actions) a *= stage.action_scale;

    // The start of later episodes (reward-guided mechanism): the stage's best pose.
    const Eigen::VectorXd start_q = arm_.q;
    const Eigen::Vector3d start_p = arm_.p;
    Eigen::VectorXd best_q = start_q;
    Eigen::Vector3d best_p = start_p;
    double best_reward = reward((best_p - target_).norm());  // reward of the start pose
    double best_seen = best_reward;                          // best reward of any step
    double epsilon = c_.epsilon;
    bool converged = false, reached = false;
    int goal_hits = 0;
    Eigen::VectorXd q(robot.n_joints());

    for (int episode = 0; episode < stage.episodes && !diverged_ && !must_stop(); ++episode) {
      if (converged && c_.stop_on_convergence) break;
      if (reached && stage.first_hit) break;
      const bool greedy = goal_hits >= c_.greedy_after;
      if (greedy) epsilon = 0.0;
      Eigen::Vector3d p;
      if (c_.reward_guided) {
        q = best_q;
        p = best_p;
      } else {
        q = start_q;
        p = start_p;
      }
      arm_.move(q, p);  // back to the episode's start: a motion whose tip is known
      s_.coder_.active_features(p, s.data());
      learner.begin_episode(s.data(), epsilon, rng_);

      EpisodeRecord record;
      record.epsilon = epsilon;
      for (int step = 0; step < stage.steps && !must_stop(); ++step) {
        const std::vector<int>& a = learner.actions();
        for (int i = 0; i < n_agents; ++i) {
          const int j = joints[i];
          q[j] = std::clamp(q[j] + actions[a[i]], lower[j], upper[j]);
        }
        p = ws_.fk.position(q);
        arm_.move(q, p);
        const double d = (p - target_).norm();
        const double r = reward(d);
        record.accumulated_reward += r;
        ++record.steps;
        best_seen = std::max(best_seen, r);
        best_.offer(q, p, d);
        if (stage_best) stage_best->offer(q, p, d);
        if (reward.reached(d)) {  // the goal is terminal
          learner.learn_terminal(r);
          record.reached_goal = true;
          break;
        }
        if (c_.reward_guided && r > best_reward) {
          best_reward = r;
          best_q = q;
          best_p = p;
          if (!greedy) epsilon *= 0.5;
        }
        s_.coder_.active_features(p, s.data());
        if (!learner.learn_step(r, s.data(), epsilon, rng_)) {
          diverged_ = true;
          break;
        }
      }
      record.best_reward = best_seen;
      res_.actions += record.steps;
      res_.history.push_back(record);
      if (record.reached_goal) {
        ++goal_hits;
        reached = true;
        converged = converged || greedy;
      }
    }
    res_.goal_hits += goal_hits;
    return {converged, reached};
  }

  /// The precise pipeline (target_radius < refine_below): the agents approach to
  /// handover_radius with coarse actions and short episodes; the model-free finish
  /// takes the arm from the best pose to the target. When the finish stalls, the
  /// learners take over again: near the target, a finer stage from the best pose
  /// (half the remaining distance, actions and reward quantum shrunk alike); still
  /// outside the handover radius, a new approach from the rest pose.
  void run_precise() {
    const double handover = std::max(c_.target_radius, c_.handover_radius);
    Stage approach{handover, c_.reward_quantum, c_.approach_action_scale, c_.approach_steps, c_.approach_episodes, true};
    const double smallest = smallest_action(), largest = largest_action();
    FinishSettings finish;
    finish.probe = c_.finish_probe * smallest;
    finish.max_step = c_.finish_max_step * largest;
    finish.budget = c_.finish_budget;
    finish.patience = c_.finish_patience;

    Stage stage = approach;
    bool stage_reached = true;      // the last learning stage reached its radius
    Eigen::VectorXd from_q = arm_.q;  // where the stage starts: the arm's pose, the rest pose, ...
    Eigen::Vector3d from_p = arm_.p;
    for (int k = 0; k < c_.stages; ++k) {
      // The stage's own best pose: a new approach from rest must not fall back on a dead end.
      BestPose local{from_q, from_p, (from_p - target_).norm()};
      if (local.distance > stage.radius) {
        arm_.move(from_q, from_p);
        if (k > 0) ws_.learner.reset();  // a new stage is a new learning problem
        stage_reached = learn(stage, &local).reached;
        ++res_.stages;
        if (diverged_ || interrupted_ || out_of_time_) return;
      }
      if (best_.distance <= c_.target_radius) return;
      arm_.move(local.q, local.p);
      const FinishEnd end = ws_.finish.run(s_.robot_, ws_.fk, arm_, local, target_, c_.target_radius, finish,
                                           [this] { return must_stop(); });
      best_.offer(local.q, local.p, local.distance);
      if (end == FinishEnd::Reached || end == FinishEnd::Interrupted) return;
      ws_.finish.reset();  // a fresh estimate after the next stage
      if (local.distance > handover || !stage_reached) {
        // Never got near, or a finer stage made no headway: a new approach from rest,
        // with episodes twice as long as the last approach's (up to config.steps): short
        // episodes are a local search, longer ones explore (the paper's 100 steps).
        approach.steps = std::min(std::max(c_.steps, approach.steps), 2 * approach.steps);
        stage = approach;
        from_q = s_.robot_.rest();
        from_p = rest_tip();
      } else {
        const double radius = std::max(c_.target_radius, 0.5 * local.distance);
        const double shrink = radius / stage.radius;
        stage.radius = radius;
        stage.quantum *= shrink;
        stage.action_scale = std::max(stage.action_scale * shrink, finish.probe / largest);
        from_q = local.q;
        from_p = local.p;
      }
    }
  }

  /// The precise solve without learners (reaching.hpp): the controller, from what the
  /// sequence's experience offers first.
  void run_controller() {
    detail::ReachingInputs in{s_.robot_, c_, target_, ws_.fk, rng_, [this] { return must_stop(); },
                              begin_.experience};
    detail::run_reaching(in, arm_, best_);
  }

  /// The tip at the rest pose: known, or observed now (one evaluation).
  const Eigen::Vector3d& rest_tip() {
    if (!rest_known_) {
      rest_p_ = ws_.fk.position(s_.robot_.rest());
      rest_known_ = true;
    }
    return rest_p_;
  }

  double smallest_action() const {
    double m = 0.0;
    for (const double a : c_.actions) {
      if (a != 0.0 && (m == 0.0 || std::abs(a) < m)) m = std::abs(a);
    }
    return m > 0.0 ? m : 1.0;
  }
  double largest_action() const {
    double m = 0.0;
    for (const double a : c_.actions) m = std::max(m, std::abs(a));
    return m > 0.0 ? m : 1.0;
  }

  SolveResult result(bool converged, const Reward& goal) {
    arm_.move(best_.q, best_.p);  // the arm ends at the pose it returns
    res_.episodes = static_cast<int>(res_.history.size());
    res_.q = best_.q;
    res_.position = best_.p;
    res_.error = std::isfinite(best_.distance) ? best_.distance : (best_.p - target_).norm();
    res_.reached = goal.reached(best_.distance);
    res_.fk_evaluations = ws_.fk.evaluations() - fk_before_;
    res_.joint_travel = arm_.travel;
    if (diverged_) {
      res_.status = Status::Diverged;
    } else if (converged) {
      res_.status = Status::Converged;
    } else if (interrupted_) {
      res_.status = Status::Interrupted;
    } else if (out_of_time_) {
      res_.status = Status::TimeLimit;
    } else if (res_.reached || (res_.stages <= 1 && !precise_ && res_.goal_hits > 0)) {
      res_.status = Status::Reached;  // precise solves: only the final goal counts
    } else if (res_.target_distance > res_.reach + 1e-9) {
      res_.status = Status::OutOfReach;
    } else {
      res_.status = Status::NotReached;
    }
    return std::move(res_);
  }

  static constexpr int kCheckEvery = 128;

  const Solver& s_;
  const SolverConfig& c_;
  const Eigen::Vector3d target_;
  Rng rng_;
  Workspace& ws_;
  const std::atomic<bool>* stop_;
  const Clock::time_point start_;
  const Begin& begin_;
  SolveResult res_;
  ArmState arm_;
  BestPose best_;
  Eigen::Vector3d rest_p_ = Eigen::Vector3d::Zero();  // tip at the rest pose, once rest_known_
  bool rest_known_ = false;
  long long fk_before_ = 0;
  int until_check_ = 0;
  bool interrupted_ = false, out_of_time_ = false, diverged_ = false;
  bool precise_ = false;  // the precise pipeline runs (target_radius < refine_below)
};

SolveResult Solver::run_attempt(const Eigen::Vector3d& target, uint64_t seed, Workspace& ws,
                                const std::atomic<bool>* stop, Clock::time_point start,
                                const Begin& begin) const {
  return Attempt(*this, target, seed, ws, stop, start, begin).run();
}

}  // namespace marl_ik
