#include "marl_ik/reach_task.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "marl_ik/pose.hpp"
#include "reach_step.hpp"
#include "validation.hpp"

namespace marl_ik {

using detail::fail;

namespace {

[[noreturn]] void fail_state(const std::string& what) { throw std::logic_error(what); }

/// A length [m] in a message, to 6 significant digits (a box bound, not an input value).
std::string metres(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

/// `name`, or `name[row]` for row >= 0: built only when a check fails.
std::string label(const char* name, int row) {
  return row < 0 ? std::string(name) : std::string(name) + "[" + std::to_string(row) + "]";
}

}  // namespace

// --------------------------------------------------------------------------- ReachTask

ReachTask::ReachTask(Robot robot, const SolverConfig& config, bool poses)
    : robot_(std::move(robot)), fk_(robot_), poses_(poses) {
  config.validate();
  actions_ = config.actions;
  for (double a : actions_) max_increment_ = std::max(max_increment_, std::abs(a));
  reward_ = Reward{config.target_radius, config.reward_quantum};
  max_steps_ = config.steps;
  radius_ = config.target_radius;
  orientation_ = OrientationSettings{config.orientation_tolerance, config.orientation_scale};
  if (poses_) {  // the Task's own checks: an arm with tip frames, not planar
    Target probe;
    probe.rotation = Eigen::Matrix3d::Identity();
    static_cast<void>(Task(robot_, probe, radius_, orientation_));
  }
  q_ = robot_.rest();
  scratch_ = q_;
}

Eigen::VectorXd ReachTask::observation_low() const {
  Eigen::VectorXd low(observation_size());
  low.head<3>() = robot_.origin().array() - position_bound();
  low.segment<3>(3) = low.head<3>();
  if (poses_) low.segment<3>(6).setConstant(-orientation_bound());
  low.tail(robot_.n_joints()) = robot_.lower();
  return low;
}

Eigen::VectorXd ReachTask::observation_high() const {
  Eigen::VectorXd high(observation_size());
  high.head<3>() = robot_.origin().array() + position_bound();
  high.segment<3>(3) = high.head<3>();
  if (poses_) high.segment<3>(6).setConstant(orientation_bound());
  high.tail(robot_.n_joints()) = robot_.upper();
  return high;
}

Eigen::Vector3d ReachTask::check_target(const Eigen::VectorXd& target, const std::string& name) const {
  detail::require_finite(name, target);
  Eigen::Vector3d t;
  if (robot_.is_planar() && target.size() == 2) {
    t << target[0], target[1], 0.0;
  } else if (target.size() == 3) {
    t = target;
    if (robot_.is_planar() && std::abs(t[2]) > 1e-9) {
      fail(name, "[2] must be 0 for a planar arm (it moves in the x-y plane), got ", t[2]);
    }
  } else {
    fail(name, " must have size ", robot_.is_planar() ? "2 or 3 for a planar arm" : "3", ", got ", target.size());
  }
  const double bound = position_bound();
  for (int k = 0; k < 3; ++k) {
    const double lo = robot_.origin()[k] - bound, hi = robot_.origin()[k] + bound;
    if (t[k] < lo || t[k] > hi) {
      fail(name, "[", k, "] = ", t[k], " lies outside the observation box [", metres(lo), ", ", metres(hi),
           "] [m] (origin +- 2 x reach, reach = ", metres(robot_.reach()), " m)");
    }
  }
  return t;
}

void ReachTask::reset(const Eigen::VectorXd& target) { reset(target, robot_.rest()); }

void ReachTask::reset(const Eigen::VectorXd& target, const Eigen::VectorXd& q) {
  if (poses_) {
    fail("this is a pose task: its targets are poses (a 4 x 4 transform, or a position and a rotation), got a "
         "position of size ", target.size());
  }
  const Eigen::Vector3d t = check_target(target, "target");
  check_start(q);
  const Eigen::Vector3d tip = fk_.position(q);  // may throw (a function arm): then nothing changed
  target_ = t;
  q_ = q;
  tip_ = tip;
  distance_ = (tip_ - target_).norm();
  steps_ = 0;
  started_ = true;
  terminated_ = truncated_ = false;
}

void ReachTask::reset(const Target& target, const Eigen::VectorXd& q) {
  if (!poses_) {
    if (target.oriented()) {
      fail("this task takes position targets; make it with poses = true for pose targets");
    }
    reset(Eigen::VectorXd(target.position), q);
    return;
  }
  if (target.direction) fail("a pose task takes a rotation, not a direction");
  if (!target.rotation) fail("a pose task needs a target with a rotation, got a position only");
  Target checked;
  checked.position = check_target(Eigen::VectorXd(target.position), "target position");
  checked.rotation = check_rotation(*target.rotation, "target rotation");
  check_start(q);
  Task task(robot_, checked, radius_, orientation_);
  const TipObservation observed = task.observe(fk_, q);  // may throw (a function arm): then nothing changed
  task_.emplace(std::move(task));
  target_ = checked.position;
  target_rotation_ = *checked.rotation;
  q_ = q;
  observe(observed);
  steps_ = 0;
  started_ = true;
  terminated_ = truncated_ = false;
}

void ReachTask::observe(const TipObservation& o) {
  observed_ = o;
  tip_ = o.p;
  distance_ = task_->distance(o);
  angle_ = task_->angle(o);
  orientation_error_ = task_->error(o).tail<3>();
}

void ReachTask::check_start(const Eigen::VectorXd& q) const {
  detail::require_size("q", q.size(), robot_.n_joints());
  detail::require_finite("q", q);
  const auto& names = robot_.joint_names();
  for (int j = 0; j < robot_.n_joints(); ++j) {
    if (robot_.locked()[j]) {
      if (q[j] != robot_.rest()[j]) {
        fail("q[", j, "] (", names[j], ") is locked at its rest value ", robot_.rest()[j], ", got ", q[j]);
      }
    } else if (q[j] < robot_.lower()[j] || q[j] > robot_.upper()[j]) {
      fail("q[", j, "] (", names[j], ") must be within the limits [", robot_.lower()[j], ", ", robot_.upper()[j],
           "], got ", q[j]);
    }
  }
}

void ReachTask::check_running(const char* name, int row) const {
  if (started_ && !terminated_ && !truncated_) return;
  const std::string who = name ? label(name, row) + ": " : "";
  if (!started_) fail_state(who + "step before the first reset");
  if (terminated_) fail_state(who + "step after the episode terminated (the tip reached the goal); reset first");
  fail_state(who + "step after the episode was truncated (" + std::to_string(max_steps_) + " steps); reset first");
}

void ReachTask::check_actions(const Eigen::Ref<const ActionIndices>& a, const char* name, int row) const {
  if (a.size() != robot_.n_active()) {
    fail(label(name, row), " must have size ", robot_.n_active(), " (one action index per unlocked joint), got ",
         a.size());
  }
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (a[i] < 0 || a[i] >= n_actions()) {
      fail(label(name, row), "[", i, "] must be an action index in [0, ", n_actions(), "), got ", a[i]);
    }
  }
}

void ReachTask::check_increments(const Eigen::Ref<const Eigen::VectorXd>& increments, const char* name,
                                 int row) const {
  if (increments.size() != robot_.n_active()) {
    fail(label(name, row), " must have size ", robot_.n_active(), " (one increment per unlocked joint), got ",
         increments.size());
  }
  if (!increments.allFinite()) detail::require_finite(label(name, row), increments);
}

ReachStep ReachTask::step(const Eigen::Ref<const ActionIndices>& a) {
  check_running(nullptr);
  check_actions(a, "actions");
  return apply([&](std::size_t i) { return actions_[static_cast<std::size_t>(a[static_cast<Eigen::Index>(i)])]; });
}

ReachStep ReachTask::step_increments(const Eigen::Ref<const Eigen::VectorXd>& increments) {
  check_running(nullptr);
  check_increments(increments, "increments");
  return apply([&](std::size_t i) {
    return std::clamp(increments[static_cast<Eigen::Index>(i)], -max_increment_, max_increment_);
  });
}

template <typename Increment>
ReachStep ReachTask::apply(Increment&& increment) {
  scratch_ = q_;  // the solver's step, on a copy: an FK that throws (a function arm) changes nothing
  double reward = 0.0;
  bool reached = false;
  if (poses_) {  // the learners' step on a pose: the frame, the 6-D error's reward, both tolerances
    const detail::TaskStepOutcome s = detail::task_step(robot_, fk_, reward_, *task_, true, scratch_, increment);
    observe(s.tip);
    reward = s.reward;
    reached = s.reached;
  } else {
    const detail::ReachStepOutcome s = detail::reach_step(robot_, fk_, reward_, target_, scratch_, increment);
    tip_ = s.tip;
    distance_ = s.distance;
    reward = s.reward;
    reached = s.reached;
  }
  q_.swap(scratch_);
  ++steps_;
  ReachStep out;
  out.tip = tip_;
  out.distance = distance_;
  out.angle = angle_;
  out.reward = reward;
  out.terminated = terminated_ = reached;
  out.truncated = truncated_ = steps_ >= max_steps_;
  return out;
}

Eigen::VectorXd ReachTask::observation() const {
  Eigen::VectorXd out(observation_size());
  observation(out.data());
  return out;
}

void ReachTask::observation(double* out) const {
  for (int k = 0; k < 3; ++k) {
    out[k] = tip_[k];
    out[3 + k] = target_[k];
  }
  if (poses_) {
    for (int k = 0; k < 3; ++k) out[6 + k] = orientation_error_[k];
    std::copy(q_.data(), q_.data() + q_.size(), out + 9);
    return;
  }
  std::copy(q_.data(), q_.data() + q_.size(), out + 6);
}

// --------------------------------------------------------------------------- ReachBatch

ReachBatch::ReachBatch(const Robot& robot, const SolverConfig& config, int n_tasks) {
  if (n_tasks < 1) fail("n_tasks must be >= 1, got ", n_tasks);
  tasks_.reserve(static_cast<std::size_t>(n_tasks));
  for (int i = 0; i < n_tasks; ++i) tasks_.emplace_back(robot, config);
}

const ReachTask& ReachBatch::task(int i) const {
  if (i < 0 || i >= size()) {
    throw std::out_of_range("i must be a task index in [0, " + std::to_string(size()) + "), got " +
                            std::to_string(i));
  }
  return tasks_[static_cast<std::size_t>(i)];
}

void ReachBatch::reset(int i, const Eigen::VectorXd& target, const Eigen::VectorXd& q) {
  task(i);  // checks i
  try {
    tasks_[static_cast<std::size_t>(i)].reset(target, q);
  } catch (const std::invalid_argument& e) {
    fail("tasks[", i, "]: ", e.what());
  }
}

RowMatrix ReachBatch::observations() const {
  RowMatrix out(size(), tasks_.front().observation_size());
  for (int i = 0; i < size(); ++i) tasks_[static_cast<std::size_t>(i)].observation(out.row(i).data());
  return out;
}

template <typename Rows, typename Check, typename Step>
BatchStep ReachBatch::run(const Rows& rows, const char* name, const Eigen::Array<bool, Eigen::Dynamic, 1>& active,
                          int threads, Check check, Step step_one) {
  const int n = size();
  const ReachTask& first = tasks_.front();
  if (rows.rows() != n || rows.cols() != first.robot().n_active()) {
    fail(name, " must have shape (", n, ", ", first.robot().n_active(), ") (one row per task, one column per "
         "unlocked joint), got (", rows.rows(), ", ", rows.cols(), ")");
  }
  if (active.size() != 0 && active.size() != n) {
    fail("active must have size ", n, " (one flag per task), got ", active.size());
  }
  if (threads < 0) fail("threads must be >= 0, got ", threads);
  auto stepped = [&](int i) { return active.size() == 0 || active[i]; };
  // Every row is checked before any task moves.
  for (int i = 0; i < n; ++i) {
    if (!stepped(i)) continue;
    tasks_[static_cast<std::size_t>(i)].check_running("tasks", i);
    check(tasks_[static_cast<std::size_t>(i)], rows.row(i).transpose(), name, i);
  }

  BatchStep out;
  out.observations.resize(n, first.observation_size());
  out.distances.resize(n);
  out.rewards = Eigen::VectorXd::Zero(n);
  out.terminated = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(n, false);
  out.truncated = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(n, false);
  auto work = [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      ReachTask& t = tasks_[static_cast<std::size_t>(i)];
      if (stepped(i)) {
        const ReachStep s = step_one(t, rows.row(i).transpose());
        out.rewards[i] = s.reward;
        out.terminated[i] = s.terminated;
        out.truncated[i] = s.truncated;
      }
      out.distances[i] = t.distance();
      t.observation(out.observations.row(i).data());
    }
  };

  int workers = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  workers = std::min(workers, n);
  if (!first.robot().concurrent()) workers = 1;  // one interpreter, one real arm: one pose at a time
  if (workers <= 1) {
    work(0, n);
    return out;
  }
  // Contiguous chunks, one per worker; the tasks are independent, so the chunking
  // changes nothing but the time.
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(workers));
  for (int w = 0; w < workers; ++w) {
    const int begin = static_cast<int>(int64_t{n} * w / workers);
    const int end = static_cast<int>(int64_t{n} * (w + 1) / workers);
    pool.emplace_back([&, w, begin, end] {
      try {
        work(begin, end);
      } catch (...) {
        errors[static_cast<std::size_t>(w)] = std::current_exception();
      }
    });
  }
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return out;
}

BatchStep ReachBatch::step(const ActionMatrix& actions, const Eigen::Array<bool, Eigen::Dynamic, 1>& active,
                           int threads) {
  return run(
      actions, "actions", active, threads,
      [](const ReachTask& t, const Eigen::Ref<const ActionIndices>& a, const char* what, int row) {
        t.check_actions(a, what, row);
      },
      [](ReachTask& t, const Eigen::Ref<const ActionIndices>& a) { return t.step(a); });
}

BatchStep ReachBatch::step_increments(const RowMatrix& increments,
                                      const Eigen::Array<bool, Eigen::Dynamic, 1>& active, int threads) {
  return run(
      increments, "increments", active, threads,
      [](const ReachTask& t, const Eigen::Ref<const Eigen::VectorXd>& d, const char* what, int row) {
        t.check_increments(d, what, row);
      },
      [](ReachTask& t, const Eigen::Ref<const Eigen::VectorXd>& d) { return t.step_increments(d); });
}

}  // namespace marl_ik
