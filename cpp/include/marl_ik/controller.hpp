#pragma once
/// \file controller.hpp
/// The model-free controller of precise solves. It only observes the tip: it estimates
/// how the tip moves per joint (a Jacobian estimate, dims x n_active) from staircase
/// probes and from every motion it makes (Broyden's rank-one update), and steps towards
/// the target by a Levenberg-Marquardt trust-region step. When it stalls it probes the
/// Jacobian afresh where it is; when that does not help either, it restarts from
/// another pose (one the caller proposes, else a uniformly drawn in-limit pose).
/// docs/algorithm.md, "Precision", has the rules and the measurements behind them.

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <vector>

#include "marl_ik/agent.hpp"
#include "marl_ik/motion.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/sensing.hpp"
#include "marl_ik/task.hpp"

namespace marl_ik {

/// Settings of the controller (SolverConfig's controller fields, in actuator units).
struct ControllerSettings {
  double probe = 1e-3;        ///< probe motion of a joint, as a fraction of its unit (below)
  double trust_radius = 0.25;  ///< largest |dq / unit|_2 of one step; a failed step shrinks it
  int patience = 3;            ///< steps in a row without a 0.1 % gain before it re-probes, then restarts
  bool refresh = true;        ///< re-probe the Jacobian where it stalls before restarting
  bool restarts = true;       ///< restart from another pose when re-probing did not help
  /// [m] SolverConfig::sensor_noise: above 0 probes move the tip well above the noise and
  /// secants are pooled by recursive least squares (with forgetting) instead of Broyden's
  /// rank-one update; a step whose observation surprises the estimate is observed again.
  double sensor_noise = 0.0;
  double reach = 1.0;  ///< [m] Robot::reach(), to size probes above the noise
};

/// A start the controller may use: a pose, its tip as last observed, and a Jacobian
/// estimate there (0 columns: none; it probes first).
struct ControllerStart {
  Eigen::VectorXd q;                                ///< [rad or m], size n_joints
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< [m] the tip at q, as observed
  Eigen::MatrixXd jacobian;                         ///< Task::rows() x n_active, or 0 columns
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< the tip's rotation at q (oriented targets)
};

/// The arm as a solve drives it: every observation is counted and offered to the best
/// pose, every motion adds to the travel, the budget and the stop check are shared.
class ArmSession {
 public:
  /// `fk` evaluates (and counts), `arm` is where the arm is; `best` keeps the best pose
  /// for `task`; `budget`: most evaluations of `fk` from now on (0: no limit);
  /// `must_stop` is asked before every evaluation (time budget, stop flag).
  ArmSession(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best, Task task, long long budget,
             std::function<bool()> must_stop);
  /// The same for a position target [m] within `radius` [m].
  ArmSession(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best,
             const Eigen::Vector3d& target, double radius, long long budget, std::function<bool()> must_stop);

  /// Moves the arm to q [rad or m], size n_joints, and observes its tip. Under sensor noise
  /// (set_sensing) an observation within radius + Sensing::trigger is confirmed(): the
  /// observation returned is then the mean of the repeats.
  TipObservation observe(const Eigen::VectorXd& q);
  /// Observes q, then (under sensor noise) observes it again until the estimate confirms
  /// or refutes that q is within the radius, or max_confirmations, the budget or the stop
  /// check ends it; the best pose gets the estimate (the mean, the bias-corrected distance,
  /// the observations; `confirmed` if confirmed). Returns the mean observation.
  TipObservation confirm(const Eigen::VectorXd& q);
  /// Measurement model of the session (default: exact measurements).
  void set_sensing(const Sensing& sensing) { sensing_ = sensing; }
  const Sensing& sensing() const { return sensing_; }
  /// Observations behind the last observe() or confirm() (1 without a confirmation).
  int last_observations() const { return last_n_; }
  /// Moves the arm to q whose tip is known (no evaluation).
  void move(const Eigen::VectorXd& q, const TipObservation& o) { arm_.move(q, o.p, o.R); }
  void move(const Eigen::VectorXd& q, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) { arm_.move(q, p, R); }
  /// True once the best pose reaches the target, the budget is spent or must_stop().
  bool done();
  /// True if the best pose is within the radius (and the orientation tolerance); under
  /// sensor noise, if repeated observations confirmed it.
  bool reached() const { return sensing_.noisy() ? best_.confirmed : task_.reached(best_.distance, best_.angle); }
  /// True if the caller's check ended the session.
  bool stopped() const { return stopped_; }

  const Robot& robot() const { return robot_; }
  const ArmState& arm() const { return arm_; }
  const BestPose& best() const { return best_; }
  /// The arm's tip as last observed or moved to.
  TipObservation tip() const { return {arm_.p, arm_.R}; }
  const Task& task() const { return task_; }
  const Eigen::Vector3d& target() const { return task_.target().position; }
  /// Rows of the task: 2 (x, y) for planar arms, 3 for positions, 6 for oriented targets.
  int dims() const { return task_.rows(); }
  /// Evaluations of `fk` since the session began (its own, and any other user's, such as
  /// the learners' approach): the budget counts them all.
  long long evaluations() const { return fk_.evaluations() - fk_start_; }
  /// Called after every observation with the pose [rad or m] and its tip [m] (the memory
  /// of solve_sequence listens here).
  std::function<void(const Eigen::VectorXd&, const Eigen::Vector3d&)> on_observation;
  /// Called when the controller has a Jacobian estimate (dims x n_active) for the pose of
  /// the last observation.
  std::function<void(const Eigen::MatrixXd&)> on_jacobian;
  /// Passes `jac` to on_jacobian, if set.
  void annotate(const Eigen::MatrixXd& jac) const {
    if (on_jacobian) on_jacobian(jac);
  }

  /// The task's error target - observation, size dims().
  Eigen::VectorXd error(const TipObservation& o) const { return task_.error(o); }

 private:
  /// The confirmation of q after its first observation `first` (confirm()).
  TipObservation confirmed_from(const Eigen::VectorXd& q, const TipObservation& first);

  const Robot& robot_;
  ForwardKinematics& fk_;
  ArmState& arm_;
  BestPose& best_;
  Task task_;
  long long budget_;
  std::function<bool()> must_stop_;
  long long fk_start_;
  bool stopped_ = false;
  Sensing sensing_;
  int last_n_ = 1;
  bool hopeless_ = false;  // sensor noise: the radius is below what max_confirmations can confirm, and a try failed
};

/// How a controller run ended.
enum class ControllerEnd {
  Reached,  ///< the best pose is within the radius
  Budget,   ///< the session's evaluations are spent
  Stopped,  ///< the session's stop check (time budget, stop flag) ended it
  Stalled,  ///< no restart left (restarts off) and no progress where it is
};

/// The model-free trust-region controller. Holds its Jacobian estimate between runs.
class Controller {
 public:
  /// For a robot's active joints; the unit of joint j is min(1, upper - lower) [rad or m].
  Controller(const Robot& robot, ControllerSettings settings);

  /// Runs from `start` until the session is done. The arm moves to start.q, whose tip
  /// start.p was observed, now or in an earlier solve (a remembered pose: its first step
  /// is then taken from memory, and only observations count towards the best pose).
  /// Stalls restart from the poses in `restarts` (in order; one with a Jacobian estimate
  /// is taken from memory, one without is observed and probed), then from uniform
  /// in-limit poses drawn from `rng`.
  ControllerEnd run(ArmSession& session, const ControllerStart& start, std::vector<ControllerStart> restarts,
                    Rng& rng);

  /// The Jacobian estimate at the end of the last run (dims x n_active; 0 columns: none).
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }
  /// Per-joint unit [rad or m] of the active joints, size n_active.
  const Eigen::VectorXd& unit() const { return unit_; }

  /// Staircase probes from the arm's pose: joint k moves by probe x unit towards the
  /// middle of its range after joints 0..k-1 did, so no motion is undone; column k is
  /// the tip's change over that motion per unit of joint motion. n_active evaluations.
  Eigen::MatrixXd probe(ArmSession& session);

 private:
  /// One descent from the arm's pose with Jacobian `jac`: returns true if it should end
  /// the run (reached, budget, stop), false if it stalled.
  bool descend(ArmSession& session, Eigen::MatrixXd& jac);
  /// The secant (dq, dy) into jac: Broyden's rank-one update when measurements are exact,
  /// else recursive least squares with forgetting (P_ its inverse information).
  void update(Eigen::MatrixXd& jac, const Eigen::VectorXd& dq, const Eigen::VectorXd& dy);
  /// P_ for a Jacobian estimate whose columns came from probes of h [rad or m] each.
  void reset_information(const Eigen::VectorXd& h);
  /// The probe motion of active joint k [rad or m]: probe x unit, and under sensor noise
  /// at least enough to move a tip at the arm's reach by kProbeSigmas x sigma.
  double probe_step(Eigen::Index k) const;

  ControllerSettings settings_;
  Eigen::VectorXd unit_;
  Eigen::MatrixXd jacobian_;
  Eigen::MatrixXd P_;  // sensor noise: the RLS inverse information of the Jacobian rows (n_active x n_active)
};

namespace detail {
/// The Levenberg-Marquardt trust-region step: dq minimises |e - J dq|_2 subject to
/// |dq / unit|_2 <= radius, over the joints of q [rad or m] (size n_joints) that can move
/// that way (a joint pushed against a limit leaves the step); J: dims x n_active, e: dims.
/// Returns dq of the active joints, size n_active (zeros if none can move).
Eigen::VectorXd trust_region_step(const Robot& robot, const Eigen::VectorXd& q, const Eigen::MatrixXd& jac,
                                  const Eigen::VectorXd& e, const Eigen::VectorXd& unit, double radius);
}  // namespace detail

}  // namespace marl_ik
