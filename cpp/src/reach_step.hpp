#pragma once
// Internal: the reach step, written once for the solver's learning stages
// (learning_stage.cpp) and for ReachTask (reach_task.cpp), so that the same
// increments from the same pose give the same tips and rewards bit for bit.

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "marl_ik/reward.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik::detail {

/// What one reach step observes.
struct ReachStepOutcome {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  ///< [m] the tip after the step
  double distance = 0.0;                          ///< |tip - target| [m]
  double reward = 0.0;                            ///< reward(distance)
  bool reached = false;                           ///< reward.reached(distance): the goal, which is terminal
};

/// One step: q[j] = clamp(q[j] + increment(i), lower[j], upper[j]) for the i-th unlocked
/// joint j (the other joints keep their values), then one FK of q, the distance to
/// `target` [m] and its reward. increment(i) [rad or m] for i in [0, n_active). q is
/// changed before the FK: a caller that must stay as it was when the FK throws steps a copy.
template <typename Increment>
ReachStepOutcome reach_step(const Robot& robot, ForwardKinematics& fk, const Reward& reward,
                            const Eigen::Vector3d& target, Eigen::VectorXd& q, Increment&& increment) {
  const std::vector<int>& joints = robot.active_joints();
  const Eigen::VectorXd& lower = robot.lower();
  const Eigen::VectorXd& upper = robot.upper();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const int j = joints[i];
    q[j] = std::clamp(q[j] + increment(i), lower[j], upper[j]);
  }
  ReachStepOutcome out;
  out.tip = fk.position(q);
  out.distance = (out.tip - target).norm();
  out.reward = reward(out.distance);
  out.reached = reward.reached(out.distance);
  return out;
}

}  // namespace marl_ik::detail
