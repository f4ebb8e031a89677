#pragma once
/// \file reach_task.hpp
/// The solver's task as a reinforcement-learning environment: one episode of
/// reaching a target with one increment per unlocked joint per step, the
/// solver's action set and reward. ReachTask holds one environment; ReachBatch
/// steps N of them in one call. The Python environments (marl_ik_cpp.envs:
/// Gymnasium's ReachEnv and ReachVectorEnv, PettingZoo's MultiJointReachEnv)
/// are thin layers over these; see docs/envs.md.

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "marl_ik/config.hpp"
#include "marl_ik/reward.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/task.hpp"

namespace marl_ik {

/// One action index per unlocked joint (into SolverConfig::actions), size n_active.
using ActionIndices = Eigen::Matrix<int64_t, Eigen::Dynamic, 1>;
/// One row of ActionIndices per task, shape N x n_active.
using ActionMatrix = Eigen::Matrix<int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Row-major N x k matrix of doubles (observations, increments, tips).
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// What one step of a ReachTask returns.
struct ReachStep {
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  ///< tip after the step [m]
  double distance = 0.0;    ///< |tip - target| [m]
  double angle = 0.0;       ///< pose tasks: the angle of the rotation from the tip's orientation to the target's [rad]
  double reward = 0.0;      ///< the solver's reward: Reward{target_radius, reward_quantum}(distance); pose
                            ///< tasks: the reward of the learners on a pose, 0 in the goal, else
                            ///< min(-1, reward(|error|)) with the 6-D error of task.hpp
  bool terminated = false;  ///< Reward::reached(distance): the tip is inside the goal radius (pose tasks:
                            ///< and angle <= orientation_tolerance)
  bool truncated = false;   ///< the step limit is reached (steps() == max_steps()), as Gymnasium's TimeLimit
};

/// One environment: a robot, the config's action set, reward and step limit, and the
/// state of the current episode (q, tip, target, steps). A step applies one increment
/// per unlocked joint, clamped to the joint limits, then one FK, exactly as a step of
/// Solver::solve does, so the same actions from the same pose give the solver's tips
/// and rewards bit for bit. Not thread-safe; movable, not copyable (it owns an FK workspace).
///
/// A pose task (`poses`) reaches for poses instead: the goal is the position within
/// target_radius and the orientation within orientation_tolerance, and the reward is that
/// of the solver's learners on a pose target (reach_step.hpp: task_step), whose 6-D error
/// weighs a radian as orientation_scale metres (task.hpp).
class ReachTask {
 public:
  /// Checks `config` (SolverConfig::validate); keeps its actions, target_radius,
  /// reward_quantum and, as the step limit, steps (pose tasks: orientation_tolerance and
  /// orientation_scale too). The episode starts with reset(). `poses` needs an arm with tip
  /// frames (Robot::has_orientation, not planar): else std::invalid_argument naming the robot.
  ReachTask(Robot robot, const SolverConfig& config, bool poses = false);

  // --- what does not change ---

  /// The robot.
  const Robot& robot() const { return robot_; }
  /// Joint increments [rad or m], the config's actions; an action index picks one.
  const std::vector<double>& actions() const { return actions_; }
  /// Number of action indices per joint.
  int n_actions() const { return static_cast<int>(actions_.size()); }
  /// Largest |increment| [rad or m]: continuous increments are clipped to +- this.
  double max_increment() const { return max_increment_; }
  /// The solver's reward for this config.
  const Reward& reward() const { return reward_; }
  /// Steps per episode before it is truncated (config.steps).
  int max_steps() const { return max_steps_; }
  /// True for a pose task.
  bool poses() const { return poses_; }
  /// Size of observation(): 3 (tip) + 3 (target) + n_joints; pose tasks 3 more (orientation error).
  int observation_size() const { return (poses_ ? 9 : 6) + robot_.n_joints(); }
  /// Half-width [m] of the orientation error in the observation: pi x orientation_scale
  /// (a rotation vector is at most pi long). 0 for position tasks.
  double orientation_bound() const { return poses_ ? kPi * orientation_.scale : 0.0; }
  /// Half-width [m] of the box around Robot::origin() that holds tips and targets in
  /// the observation: 2 x Robot::reach() (every tip lies within reach; the rest is room
  /// for targets out of reach and for an estimated reach).
  double position_bound() const { return 2.0 * robot_.reach(); }
  /// Lower / upper bounds of observation(), size observation_size(): origin -+
  /// position_bound() for tip and target, -+ orientation_bound() for the orientation error
  /// (pose tasks), then the joint limits.
  Eigen::VectorXd observation_low() const;
  Eigen::VectorXd observation_high() const;

  /// The target as a 3-vector [m]: finite, of size 3 (or 2 for a planar arm, whose z
  /// must be 0) and inside the observation box. Errors name `name`, e.g. "targets[4]".
  Eigen::Vector3d check_target(const Eigen::VectorXd& target, const std::string& name = "target") const;

  // --- the episode ---

  /// Starts an episode at the rest pose. Throws std::invalid_argument (check_target; and
  /// for a pose task, which needs reset(const Target&, q)).
  void reset(const Eigen::VectorXd& target);
  /// Starts an episode at q [rad or m], size n_joints, finite, within the limits, each
  /// locked joint at its rest value. One FK. Throws std::invalid_argument naming
  /// `target` or `q` and the index.
  void reset(const Eigen::VectorXd& target, const Eigen::VectorXd& q);
  /// Starts an episode of a pose task at q (as above) for a pose target: its position as
  /// check_target (naming "target position"), its rotation as check_rotation (naming
  /// "target rotation"); a position task takes positions only and a pose task needs a
  /// rotation (no direction). One FK of the frame. Throws std::invalid_argument.
  void reset(const Target& target, const Eigen::VectorXd& q);
  /// One step: q[j] = clamp(q[j] + actions()[a[i]], lower[j], upper[j]) for the i-th
  /// unlocked joint j, then one FK. Throws std::invalid_argument naming `actions` for a
  /// wrong size or an index outside [0, n_actions()), and std::logic_error before the
  /// first reset or once the episode has ended (terminated or truncated).
  ReachStep step(const Eigen::Ref<const ActionIndices>& a);
  /// One step with increments [rad or m], size n_active, each clipped to
  /// +- max_increment(), then clamped to the limits as step() does. Throws
  /// std::invalid_argument naming `increments` (size, non-finite values).
  ReachStep step_increments(const Eigen::Ref<const Eigen::VectorXd>& increments);

  /// Joint values [rad or m], size n_joints.
  const Eigen::VectorXd& q() const { return q_; }
  /// Tip at q() [m].
  const Eigen::Vector3d& tip() const { return tip_; }
  /// Target of the episode [m].
  const Eigen::Vector3d& target() const { return target_; }
  /// |tip() - target()| [m].
  double distance() const { return distance_; }
  /// Pose tasks: the angle [rad] of the rotation from tip_rotation() to target_rotation(); else 0.
  double angle() const { return angle_; }
  /// Pose tasks: the tip's rotation at q() (its axes as columns, base frame); else the identity.
  const Eigen::Matrix3d& tip_rotation() const { return observed_.R; }
  /// Pose tasks: the target's rotation; else the identity.
  const Eigen::Matrix3d& target_rotation() const { return target_rotation_; }
  /// Steps taken in this episode.
  int steps() const { return steps_; }
  /// True once reset() has been called.
  bool started() const { return started_; }
  /// True once the episode has terminated or been truncated (reset() to go on).
  bool done() const { return terminated_ || truncated_; }
  /// [tip (3) [m], target (3) [m], q (n_joints) [rad or m]], size observation_size(); pose tasks
  /// [tip (3), target (3), orientation error (3) [m], q]: orientation_scale x the rotation vector
  /// from the tip's rotation to the target's in the base frame (the error's rows 3..6 in task.hpp).
  Eigen::VectorXd observation() const;
  /// Writes observation() into out[0 .. observation_size()).
  void observation(double* out) const;

  // --- for ReachBatch: the checks and the step apart ---

  /// The checks of step() on action indices a; errors name them `name`, or `name[row]`
  /// for row >= 0 (row i of a batch).
  void check_actions(const Eigen::Ref<const ActionIndices>& a, const char* name, int row = -1) const;
  /// The checks of step_increments(), named as check_actions() names them.
  void check_increments(const Eigen::Ref<const Eigen::VectorXd>& increments, const char* name, int row = -1) const;
  /// Throws std::logic_error unless the episode has started and not ended; the message
  /// starts with `name: ` (or `name[row]: ` for row >= 0) unless name is nullptr.
  void check_running(const char* name, int row = -1) const;

 private:
  /// The solver's step (cpp/src/reach_step.hpp) with increment(i) for the i-th unlocked joint: commits, scores.
  /// Pose tasks take the learners' step on a pose (task_step), one FK of the frame.
  template <typename Increment>
  ReachStep apply(Increment&& increment);
  /// Keeps an observation of the tip (pose tasks): its frame, distance, angle and orientation error.
  void observe(const TipObservation& o);
  /// The checks of a start pose q (size, finite, limits, locked joints at rest).
  void check_start(const Eigen::VectorXd& q) const;

  static constexpr double kPi = 3.14159265358979323846;

  Robot robot_;
  ForwardKinematics fk_;
  std::vector<double> actions_;
  double max_increment_ = 0.0;
  Reward reward_;
  int max_steps_ = 0;
  bool poses_ = false;
  double radius_ = 0.0;             // target_radius [m], for the pose task
  OrientationSettings orientation_;  // pose tasks
  std::optional<Task> task_;         // pose tasks: the target of the episode
  Eigen::VectorXd q_, scratch_;  // scratch_: the stepped pose before the FK commits it
  Eigen::Vector3d tip_ = Eigen::Vector3d::Zero(), target_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d target_rotation_ = Eigen::Matrix3d::Identity();
  TipObservation observed_;          // pose tasks: the tip's frame at q_
  Eigen::Vector3d orientation_error_ = Eigen::Vector3d::Zero();  // pose tasks: observation rows 6..9
  double distance_ = 0.0, angle_ = 0.0;
  int steps_ = 0;
  bool started_ = false, terminated_ = false, truncated_ = false;
};

/// What ReachBatch::step returns: row i for task i.
struct BatchStep {
  RowMatrix observations;   ///< after the step, shape N x observation_size()
  Eigen::VectorXd distances;  ///< [m], size N
  Eigen::VectorXd rewards;    ///< size N; 0 for a task that was not stepped
  Eigen::Array<bool, Eigen::Dynamic, 1> terminated;  ///< size N; false for a task not stepped
  Eigen::Array<bool, Eigen::Dynamic, 1> truncated;   ///< size N; false for a task not stepped
};

/// N ReachTasks on one robot and config, stepped in one call, on one or more threads.
/// Each task has its own FK workspace, so the results never depend on the threads.
class ReachBatch {
 public:
  /// n_tasks >= 1 tasks; throws std::invalid_argument naming `n_tasks` or the config field.
  ReachBatch(const Robot& robot, const SolverConfig& config, int n_tasks);

  /// Number of tasks N.
  int size() const { return static_cast<int>(tasks_.size()); }
  /// Task i, 0 <= i < size() (throws std::out_of_range naming `i`).
  const ReachTask& task(int i) const;
  /// Resets task i (see ReachTask::reset); errors name the task ("tasks[3]: q[2] ...").
  void reset(int i, const Eigen::VectorXd& target, const Eigen::VectorXd& q);
  /// Steps task i with row i of `actions` (shape N x n_active) for every i with
  /// active[i] (active empty: every task), on `threads` threads (0: all cores; 1: this
  /// thread; always 1 for a non-concurrent robot). Every row is checked before any task
  /// moves: std::invalid_argument names `actions[i][k]` or the shape, std::logic_error
  /// `tasks[i]` that has not started or has ended. Equal to stepping the tasks one by one.
  BatchStep step(const ActionMatrix& actions, const Eigen::Array<bool, Eigen::Dynamic, 1>& active = {},
                 int threads = 1);
  /// The same with increments [rad or m], shape N x n_active (ReachTask::step_increments).
  BatchStep step_increments(const RowMatrix& increments, const Eigen::Array<bool, Eigen::Dynamic, 1>& active = {},
                            int threads = 1);
  /// Every task's observation, shape N x observation_size().
  RowMatrix observations() const;

 private:
  template <typename Rows, typename Check, typename Step>
  BatchStep run(const Rows& rows, const char* name, const Eigen::Array<bool, Eigen::Dynamic, 1>& active,
                int threads, Check check, Step step_one);

  std::vector<ReachTask> tasks_;
};

}  // namespace marl_ik
