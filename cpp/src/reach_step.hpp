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
#include "marl_ik/task.hpp"

namespace marl_ik::detail {

/// What one reach step observes.
struct ReachStepOutcome {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  ///< [m] the tip after the step
  double distance = 0.0;                          ///< |tip - target| [m]
  double reward = 0.0;                            ///< reward(distance)
  bool reached = false;                           ///< reward.reached(distance): the goal, which is terminal
};

/// q[j] = clamp(q[j] + increment(i), lower[j], upper[j]) for the i-th unlocked joint j; the
/// other joints keep their values. increment(i) [rad or m] for i in [0, n_active).
template <typename Increment>
void step_joints(const Robot& robot, Eigen::VectorXd& q, Increment&& increment) {
  const std::vector<int>& joints = robot.active_joints();
  const Eigen::VectorXd& lower = robot.lower();
  const Eigen::VectorXd& upper = robot.upper();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const int j = joints[i];
    q[j] = std::clamp(q[j] + increment(i), lower[j], upper[j]);
  }
}

/// One step: q[j] = clamp(q[j] + increment(i), lower[j], upper[j]) for the i-th unlocked
/// joint j (the other joints keep their values), then one FK of q, the distance to
/// `target` [m] and its reward. increment(i) [rad or m] for i in [0, n_active). q is
/// changed before the FK: a caller that must stay as it was when the FK throws steps a copy.
template <typename Increment>
ReachStepOutcome reach_step(const Robot& robot, ForwardKinematics& fk, const Reward& reward,
                            const Eigen::Vector3d& target, Eigen::VectorXd& q, Increment&& increment) {
  step_joints(robot, q, increment);
  ReachStepOutcome out;
  out.tip = fk.position(q);
  out.distance = (out.tip - target).norm();
  out.reward = reward(out.distance);
  out.reached = reward.reached(out.distance);
  return out;
}

/// What one reach step of a task observes.
struct TaskStepOutcome {
  TipObservation tip;    ///< the tip after the step (its rotation for oriented tasks)
  double distance = 0.0; ///< |tip - target| [m]
  double angle = 0.0;    ///< orientation error [rad] (0 for position tasks)
  double score = 0.0;    ///< Task::score: what the best pose compares
  double reward = 0.0;   ///< reward(distance) for position tasks; for oriented ones reward(score), 0 only in the goal
  bool reached = false;  ///< the goal, which is terminal: reward.reached(distance), and with `orientation` the angle too
};

/// The reach step for a task: the same increments and one observation (the frame for
/// oriented tasks). With `orientation` false an oriented task's reward and goal are its
/// position's (an approach that leaves the orientation to the controller). For position
/// tasks it is reach_step above, bit for bit.
template <typename Increment>
TaskStepOutcome task_step(const Robot& robot, ForwardKinematics& fk, const Reward& reward, const Task& task,
                          bool orientation, Eigen::VectorXd& q, Increment&& increment) {
  step_joints(robot, q, increment);
  TaskStepOutcome out;
  out.tip = task.observe(fk, q);
  out.distance = task.distance(out.tip);
  if (!task.oriented() || !orientation) {
    out.score = task.oriented() ? task.score(out.tip) : out.distance;
    out.angle = task.angle(out.tip);
    out.reward = reward(out.distance);
    out.reached = reward.reached(out.distance);
    return out;
  }
  out.angle = task.angle(out.tip);
  out.score = task.score(out.tip);
  out.reached = reward.reached(out.distance) && task.reached(0.0, out.angle);
  out.reward = out.reached ? 0.0 : std::min(-1.0, reward(out.score));
  return out;
}

}  // namespace marl_ik::detail
