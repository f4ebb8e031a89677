#include "marl_ik/solver.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>

#include "marl_ik/agent.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/learner.hpp"
#include "marl_ik/reward.hpp"
#include "marl_ik/sensing.hpp"
#include "marl_ik/controller.hpp"
#include "learning_stage.hpp"
#include "precise.hpp"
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
  // Rewards are -ceil(distance / reward_quantum): over the reach they must stay within the
  // divergence limit, else every learning solve ends diverged at once.
  if (robot_.reach() / config_.reward_quantum > config_.divergence_limit) {
    std::ostringstream m;  // 6 digits: the numbers are orders of magnitude
    m << "reward_quantum = " << config_.reward_quantum << " m gives rewards down to -"
      << robot_.reach() / config_.reward_quantum << " over the reach of robot '" << robot_.name() << "' ("
      << robot_.reach() << " m), beyond divergence_limit (" << config_.divergence_limit
      << "): every learning solve would diverge; use reward_quantum >= " << robot_.reach() / config_.divergence_limit
      << " m";
    throw std::invalid_argument(m.str());
  }
  // One solve's learners: a weight and a trace slot per weight and agent (JointAgent).
  const int64_t bytes = int64_t{robot_.n_active()} * weights * int64_t{sizeof(double) + sizeof(int32_t)};
  if (bytes > int64_t{kMaxLearnerBytes}) {
    detail::fail("the learners of robot '", robot_.name(), "' would take ", bytes, " bytes per solve (",
                 robot_.n_active(), " unlocked joints x ", coder_.n_features(), " features (tilings x tiles) x ",
                 config_.actions.size(), " actions x 12 bytes), more than the ", kMaxLearnerBytes,
                 " allowed (Solver::kMaxLearnerBytes): lock joints, or use fewer tilings, tiles or actions");
  }
}

Solver::Solver(const Solver& other)
    : robot_(other.robot_),
      config_(other.config_),
      setup_evaluations_(other.setup_evaluations_),
      coder_(other.coder_),
      pool_(other.pool_) {
  if (other.sequence_) {
    other.check_not_inside_sequence("copies it");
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

Target Solver::check_target(const Target& target, const std::string& name) const {
  Target out;
  out.position = check_target(Eigen::VectorXd(target.position), name + ".position");
  if (target.rotation) out.rotation = check_rotation(*target.rotation, name + ".rotation");
  if (target.direction) out.direction = check_direction(*target.direction, name + ".direction");
  if (out.rotation && out.direction) detail::fail(name, " has a rotation and a direction: give one of them");
  return out;
}

Task Solver::task(const Target& target) const {
  return Task(robot_, target, config_.target_radius,
              OrientationSettings{config_.orientation_tolerance, config_.orientation_scale});
}

SolveResult Solver::solve(const Eigen::VectorXd& target, uint64_t seed,
                          const std::atomic<bool>* stop) const {
  const Eigen::Vector3d checked = check_target(target, "target");
  Lease ws(*this);
  return run(Task(robot_, checked, config_.target_radius), seed, *ws, stop, Begin{});
}

SolveResult Solver::solve(const Target& target, uint64_t seed, const std::atomic<bool>* stop) const {
  const Task checked = task(check_target(target, "target"));
  Lease ws(*this);
  return run(checked, seed, *ws, stop, Begin{});
}

std::vector<SolveResult> Solver::solve_many(const Eigen::MatrixXd& targets, uint64_t seed,
                                            int threads, const std::atomic<bool>* stop) const {
  std::vector<Task> tasks;
  tasks.reserve(static_cast<std::size_t>(targets.rows()));
  for (Eigen::Index i = 0; i < targets.rows(); ++i) {
    tasks.emplace_back(robot_, check_target(targets.row(i).transpose(), "targets[" + std::to_string(i) + "]"),
                       config_.target_radius);
  }
  return solve_checked(tasks, seed, threads, stop);
}

std::vector<SolveResult> Solver::solve_many(const std::vector<Target>& targets, uint64_t seed, int threads,
                                            const std::atomic<bool>* stop) const {
  std::vector<Task> tasks;
  tasks.reserve(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    tasks.push_back(task(check_target(targets[i], "targets[" + std::to_string(i) + "]")));
  }
  return solve_checked(tasks, seed, threads, stop);
}

std::vector<SolveResult> Solver::solve_checked(const std::vector<Task>& checked, uint64_t seed, int threads,
                                               const std::atomic<bool>* stop) const {
  const int n = static_cast<int>(checked.size());
  const int n_workers = workers(threads, n);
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

SolveResult Solver::run(const Task& task, uint64_t seed, Workspace& ws, const std::atomic<bool>* stop,
                        const Begin& begin) const {
  const Clock::time_point start = Clock::now();
  const Eigen::Vector3d& target = task.target().position;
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
      out.rotation = begin.arm->R;
    } else {
      out.q = robot_.rest();
      const long long fk_before = ws.fk.evaluations();
      const TipObservation o = checked_rest_observation(robot_, task.observe(ws.fk, out.q), config_.sensor_noise,
                                                        [&] { return task.observe(ws.fk, out.q); });
      out.position = o.p;
      out.rotation = o.R;
      out.fk_evaluations = ws.fk.evaluations() - fk_before;
    }
    out.oriented = task.oriented();
    out.angle_error = task.angle(TipObservation{out.position, out.rotation});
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
  ws.confirmations = 0;  // the solve's confirmations share one budget (sensing.hpp)
  for (int attempt = 0; attempt < config_.attempts; ++attempt) {
    SolveResult next = run_attempt(task, attempt_seed(seed, attempt), ws, stop, start, begin);
    for (EpisodeRecord& e : next.history) e.attempt = attempt;
    if (attempt == 0) {
      res = std::move(next);
    } else {
      // Keep the closer pose with its status; add up the work of every attempt.
      res.episodes += next.episodes;
      res.actions += next.actions;
      res.fk_evaluations += next.fk_evaluations;
      res.lost_measurements += next.lost_measurements;
      res.goal_hits += next.goal_hits;
      res.joint_travel += next.joint_travel;
      res.stages += next.stages;
      res.history.insert(res.history.end(), next.history.begin(), next.history.end());
      const bool interrupted = next.status == Status::Interrupted || next.status == Status::TimeLimit;
      if (next.error < res.error || next.reached) {
        res.q = next.q;
        res.position = next.position;
        res.rotation = next.rotation;
        res.error = next.error;
        res.error_sd = next.error_sd;
        res.observations_of_final = next.observations_of_final;
        res.reason = next.reason;
        res.angle_error = next.angle_error;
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

/// The paper's status rule: its convergence (a greedy episode reached the goal), else
/// Reached once any episode reached it.
Status paper_status(const detail::StageEnd& end, const detail::StopCheck& must_stop, bool reached, int goal_hits,
                    double target_distance, double reach) {
  if (end.diverged) return Status::Diverged;
  if (end.converged) return Status::Converged;
  if (must_stop.interrupted()) return Status::Interrupted;
  if (must_stop.out_of_time()) return Status::TimeLimit;
  if (reached || goal_hits > 0) return Status::Reached;
  if (target_distance > reach + 1e-9) return Status::OutOfReach;
  return Status::NotReached;
}

/// The pipeline an attempt runs: config.mode, where auto means precise in a sequence.
SolveMode pipeline(const SolverConfig& c, bool in_sequence) {
  return c.mode == SolveMode::Auto && in_sequence ? SolveMode::Precise : c.mode;
}

}  // namespace

SolveResult Solver::run_attempt(const Task& task, uint64_t seed, Workspace& ws, const std::atomic<bool>* stop,
                                Clock::time_point start, const Begin& begin) const {
  const Eigen::Vector3d& target = task.target().position;
  if (!begin.keep_learners) ws.learner.reset();
  const long long fk_before = ws.fk.evaluations();
  const long long lost_before = ws.fk.lost();
  const bool noisy = config_.sensor_noise > 0.0;
  Rng rng(seed);
  detail::StopCheck must_stop(stop, start, config_.max_seconds, !robot_.concurrent());
  ArmState arm;
  std::optional<Eigen::Vector3d> rest_tip;
  if (begin.rest_tip) rest_tip = *begin.rest_tip;
  if (begin.arm) {
    arm = *begin.arm;
    arm.travel = 0.0;
  } else {  // the arm starts at rest; observing its tip is the first sample
    arm.q = robot_.rest();
    const TipObservation o = checked_rest_observation(robot_, task.observe(ws.fk, arm.q), config_.sensor_noise,
                                                      [&] { return task.observe(ws.fk, arm.q); });
    arm.p = o.p;
    arm.R = o.R;
    if (!rest_tip) rest_tip = arm.p;
  }
  BestPose best{arm.q, arm.p, (arm.p - target).norm()};
  if (task.oriented()) {
    const TipObservation o{arm.p, arm.R};
    best.R = arm.R;
    best.angle = task.angle(o);
    best.score = task.score(o);
  }
  // In a sequence the arm's tip is remembered, not observed: only an observation of
  // this solve may reach the target.
  if (begin.experience) best.distance = best.score = std::numeric_limits<double>::infinity();

  SolveResult res;
  res.target = target;
  res.reach = robot_.reach();
  res.target_distance = (target - robot_.origin()).norm();
  detail::Tally tally;
  const SolveMode mode = pipeline(config_, begin.in_sequence);
  if (!noisy && task.reached(best.distance, best.angle)) {  // the start already reaches the target
    res.status = mode == SolveMode::Precise ? Status::Reached : Status::Converged;
  } else if (mode == SolveMode::Precise ||
             (mode == SolveMode::Auto && config_.target_radius < config_.refine_below)) {
    detail::PreciseInputs in{robot_, config_, task, ws.fk, rng, must_stop, ws.learner, coder_, rest_tip,
                             begin.experience, &ws.confirmations};
    detail::PreciseOutcome out = detail::run_precise(in, arm, best);
    res.status = out.status;
    tally = std::move(out.tally);
  } else {  // the paper's single stage
    tally.history.reserve(static_cast<std::size_t>(config_.episodes));
    const detail::StageContext ctx{robot_, config_, task, ws.fk, ws.learner, coder_, rng, must_stop, arm, best, tally};
    const detail::Stage paper{config_.target_radius, config_.reward_quantum, 1.0, config_.steps, config_.episodes, false};
    const detail::StageEnd end = detail::run_stage(ctx, paper);
    tally.stages = 1;
    res.status = paper_status(end, must_stop, task.reached(best.distance, best.angle), tally.goal_hits,
                              res.target_distance, res.reach);
  }
  const Sensing sensing(config_, task.rows() == 2 ? 2 : 3);
  if (noisy && (res.status == Status::Converged || res.status == Status::Reached) && !best.confirmed &&
      !confirm_best(robot_, ws.fk, arm, best, task, sensing, ws.confirmations)) {
    res.status = Status::NotReached;
  }
  arm.move(best.q, best.p, best.R);  // the arm ends at the pose it returns
  detail::write_best(res, task, best, config_, sensing, ws.fk.lost() - lost_before);
  res.history = std::move(tally.history);
  res.episodes = static_cast<int>(res.history.size());
  res.actions = tally.actions;
  res.goal_hits = tally.goal_hits;
  res.stages = tally.stages;
  res.fk_evaluations = ws.fk.evaluations() - fk_before;
  res.joint_travel = arm.travel;
  return res;
}

}  // namespace marl_ik
