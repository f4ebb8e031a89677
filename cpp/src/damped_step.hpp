#pragma once
// The damped least-squares step of the model-based solvers (model_ik.cpp), with the
// model's Jacobian, and what an arm that moves does after it.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

#include "marl_ik/motion.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik::detail {

/// The pose after one damped least-squares step dq = J^T (J J^T + lambda^2 I)^-1 e from q
/// [rad or m], size n_joints, with lambda^2 = mu * the mean eigenvalue of J J^T; jac: the
/// tip's motion per active joint, 3 x n_active. Over the joints that can move that way: a
/// joint pushed against its limit leaves the step and the others take it up. Capped at
/// max_step per joint, clamped to the limits. Equal to q if no joint can move (or the step
/// is not finite).
inline Eigen::VectorXd damped_step(const Robot& robot, const Eigen::VectorXd& q, const Eigen::Matrix3Xd& jac,
                                   const Eigen::Vector3d& e, double mu, double max_step) {
  const std::vector<int>& joints = robot.active_joints();
  const auto n = static_cast<Eigen::Index>(joints.size());
  Eigen::VectorXd free = Eigen::VectorXd::Ones(n), dq(n);
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::Matrix3Xd jf = jac * free.asDiagonal();
    const Eigen::Matrix3d jjt = jf * jf.transpose();
    const double lambda2 = mu * std::max(jjt.trace() / 3.0, 1e-12);
    dq = jf.transpose() * (jjt + lambda2 * Eigen::Matrix3d::Identity()).ldlt().solve(e);
    bool blocked = false;
    for (Eigen::Index k = 0; k < n; ++k) {
      const int j = joints[static_cast<std::size_t>(k)];
      if ((dq[k] > 0.0 && q[j] >= robot.upper()[j]) || (dq[k] < 0.0 && q[j] <= robot.lower()[j])) {
        free[k] = 0.0;
        blocked = true;
      }
    }
    if (!blocked) break;
  }
  dq = dq.cwiseProduct(free);
  const double largest = dq.cwiseAbs().maxCoeff();
  if (!std::isfinite(largest)) return q;
  if (largest > max_step) dq *= max_step / largest;
  Eigen::VectorXd out = q;
  for (Eigen::Index k = 0; k < n; ++k) {
    const int j = joints[static_cast<std::size_t>(k)];
    out[j] = std::clamp(q[j] + dq[k], robot.lower()[j], robot.upper()[j]);
  }
  return out;
}

/// After a step has moved `arm` to a new pose: if it is the closest to `target` yet, it
/// becomes `best` and the damping `mu` falls (x 0.3, down to mu_min); else the arm goes
/// back to the best pose (a motion whose tip is known) and `mu` rises (x 10, up to
/// mu_max). Returns true if the step made progress.
inline bool keep_or_go_back(ArmState& arm, BestPose& best, const Eigen::Vector3d& target, double& mu,
                            double mu_min, double mu_max) {
  if (best.offer(arm.q, arm.p, (arm.p - target).norm())) {
    mu = std::max(mu * 0.3, mu_min);
    return true;
  }
  arm.move(best.q, best.p);
  mu = std::min(mu * 10.0, mu_max);
  return false;
}

}  // namespace marl_ik::detail
