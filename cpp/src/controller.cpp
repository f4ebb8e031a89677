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
/// Sensor noise: probes move a tip at the arm's reach by this many sigma at least ...
constexpr double kProbeSigmas = 40.0;
/// ... and a probe that moves the tip by less than kWeakProbe sigma is made again, further ...
constexpr double kWeakProbe = 10.0;
/// ... but never by more than this fraction of the joint's unit.
constexpr double kMaxNoisyProbe = 0.1;
/// Sensor noise: the forgetting factor of the recursive least squares over secants ...
constexpr double kForgetting = 0.9;
/// ... which pool the secants whose motion is below this many sigma (the others: Broyden).
constexpr double kBroydenSigmas = 20.0;
/// Sensor noise: a step's observation off the estimate's prediction by more than this many
/// sigma (and kSurpriseShare of the predicted motion) is observed again (a glitch?).
constexpr double kSurpriseSigmas = 8.0;
constexpr double kSurpriseShare = 1.0;
/// Two observations of one pose further apart than this many sigma: one is a glitch.
constexpr double kDisagreeSigmas = 6.0;

/// Sensor noise: an observation `o` of q whose motion from `from` is far from the
/// `predicted` one is observed again; if the two disagree, a third decides (the
/// componentwise median). Returns the observation to use.
TipObservation recheck(ArmSession& s, const Eigen::VectorXd& q, const TipObservation& o,
                       const Eigen::VectorXd& predicted, const TipObservation& from) {
  const double sigma = s.sensing().sigma;
  const Eigen::VectorXd miss = s.task().motion(from, o) - predicted;
  if (!(miss.norm() > std::max(kSurpriseSigmas * sigma, kSurpriseShare * predicted.norm()))) return o;
  const TipObservation o2 = s.observe(q);
  if (s.last_observations() > 1 || s.done()) return o2;  // a confirmation: its mean
  if ((o2.p - o.p).norm() <= kDisagreeSigmas * sigma) {
    TipObservation mean = o2;
    mean.p = 0.5 * (o.p + o2.p);
    return mean;
  }
  const TipObservation o3 = s.observe(q);
  if (s.last_observations() > 1) return o3;
  TipObservation median = o3;
  for (int i = 0; i < 3; ++i) {
    const double a = o.p[i], b = o2.p[i], c = o3.p[i];
    median.p[i] = std::max(std::min(a, b), std::min(std::max(a, b), c));
  }
  return median;
}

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
  if (sensing_.noisy()) {
    const TipObservation o = task_.observe(fk_, q);
    arm_.move(q, o.p, o.R);
    if (on_observation) on_observation(q, o.p);
    if (task_.distance(o) <= task_.radius() + sensing_.trigger) return confirmed_from(q, o);
    last_n_ = 1;
    if (task_.oriented()) {
      best_.offer(q, o.p, o.R, task_.distance(o), task_.angle(o), task_.score(o));
    } else {
      best_.offer(q, o.p, task_.distance(o));
    }
    return o;
  }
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

TipObservation ArmSession::confirm(const Eigen::VectorXd& q) {
  const TipObservation o = task_.observe(fk_, q);
  arm_.move(q, o.p, o.R);
  if (on_observation) on_observation(q, o.p);
  if (!sensing_.noisy()) {
    last_n_ = 1;
    if (best_.q.size() == q.size() && best_.q == q) {  // the best pose observed again replaces its tip
      best_.p = o.p;
      best_.R = o.R;
      best_.distance = task_.distance(o);
      best_.angle = task_.angle(o);
      best_.score = task_.score(o);
      best_.confirmed = task_.reached(o);
    } else if (task_.oriented()) {
      best_.offer(q, o.p, o.R, task_.distance(o), task_.angle(o), task_.score(o));
    } else {
      best_.offer(q, o.p, task_.distance(o));
    }
    return o;
  }
  return confirmed_from(q, o);
}

TipObservation ArmSession::confirmed_from(const Eigen::VectorXd& q, const TipObservation& first) {
  const Eigen::Vector3d& target = task_.target().position;
  const bool angle_ok = task_.reached(0.0, task_.angle(first));
  // Fresh observations only: the first one chose this pose (it looked within the trigger),
  // so it is biased towards the target and no evidence about the pose.
  std::vector<Eigen::Vector3d> tips;
  PoseEstimate e;
  bool confirmed = false, undecided = false;
  const double radius = task_.radius();
  for (int look = sensing_.next_look(0), i = 0;; look = sensing_.next_look(look), ++i) {
    while (static_cast<int>(tips.size()) < look && !(budget_ > 0 && evaluations() >= budget_)) {
      tips.push_back(task_.observe(fk_, q).p);  // the arm stays: no motion
      if (on_observation) on_observation(q, tips.back());
    }
    e = estimate_pose(sensing_, tips, target);
    if (confirms(sensing_, e, i, radius) && angle_ok) {
      confirmed = true;
      break;
    }
    if (e.n > 0 && e.lower > radius) break;  // refuted: clearly outside
    // Stepping on from the mean is expected to cost fewer observations than confirming
    // here (or no pose can be confirmed at all): the controller steps from the mean.
    if (e.n > 0 && (sensing_.step_on(e.distance, e.n, radius) || !sensing_.can_confirm(radius))) {
      undecided = true;
      break;
    }
    if (static_cast<int>(tips.size()) >= sensing_.max_n || static_cast<int>(tips.size()) < look) {
      undecided = true;  // max_confirmations or the budget spent
      break;
    }
  }
  if (e.n == 0) e = estimate_pose(sensing_, {first.p}, target);
  last_n_ = e.n;
  TipObservation mean{e.mean, first.R};
  arm_.p = e.mean;
  const double angle = task_.angle(mean);
  Eigen::VectorXd err = task_.error(mean);
  const double score = task_.oriented() ? std::sqrt(std::max(0.0, err.squaredNorm() - e.raw * e.raw + e.distance * e.distance))
                                        : e.distance;
  const bool same = best_.q.size() == q.size() && best_.q == q;
  if (confirmed || same || score < best_.score) {
    best_.q = q;
    best_.p = e.mean;
    best_.R = first.R;
    best_.distance = e.distance;
    best_.angle = angle;
    best_.score = score;
    best_.observations = e.n;
    best_.confirmed = confirmed;
  }
  if (undecided && !sensing_.can_confirm(radius)) hopeless_ = true;
  ++sensing_.attempt;
  return mean;
}

bool ArmSession::done() {
  if (reached()) return true;
  if (hopeless_) return true;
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
  const double sigma = settings_.sensor_noise;
  Eigen::VectorXd probed = Eigen::VectorXd::Zero(robot.n_active());
  for (std::size_t k = 0; k < joints.size() && !s.done(); ++k) {
    const int j = joints[k];
    const auto kk = static_cast<Eigen::Index>(k);
    const double h = probe_step(kk);
    const Eigen::VectorXd from_q = s.arm().q;
    const TipObservation from = s.tip();
    Eigen::VectorXd q = from_q;
    const double mid = 0.5 * (robot.lower()[j] + robot.upper()[j]);
    q[j] = std::clamp(q[j] + (q[j] <= mid ? h : -h), robot.lower()[j], robot.upper()[j]);
    double moved = q[j] - from_q[j];
    if (moved == 0.0) continue;  // a joint with no range cannot move the tip
    TipObservation to = s.observe(q);
    Eigen::VectorXd motion = s.task().motion(from, to);
    if (sigma > 0.0 && !s.done() && motion.norm() < kWeakProbe * sigma) {
      // A joint that barely moves the tip: probed again, further, so that noise does not make its column.
      const double cap = kMaxNoisyProbe * unit_[kk];
      const double further = std::min(cap, std::abs(moved) * kProbeSigmas * sigma / std::max(motion.norm(), sigma));
      if (further > std::abs(moved)) {
        q[j] = std::clamp(from_q[j] + (moved > 0.0 ? further : -further), robot.lower()[j], robot.upper()[j]);
        moved = q[j] - from_q[j];
        to = s.observe(q);
        motion = s.task().motion(from, to);
      }
    }
    jac.col(kk) = motion / moved;
    probed[kk] = std::abs(moved);
  }
  if (sigma > 0.0) reset_information(probed);
  return jac;
}

double Controller::probe_step(Eigen::Index k) const {
  const double h = settings_.probe * unit_[k];
  if (!(settings_.sensor_noise > 0.0)) return h;
  const double above = kProbeSigmas * settings_.sensor_noise / std::max(settings_.reach, 1e-9);
  return std::min(std::max(h, above), kMaxNoisyProbe * unit_[k]);
}

void Controller::reset_information(const Eigen::VectorXd& h) {
  // A probed column's error is the difference of two observations over h: variance
  // 2 sigma^2 / h^2 per coordinate, i.e. 1 / h^2 in units of a secant's 2 sigma^2.
  P_ = Eigen::MatrixXd::Zero(h.size(), h.size());
  for (Eigen::Index k = 0; k < h.size(); ++k) {
    const double hk = h[k] > 0.0 ? h[k] : probe_step(k);
    P_(k, k) = 1.0 / (hk * hk);
  }
}

void Controller::update(Eigen::MatrixXd& jac, const Eigen::VectorXd& dq, const Eigen::VectorXd& dy) {
  // Broyden's rank-one update without noise, and under noise for a secant whose motion
  // dwarfs the noise (the arm's own nonlinearity is then the larger error; the pooled
  // estimate would lag it over a long descent).
  if (!(settings_.sensor_noise > 0.0) || dy.norm() > kBroydenSigmas * settings_.sensor_noise) {
    jac += (dy - jac * dq) * dq.transpose() / dq.squaredNorm();
    return;
  }
  if (P_.rows() != dq.size()) reset_information(Eigen::VectorXd::Zero(dq.size()));
  const Eigen::VectorXd pd = P_ * dq;
  const double denom = kForgetting + dq.dot(pd);
  jac += (dy - jac * dq) * (pd / denom).transpose();
  P_ = (P_ - pd * pd.transpose() / denom) / kForgetting;
  P_ = 0.5 * (P_ + P_.transpose());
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
    TipObservation o = s.observe(q_next);
    if (settings_.sensor_noise > 0.0 && s.last_observations() == 1 && !s.done()) o = recheck(s, q_next, o, jac * dq, best_o);
    if (settings_.sensor_noise > 0.0) {
      update(jac, dq, task.motion(best_o, o));
    } else {
      jac += (task.motion(best_o, o) - jac * dq) * dq.transpose() / moved;  // Broyden
    }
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
  P_.resize(0, 0);  // sensor noise: an estimate not probed here starts with the probes' information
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
      P_.resize(0, 0);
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
