#include "marl_ik/finish.hpp"

#include <algorithm>
#include <cmath>

#include "damped_step.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

/// Relative damping of the least-squares step: lambda^2 = mu * mean eigenvalue of J J^T.
constexpr double kMuStart = 1e-4;
constexpr double kMuMin = 1e-9;
constexpr double kMuMax = 1e2;

}  // namespace

ModelFreeFinish::ModelFreeFinish(const Robot& robot)
    : jacobian_(Eigen::Matrix3Xd::Zero(3, robot.n_active())) {}

void ModelFreeFinish::set_jacobian(const Eigen::Matrix3Xd& jacobian) {
  detail::require_size("jacobian columns", jacobian.cols(), jacobian_.cols());
  detail::require_finite("jacobian", jacobian.reshaped());
  jacobian_ = jacobian;
  valid_ = true;
}

int ModelFreeFinish::probe(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best,
                           const Eigen::Vector3d& target, const FinishSettings& s) {
  const std::vector<int>& joints = robot.active_joints();
  int evaluations = 0;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    // Towards the middle of the range, so that a joint at a limit can still move.
    const double mid = 0.5 * (robot.lower()[j] + robot.upper()[j]);
    Eigen::VectorXd q = arm.q;
    q[j] = std::clamp(q[j] + (q[j] <= mid ? s.probe : -s.probe), robot.lower()[j], robot.upper()[j]);
    const double h = q[j] - arm.q[j];
    if (h == 0.0) {  // a joint with no range: it cannot move the tip
      jacobian_.col(static_cast<Eigen::Index>(k)).setZero();
      continue;
    }
    const Eigen::Vector3d p = fk.position(q);
    ++evaluations;
    jacobian_.col(static_cast<Eigen::Index>(k)) = (p - arm.p) / h;
    arm.move(q, p);
    best.offer(q, p, (p - target).norm());
  }
  valid_ = true;
  return evaluations;
}

FinishEnd ModelFreeFinish::run(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best,
                               const Eigen::Vector3d& target, double radius, const FinishSettings& s,
                               const std::function<bool()>& must_stop) {
  const std::vector<int>& joints = robot.active_joints();
  const auto n = static_cast<Eigen::Index>(joints.size());
  if (!valid_) probe(robot, fk, arm, best, target, s);
  int evaluations = 0;  // of the steps; the probes are not counted against the budget
  // Steps start from the best pose: the probes may have moved the arm a little away.
  if (best.distance < (arm.p - target).norm()) arm.move(best.q, best.p);

  double mu = kMuStart;
  int without_progress = 0;
  Eigen::VectorXd dq(n), q_next = arm.q;
  while (true) {
    const Eigen::Vector3d error = target - arm.p;
    if (error.norm() <= radius) return FinishEnd::Reached;
    if (evaluations >= s.budget) return FinishEnd::Budget;
    if (without_progress >= s.patience) return FinishEnd::Stalled;
    if (must_stop()) return FinishEnd::Interrupted;

    // Damped least squares over the joints that can move that way (damped_step.hpp); dq is
    // the motion it makes, clamped to the limits.
    q_next = detail::damped_step(robot, arm.q, jacobian_, error, mu, s.max_step);
    for (Eigen::Index k = 0; k < n; ++k) {
      const int j = joints[static_cast<std::size_t>(k)];
      dq[k] = q_next[j] - arm.q[j];
    }
    const double moved = dq.squaredNorm();
    if (!(moved > 0.0)) return FinishEnd::Stalled;  // every joint is pushed against a limit

    const Eigen::Vector3d p_next = fk.position(q_next);
    ++evaluations;
    // Broyden's update: the estimate now predicts the motion just observed.
    jacobian_ += (p_next - arm.p - jacobian_ * dq) * dq.transpose() / moved;
    arm.move(q_next, p_next);
    without_progress = detail::keep_or_go_back(arm, best, target, mu, kMuMin, kMuMax) ? 0 : without_progress + 1;
  }
}

}  // namespace marl_ik
