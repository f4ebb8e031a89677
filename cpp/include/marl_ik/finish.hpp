#pragma once
/// \file finish.hpp
/// The model-free finish of a precise solve: a local controller that only
/// observes tip positions. It estimates how the tip moves per joint (a
/// Jacobian estimate, 3 x n_active) from small probe motions and from every
/// motion it makes (Broyden's rank-one updates), and steps towards the target
/// by damped least squares. No model and no analytic Jacobian are used; it is
/// the model-less control of Yip & Camarillo (2014) applied to reaching.

#include <Eigen/Core>

#include <functional>

#include "marl_ik/motion.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik {

/// Settings of one finish (from SolverConfig's finish_* fields, in actuator units).
struct FinishSettings {
  double probe = 1e-3;     ///< probe motion per joint for a first Jacobian estimate [rad or m]
  double max_step = 0.1;   ///< largest motion of one joint in one step [rad or m]
  int budget = 60;         ///< most FK evaluations of one run's steps (the n_active probes come on top)
  int patience = 6;        ///< steps in a row without a new best pose before it stalls
};

/// How a finish ended.
enum class FinishEnd {
  Reached,      ///< the tip is within the radius
  Stalled,      ///< `patience` steps without progress, or no joint could move
  Budget,       ///< the evaluation budget was spent
  Interrupted,  ///< the caller's stop check returned true
};

/// A model-less local controller. Keeps its Jacobian estimate between runs, so
/// that the next target near the last one needs no new probes (solve_sequence).
class ModelFreeFinish {
 public:
  /// For a robot's active joints (n_active columns).
  explicit ModelFreeFinish(const Robot& robot);

  /// Forgets the Jacobian estimate: the next run probes first.
  void reset() { valid_ = false; }
  /// True if a Jacobian estimate is held.
  bool has_estimate() const { return valid_; }
  /// The estimate: d tip / d q of the active joints [m per rad or m per m], 3 x n_active.
  const Eigen::Matrix3Xd& jacobian() const { return jacobian_; }
  /// Replaces the estimate (e.g. from a memory of solved targets).
  void set_jacobian(const Eigen::Matrix3Xd& jacobian);

  /// Runs from the arm's pose until the tip is within `radius` [m] of `target`, it
  /// stalls, the budget is spent or `must_stop()` is true. Every evaluation goes
  /// through `fk` (counted there) and every motion through `arm` (its travel);
  /// `best` keeps the closest pose. Steps that end farther than the best pose send
  /// the arm back to it (a motion, no evaluation), and the damping grows.
  FinishEnd run(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best,
                const Eigen::Vector3d& target, double radius, const FinishSettings& settings,
                const std::function<bool()>& must_stop);

 private:
  /// Staircase probes: joint k moves by the probe after joints 0..k-1 did, so
  /// no motion is undone; column k is the tip's change over that motion.
  int probe(const Robot& robot, ForwardKinematics& fk, ArmState& arm, BestPose& best,
            const Eigen::Vector3d& target, const FinishSettings& settings);

  Eigen::Matrix3Xd jacobian_;
  bool valid_ = false;
};

}  // namespace marl_ik
