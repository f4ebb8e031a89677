// Solver::solve_sequence and the experience it carries from one target to the next (solver.hpp).

#include <atomic>
#include <cstdint>
#include <mutex>

#include "marl_ik/reward.hpp"
#include "solver_internal.hpp"

namespace marl_ik {

std::vector<SolveResult> Solver::solve_sequence(const Eigen::MatrixXd& targets, uint64_t seed,
                                                const std::atomic<bool>* stop) {
  const int n = static_cast<int>(targets.rows());
  std::vector<Eigen::Vector3d> checked(n);
  for (int i = 0; i < n; ++i) {
    checked[i] = check_target(targets.row(i).transpose(), "targets[" + std::to_string(i) + "]");
  }
  if (!sequence_) sequence_ = std::make_unique<Sequence>(*this);
  std::lock_guard<std::mutex> lock(sequence_->mutex);
  Experience& ex = sequence_->experience;
  Workspace& ws = sequence_->ws;
  const Reward goal{config_.target_radius, config_.reward_quantum};
  std::vector<SolveResult> results(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& target = checked[i];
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
    double travel_before = 0.0;
    if (!ex.arm_known) {  // the first target: the arm is at rest; observe its tip
      arm.q = robot_.rest();
      arm.p = ws.fk.position(arm.q);
      ex.rest_tip = arm.p;
      ex.rest_tip_known = true;
      ex.arm_known = true;
    } else {
      arm.q = ex.q;
      arm.p = ex.tip;
    }
    bool keep_estimate = ex.jacobian.cols() == robot_.n_active();
    if (keep_estimate) ws.finish.set_jacobian(ex.jacobian);
    // A solved target nearer than the arm's tip: go to its pose (observing the tip
    // there, for the arm may not return exactly) and take its estimate.
    const SolvedTarget* near = ex.nearest(target);
    if (!goal.reached((arm.p - target).norm()) && near &&
        (near->tip - target).norm() < (arm.p - target).norm()) {
      travel_before = (near->q - arm.q).lpNorm<1>();
      arm.q = near->q;
      arm.p = ws.fk.position(arm.q);
      keep_estimate = near->jacobian.cols() == robot_.n_active();
      if (keep_estimate) ws.finish.set_jacobian(near->jacobian);
    }
    Begin begin;
    begin.arm = &arm;
    begin.rest_tip = ex.rest_tip_known ? &ex.rest_tip : nullptr;
    begin.in_sequence = true;
    begin.keep_learners = config_.keep_learners;
    begin.keep_estimate = keep_estimate;
    SolveResult r = run(target, seed + static_cast<uint64_t>(i), ws, stop, begin);
    r.fk_evaluations = ws.fk.evaluations() - fk_before;
    r.joint_travel += travel_before;
    ex.q = r.q;
    ex.tip = r.position;
    ex.jacobian = ws.finish.has_estimate() ? ws.finish.jacobian() : Eigen::Matrix3Xd();
    if (r.reached) ex.solved.push_back({target, r.q, r.position, ex.jacobian});
    results[i] = std::move(r);
  }
  return results;
}

Experience Solver::experience() const {
  if (!sequence_) return {};
  std::lock_guard<std::mutex> lock(sequence_->mutex);
  return sequence_->experience;
}

void Solver::forget() {
  if (sequence_) {
    std::lock_guard<std::mutex> lock(sequence_->mutex);
    sequence_->experience = Experience{};
    sequence_->ws.learner.reset();
    sequence_->ws.finish.reset();
  }
}

}  // namespace marl_ik
