// ReachTask and ReachBatch: the C++ step behind marl_ik_cpp.envs.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "convert.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/reach_task.hpp"

namespace marl_ik::bindings {

namespace {

using BoolArray = Eigen::Array<bool, Eigen::Dynamic, 1>;

/// An int64 array from an array of integers; floats (which would be truncated) and other
/// kinds raise ValueError naming `name`. `ndim` is 1 or 2.
py::array_t<int64_t> to_indices(const py::handle& obj, const char* name, int ndim) {
  py::array a;
  try {
    a = py::array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(name) + " must be an array of integer action indices");
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::value_error(std::string(name) + " must hold integer action indices, got dtype " +
                          std::string(py::str(a.dtype())));
  }
  if (a.ndim() != ndim) {
    throw py::value_error(std::string(name) + " must be " + std::to_string(ndim) + "-D, got an array with " +
                          std::to_string(a.ndim()) + " dimensions");
  }
  return py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
}

ActionIndices to_action_vector(const py::handle& obj) {
  const auto a = to_indices(obj, "actions", 1);
  return Eigen::Map<const ActionIndices>(a.data(), a.shape(0));
}

ActionMatrix to_action_matrix(const py::handle& obj) {
  const auto a = to_indices(obj, "actions", 2);
  return Eigen::Map<const ActionMatrix>(a.data(), a.shape(0), a.shape(1));
}

BoolArray to_mask(const py::object& obj) {
  if (obj.is_none()) return {};
  const auto a = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1) throw py::value_error("active must be a 1-D array of booleans, one per task");
  return Eigen::Map<const BoolArray>(a.data(), a.shape(0));
}

SolverConfig config_or_default(const Robot& robot, const std::optional<SolverConfig>& config) {
  return config ? *config : SolverConfig::for_robot(robot);
}

py::tuple step_tuple(const ReachTask& t, const ReachStep& s) {
  return py::make_tuple(t.observation(), s.reward, s.terminated, s.truncated, s.distance);
}

py::tuple batch_tuple(BatchStep s) {
  return py::make_tuple(std::move(s.observations), std::move(s.rewards), std::move(s.terminated),
                        std::move(s.truncated), std::move(s.distances));
}

const char* const kStepReturns =
    "Returns (observation, reward, terminated, truncated, distance): observation = [tip (3) [m], target (3) [m], "
    "q (n_joints)], the solver's reward, terminated = the tip is inside target_radius, truncated = max_steps "
    "steps taken, distance = |tip - target| [m].";

}  // namespace

void bind_envs(py::module_& m) {
  py::class_<ReachTask>(m, "ReachTask",
                        "One reaching episode on the C++ core: the config's action set, reward and step limit.\n"
                        "A step applies one increment per unlocked joint (clamped to the limits) and one FK, as a\n"
                        "step of Solver.solve does. marl_ik_cpp.envs builds the Gymnasium and PettingZoo\n"
                        "environments on it.")
      .def(py::init([](const Robot& robot, const std::optional<SolverConfig>& config, bool poses) {
             return ReachTask(robot, config_or_default(robot, config), poses);
           }),
           py::arg("robot"), py::arg("config") = py::none(), py::kw_only(), py::arg("poses") = false,
           "config: actions, target_radius, reward_quantum and steps (the step limit) are used; None: "
           "SolverConfig.for_robot(robot). poses=True: a pose task (targets of shape (4, 4), reached within "
           "target_radius and orientation_tolerance; the observation adds orientation_scale x the rotation "
           "vector to the target's orientation); needs an arm with tip frames.")
      .def_property_readonly("poses", &ReachTask::poses, "True for a pose task.")
      .def_property_readonly("orientation_bound", &ReachTask::orientation_bound,
                             "Pose tasks: half-width [m] of the orientation error in the observation, pi x "
                             "orientation_scale; 0 otherwise.")
      .def_property_readonly("robot", &ReachTask::robot, "The robot.")
      .def_property_readonly("actions", &ReachTask::actions, "Joint increments [rad or m] an action index picks.")
      .def_property_readonly("n_actions", &ReachTask::n_actions, "len(actions): the action indices per joint.")
      .def_property_readonly("max_increment", &ReachTask::max_increment,
                             "Largest |increment| [rad or m]; step_increments clips to +- this.")
      .def_property_readonly("reward", &ReachTask::reward, "The solver's reward for this config.")
      .def_property_readonly("max_steps", &ReachTask::max_steps, "Steps per episode before truncation.")
      .def_property_readonly("observation_size", &ReachTask::observation_size,
                             "6 + n_joints (pose tasks: 9 + n_joints).")
      .def_property_readonly("position_bound", &ReachTask::position_bound,
                             "Half-width [m] of the box about robot.origin for tip and target: 2 x reach.")
      .def_property_readonly("observation_low", &ReachTask::observation_low, "Lower bounds of the observation.")
      .def_property_readonly("observation_high", &ReachTask::observation_high, "Upper bounds of the observation.")
      .def(
          "check_target",
          [](const ReachTask& t, const py::object& target, const std::string& name) {
            return t.check_target(to_vector(target, name.c_str()), name);
          },
          py::arg("target"), py::arg("name") = "target",
          "The target as shape (3,) [m]; ValueError naming `name` unless finite, of size 3 (or 2 on a planar "
          "arm) and inside the observation box.")
      .def(
          "reset",
          [](ReachTask& t, const py::object& target, const py::object& q) {
            const Eigen::VectorXd start = q.is_none() ? t.robot().rest() : to_vector(q, "q");
            if (t.poses()) {
              const Eigen::Isometry3d pose =
                  check_pose(to_matrix(target, "target", "4 rows of 4 numbers (a 4 x 4 homogeneous transform)"),
                             "target");
              Target goal;
              goal.position = pose.translation();
              goal.rotation = Eigen::Matrix3d(pose.linear());
              t.reset(goal, start);
            } else {
              t.reset(to_vector(target, "target"), start);
            }
            return t.observation();
          },
          py::arg("target"), py::arg("q") = py::none(),
          "Starts an episode for target at q (None: the rest pose): a position [m], or for a pose task a pose, "
          "shape (4, 4) (checked as check_pose). Returns the observation.")
      .def(
          "step", [](ReachTask& t, const py::object& a) { return step_tuple(t, t.step(to_action_vector(a))); },
          py::arg("actions"),
          (std::string("One step with one action index per unlocked joint, shape (n_active,). ") + kStepReturns)
              .c_str())
      .def(
          "step_increments",
          [](ReachTask& t, const py::object& d) {
            return step_tuple(t, t.step_increments(to_vector(d, "increments")));
          },
          py::arg("increments"),
          (std::string("One step with increments [rad or m], shape (n_active,), clipped to +- max_increment. ") +
           kStepReturns)
              .c_str())
      .def("observation", py::overload_cast<>(&ReachTask::observation, py::const_),
           "[tip (3) [m], target (3) [m], q (n_joints) [rad or m]]; pose tasks [tip, target, orientation "
           "error (3) [m], q].")
      .def_property_readonly("q", &ReachTask::q, "Joint values [rad or m], shape (n_joints,).")
      .def_property_readonly("tip", &ReachTask::tip, "Tip [m], shape (3,).")
      .def_property_readonly("target", &ReachTask::target, "Target [m], shape (3,).")
      .def_property_readonly("distance", &ReachTask::distance, "|tip - target| [m].")
      .def_property_readonly("angle", &ReachTask::angle,
                             "Pose tasks: the angle [rad] from the tip's orientation to the target's; else 0.")
      .def_property_readonly("tip_rotation", &ReachTask::tip_rotation,
                             "Pose tasks: the tip's rotation, shape (3, 3); else the identity.")
      .def_property_readonly("target_rotation", &ReachTask::target_rotation,
                             "Pose tasks: the target's rotation, shape (3, 3); else the identity.")
      .def_property_readonly("steps", &ReachTask::steps, "Steps taken in this episode.")
      .def_property_readonly("started", &ReachTask::started, "reset() has been called.")
      .def_property_readonly("done", &ReachTask::done, "The episode terminated or was truncated.")
      .def("__repr__", [](const ReachTask& t) {
        return "ReachTask(robot='" + t.robot().name() + "', n_active=" + std::to_string(t.robot().n_active()) +
               ", n_actions=" + std::to_string(t.n_actions()) + ", max_steps=" + std::to_string(t.max_steps()) +
               ")";
      });

  py::class_<ReachBatch>(m, "ReachBatch",
                         "n_tasks ReachTasks on one robot and config, stepped in one call (the GIL released),\n"
                         "on one or more threads; the results never depend on the threads.")
      .def(py::init([](const Robot& robot, int n_tasks, const std::optional<SolverConfig>& config) {
             return ReachBatch(robot, config_or_default(robot, config), n_tasks);
           }),
           py::arg("robot"), py::arg("n_tasks"), py::arg("config") = py::none(),
           "n_tasks >= 1 tasks on one robot and config (None: SolverConfig.for_robot(robot)); each task starts "
           "with reset(i, ...).")
      .def("__len__", &ReachBatch::size, "n_tasks.")
      .def_property_readonly("size", &ReachBatch::size, "n_tasks.")
      .def("task", &ReachBatch::task, py::arg("i"), py::return_value_policy::reference_internal,
           "Task i (read-only view).")
      .def(
          "reset",
          [](ReachBatch& b, int i, const py::object& target, const py::object& q) {
            const Eigen::VectorXd tv = to_vector(target, "target");
            b.reset(i, tv, q.is_none() ? b.task(i).robot().rest() : to_vector(q, "q"));
            return b.task(i).observation();
          },
          py::arg("i"), py::arg("target"), py::arg("q") = py::none(),
          "Starts task i's episode for target [m] at q (None: the rest pose). Returns its observation.")
      .def(
          "step",
          [](ReachBatch& b, const py::object& a, const py::object& active, int threads) {
            const ActionMatrix actions = to_action_matrix(a);
            const BoolArray mask = to_mask(active);
            BatchStep s;
            {
              py::gil_scoped_release release;  // a function arm's fk takes the GIL back around each call
              s = b.step(actions, mask, threads);
            }
            return batch_tuple(std::move(s));
          },
          py::arg("actions"), py::kw_only(), py::arg("active") = py::none(), py::arg("threads") = 1,
          "Steps task i with row i of actions, shape (N, n_active), for every i with active[i] (None: all), on "
          "`threads` threads (0: all cores). Returns (observations (N, 6 + n_joints), rewards (N,), terminated "
          "(N,), truncated (N,), distances (N,)); a task not stepped keeps its observation with reward 0 and "
          "both flags False.")
      .def(
          "step_increments",
          [](ReachBatch& b, const py::object& d, const py::object& active, int threads) {
            const RowMatrix increments = to_matrix(d, "increments", "one row per task");
            const BoolArray mask = to_mask(active);
            BatchStep s;
            {
              py::gil_scoped_release release;
              s = b.step_increments(increments, mask, threads);
            }
            return batch_tuple(std::move(s));
          },
          py::arg("increments"), py::kw_only(), py::arg("active") = py::none(), py::arg("threads") = 1,
          "step with increments [rad or m], shape (N, n_active), each clipped to +- max_increment.")
      .def("observations", &ReachBatch::observations, "Every task's observation, shape (N, 6 + n_joints).")
      .def("__repr__", [](const ReachBatch& b) {
        return "ReachBatch(robot='" + b.task(0).robot().name() + "', n_tasks=" + std::to_string(b.size()) + ")";
      });
}

}  // namespace marl_ik::bindings
