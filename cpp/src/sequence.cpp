// Solver::solve_sequence and the experience it carries from one target to the next (solver.hpp).

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "solver_internal.hpp"

namespace marl_ik {

std::vector<SolveResult> Solver::solve_sequence(const Eigen::MatrixXd& targets, uint64_t seed,
                                                const std::atomic<bool>* stop) {
  std::vector<Task> tasks;
  tasks.reserve(static_cast<std::size_t>(targets.rows()));
  for (Eigen::Index i = 0; i < targets.rows(); ++i) {
    tasks.emplace_back(robot_, check_target(targets.row(i).transpose(), "targets[" + std::to_string(i) + "]"),
                       config_.target_radius);
  }
  return sequence_of(tasks, seed, stop);
}

std::vector<SolveResult> Solver::solve_sequence(const std::vector<Target>& targets, uint64_t seed,
                                                const std::atomic<bool>* stop) {
  std::vector<Task> tasks;
  tasks.reserve(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    tasks.push_back(task(check_target(targets[i], "targets[" + std::to_string(i) + "]")));
  }
  return sequence_of(tasks, seed, stop);
}

std::vector<SolveResult> Solver::sequence_of(const std::vector<Task>& tasks, uint64_t seed,
                                             const std::atomic<bool>* stop) {
  const int n = static_cast<int>(tasks.size());
  check_not_inside_sequence("runs solve_sequence");
  if (!sequence_) sequence_ = std::make_unique<Sequence>(*this);
  std::lock_guard<std::mutex> lock(sequence_->mutex);
  struct Running {  // marks this thread as the sequence's while it runs
    std::atomic<std::thread::id>& runner;
    explicit Running(std::atomic<std::thread::id>& r) : runner(r) { runner = std::this_thread::get_id(); }
    ~Running() { runner = std::thread::id(); }
  } running(sequence_->runner);
  Experience& ex = sequence_->experience;
  Workspace& ws = sequence_->ws;
  std::vector<SolveResult> results(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& target = tasks[static_cast<std::size_t>(i)].target().position;
    if (stop && stop->load(std::memory_order_relaxed)) {  // the rest of the sequence is not started
      results[i].status = Status::Interrupted;
      results[i].target = target;
      results[i].q = ex.arm_known ? ex.q : robot_.rest();
      results[i].position = ex.tip;
      results[i].error = (ex.tip - target).norm();
      results[i].attempts = 0;
      continue;
    }
    const long long fk_before = ws.fk.evaluations();
    ArmState arm;
    if (!ex.arm_known) {  // the first target: the arm is at rest; observe its tip
      arm.q = robot_.rest();
      arm.p = ws.fk.position(arm.q);
      check_rest_tip_within_reach(robot_, arm.p, config_.sensor_noise);
      ex.memory.add(arm.q, arm.p);
      if (ex.surrogate) ex.surrogate->add(arm.q, arm.p);
      ex.rest_tip = arm.p;
      ex.rest_tip_known = true;
      ex.arm_known = true;
    } else {
      arm.q = ex.q;
      arm.p = ex.tip;
    }
    Begin begin;
    begin.arm = &arm;
    begin.rest_tip = ex.rest_tip_known ? &ex.rest_tip : nullptr;
    begin.in_sequence = true;
    begin.keep_learners = config_.keep_learners;
    begin.experience = &ex;
    SolveResult r = run(tasks[static_cast<std::size_t>(i)], seed + static_cast<uint64_t>(i), ws, stop, begin);
    r.fk_evaluations = ws.fk.evaluations() - fk_before;
    ex.q = r.q;
    ex.tip = r.position;
    if (r.reached) ex.solved.push_back({target, r.q, r.position});
    if (ex.solved.size() > static_cast<std::size_t>(config_.memory_capacity)) ex.solved.pop_front();  // bounded
    results[i] = std::move(r);
  }
  return results;
}

void Solver::check_not_inside_sequence(const std::string& call) const {
  if (sequence_ && sequence_->runner.load() == std::this_thread::get_id()) {
    throw std::runtime_error("the Solver of robot '" + robot_.name() + "' is busy: its solve_sequence is running, " +
                             "and this call (" + call + ") came from inside it");
  }
}

Experience Solver::experience() const {
  if (!sequence_) return fresh_experience();
  check_not_inside_sequence("reads its experience");
  std::lock_guard<std::mutex> lock(sequence_->mutex);
  return sequence_->experience;
}

void Solver::forget() {
  if (sequence_) {
    check_not_inside_sequence("forgets its experience");
    std::lock_guard<std::mutex> lock(sequence_->mutex);
    sequence_->experience = fresh_experience();
    sequence_->ws.learner.reset();
  }
}

Experience Solver::fresh_experience() const {
  Experience e;
  e.memory = ObservationMemory(std::max(robot_.reach() / 16.0, 1e-6), static_cast<std::size_t>(config_.memory_capacity));
  if (config_.surrogate) e.surrogate = SurrogateModel::make(robot_);
  return e;
}

}  // namespace marl_ik
