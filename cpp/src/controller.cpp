#include "marl_ik/controller.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace marl_ik {

namespace {

/// A gain below this fraction of the error is no progress (it counts towards patience).
constexpr double kProgress = 1e-3;
/// A failed step shrinks the trust radius to this fraction of its length.
constexpr double kShrink = 0.25;
/// The smallest trust radius (of |dq / unit|_2).
constexpr double kMinRadius = 1e-6;
/// Re-probing must have gained this fraction since the last re-probe to be tried again.
constexpr double kRefreshGain = 1e-2;

}  // namespace

ArmSession::ArmSession(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best, Task task,
                       long long budget, std::function<bool()> must_stop)
    : robot_(robot), fk_(fk), arm_(arm), best_(best), task_(std::move(task)), budget_(budget),
      must_stop_(std::move(must_stop)), fk_start_(fk.evaluations()) {}

ArmSession::ArmSession(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best,
                       const Eigen::Vector3d& target, double radius, long long budget,
                       std::function<bool()> must_stop)
    : ArmSession(robot, fk, arm, best, Task(robot, target, radius), budget, std::move(must_stop)) {}

TipObservation ArmSession::observe(const Eigen::VectorXd& q) {
  const TipObservation o = task_.observe(fk_, q);
  arm_.move(q, o.p, o.R);
  if (task_.oriented()) {
    best_.offer(q, o.p, o.R, task_.distance(o), task_.angle(o), task_.score(o));
  } else {
    best_.offer(q, o.p, task_.distance(o));
  }
  if (on_observation) on_observation(q, o.p);
  return o;
}

bool ArmSession::done() {
  if (reached()) return true;
  if (budget_ > 0 && evaluations() >= budget_) return true;
  if (!stopped_ && must_stop_ && must_stop_()) stopped_ = true;
  return stopped_;
}

namespace detail {

Eigen::VectorXd trust_region_step(const Robot& robot, const Eigen::VectorXd& q, const Eigen::MatrixXd& jac,
                                  const Eigen::VectorXd& e, const Eigen::VectorXd& unit, double radius) {
  const std::vector<int>& joints = robot.active_joints();
  const auto n = static_cast<Eigen::Index>(joints.size());
  Eigen::VectorXd free = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);  // the step in units
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::MatrixXd js = jac * unit.cwiseProduct(free).asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(js * js.transpose());
    const Eigen::VectorXd s2 = eig.eigenvalues().cwiseMax(0.0);
    const Eigen::VectorXd c = eig.eigenvectors().transpose() * e;
    const double top = s2.maxCoeff();
    if (!(top > 0.0) || !std::isfinite(top)) return Eigen::VectorXd::Zero(n);
    // |y(lambda)|^2 = sum s2_i c_i^2 / (s2_i + lambda)^2 falls with lambda.
    auto norm2 = [&](double lambda) { return (s2.array() * c.array().square() / (s2.array() + lambda).square()).sum(); };
    double lambda = 1e-12 * top;
    if (norm2(lambda) > radius * radius) {
      double lo = lambda, hi = std::sqrt((s2.array() * c.array().square()).sum()) / radius + lambda;
      while (hi / lo > 1.001) {
        const double mid = std::sqrt(lo * hi);
        (norm2(mid) > radius * radius ? lo : hi) = mid;
      }
      lambda = hi;
    }
    y = js.transpose() * (eig.eigenvectors() * (c.array() / (s2.array() + lambda)).matrix());
    bool blocked = false;
    for (Eigen::Index k = 0; k < n; ++k) {
      const int j = joints[static_cast<std::size_t>(k)];
      if (free[k] == 0.0) continue;
      if ((y[k] > 0.0 && q[j] >= robot.upper()[j]) || (y[k] < 0.0 && q[j] <= robot.lower()[j])) {
        free[k] = 0.0;
        blocked = true;
      }
    }
    if (!blocked) break;
    if (free.sum() == 0.0) return Eigen::VectorXd::Zero(n);
  }
  Eigen::VectorXd dq = y.cwiseProduct(unit).cwiseProduct(free);
  if (!dq.allFinite()) dq.setZero();
  return dq;
}

}  // namespace detail

Controller::Controller(const Robot& robot, ControllerSettings settings)
    : settings_(settings), unit_(robot.n_active()) {
  const std::vector<int>& joints = robot.active_joints();
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const int j = joints[k];
    unit_[static_cast<Eigen::Index>(k)] = std::min(1.0, robot.upper()[j] - robot.lower()[j]);
  }
}

Eigen::MatrixXd Controller::probe(ArmSession& s) {
  const Robot& robot = s.robot();
  const std::vector<int>& joints = robot.active_joints();
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(s.dims(), robot.n_active());
  for (std::size_t k = 0; k < joints.size() && !s.done(); ++k) {
    const int j = joints[k];
    const double h = settings_.probe * unit_[static_cast<Eigen::Index>(k)];
    const Eigen::VectorXd from_q = s.arm().q;
    const TipObservation from = s.tip();
    Eigen::VectorXd q = from_q;
    const double mid = 0.5 * (robot.lower()[j] + robot.upper()[j]);
    q[j] = std::clamp(q[j] + (q[j] <= mid ? h : -h), robot.lower()[j], robot.upper()[j]);
    const double moved = q[j] - from_q[j];
    if (moved == 0.0) continue;  // a joint with no range cannot move the tip
    const TipObservation to = s.observe(q);
    jac.col(static_cast<Eigen::Index>(k)) = s.task().motion(from, to) / moved;
  }
  return jac;
}

bool Controller::descend(ArmSession& s, Eigen::MatrixXd& jac) {
  const Robot& robot = s.robot();
  const std::vector<int>& joints = robot.active_joints();
  const auto n = static_cast<Eigen::Index>(joints.size());
  // The descent's own best: its start may be a remembered tip, not yet observed here.
  const Task& task = s.task();
  Eigen::VectorXd best_q = s.arm().q;
  TipObservation best_o = s.tip();
  double best_d = task.score(best_o);
  double radius = settings_.trust_radius;
  double refreshed_at = std::numeric_limits<double>::infinity();
  int stall = 0;
  Eigen::VectorXd q_next(robot.n_joints()), dq(n);
  while (!s.done()) {
    if (stall >= settings_.patience) {
      if (!settings_.refresh || !(best_d < refreshed_at * (1.0 - kRefreshGain))) return false;
      refreshed_at = best_d;
      s.move(best_q, best_o);
      jac = probe(s);
      if (s.done()) return true;
      const double d = task.score(s.tip());
      if (d < best_d) {
        best_q = s.arm().q;
        best_o = s.tip();
        best_d = d;
      } else {
        s.move(best_q, best_o);
      }
      s.annotate(jac);
      stall = 0;
      radius = settings_.trust_radius;
      continue;
    }
    const Eigen::VectorXd e = s.error(best_o);
    const Eigen::VectorXd step = detail::trust_region_step(robot, best_q, jac, e, unit_, radius);
    q_next = best_q;
    for (Eigen::Index k = 0; k < n; ++k) {
      const int j = joints[static_cast<std::size_t>(k)];
      q_next[j] = std::clamp(best_q[j] + step[k], robot.lower()[j], robot.upper()[j]);
      dq[k] = q_next[j] - best_q[j];
    }
    const double moved = dq.squaredNorm();
    if (!(moved > 0.0)) return false;  // no joint can move that way
    const double length = dq.cwiseQuotient(unit_).norm();
    const double predicted = (e - jac * dq).norm();
    const TipObservation o = s.observe(q_next);
    jac += (task.motion(best_o, o) - jac * dq) * dq.transpose() / moved;  // Broyden
    s.annotate(jac);
    const double d = task.score(o);
    if (d < best_d) {
      stall = d < best_d * (1.0 - kProgress) ? 0 : stall + 1;
      const double rho = (best_d - d) / std::max(best_d - predicted, 1e-300);
      if (rho < 0.25) radius = std::max(0.5 * radius, kMinRadius);
      best_q = q_next;
      best_o = o;
      best_d = d;
    } else {
      ++stall;
      radius = std::max(kShrink * length, kMinRadius);
      s.move(best_q, best_o);  // back to the best pose: a motion whose tip is known
    }
  }
  return true;
}

ControllerEnd Controller::run(ArmSession& s, const ControllerStart& start, std::vector<ControllerStart> restarts,
                              Rng& rng) {
  const Robot& robot = s.robot();
  auto end = [&]() {
    if (s.reached()) return ControllerEnd::Reached;
    if (s.stopped()) return ControllerEnd::Stopped;
    return ControllerEnd::Budget;
  };
  s.move(start.q, start.p, start.R);
  Eigen::MatrixXd jac = start.jacobian;
  std::size_t next_restart = 0;
  while (!s.done()) {
    if (jac.cols() != robot.n_active() || jac.rows() != s.dims()) {
      jac = probe(s);
      if (s.done()) break;
      s.annotate(jac);
    }
    if (descend(s, jac)) break;
    jacobian_ = jac;
    if (!settings_.restarts) return ControllerEnd::Stalled;
    if (next_restart < restarts.size()) {
      const ControllerStart& r = restarts[next_restart++];
      jac = r.jacobian;
      if (jac.cols() == 0) {
        s.observe(r.q);  // probed from here: its tip observed first
      } else {
        s.move(r.q, r.p, r.R);  // a remembered pose with its estimate: the first step is taken from memory
      }
      continue;
    }
    // A uniform in-limit pose (locked joints at rest), observed, then probed.
    Eigen::VectorXd q = robot.rest();
    for (const int j : robot.active_joints()) q[j] = robot.lower()[j] + rng.uniform() * (robot.upper()[j] - robot.lower()[j]);
    s.observe(q);
    jac.resize(0, 0);
  }
  jacobian_ = jac;
  return end();
}

}  // namespace marl_ik
