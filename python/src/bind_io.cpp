// The shared I/O of the core: robot specs, target files, the result formats, the
// log callback (to Python logging), and pickle / deepcopy of Robot, Solver and
// SolveResult (so they can go to a process pool).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

#include <algorithm>
#include <memory>
#include <optional>

#include "convert.hpp"
#include "marl_ik/log.hpp"
#include "marl_ik/result_format.hpp"
#include "marl_ik/robot_spec.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/targets_file.hpp"

namespace marl_ik::bindings {

namespace {

/// Library messages (URDF loading) go to logging.getLogger("marl_ik_cpp").
void log_to_python(LogLevel level, const std::string& message) {
  if (!Py_IsInitialized()) return;
  py::gil_scoped_acquire gil;
  static const int levels[] = {10, 20, 30, 40};  // logging.DEBUG, INFO, WARNING, ERROR
  try {
    py::module_::import("logging")
        .attr("getLogger")("marl_ik_cpp")
        .attr("log")(levels[static_cast<int>(level)], message);
  } catch (py::error_already_set& e) {
    e.discard_as_unraisable("marl_ik_cpp log callback");
  }
}

py::array_t<double> targets_array(const TargetRows& rows) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  py::array_t<double> out({rows.targets.rows(), rows.targets.cols()});
  Eigen::Map<RowMajor>(out.mutable_data(), rows.targets.rows(), rows.targets.cols()) = rows.targets;
  return out;
}

TargetFormat format_named(const std::string& name) {
  if (name == "text" || name == "csv" || name == "txt") return TargetFormat::Text;
  if (name == "json") return TargetFormat::Json;
  if (name == "npy") return TargetFormat::Npy;
  throw std::invalid_argument("format must be 'text', 'json' or 'npy', got '" + name + "'");
}

// --- pickle states

py::dict robot_getstate(const Robot& r) {
  py::dict d;
  if (r.model().kind() == "function") {
    // An arm behind a Python callable pickles the callable (it must be picklable) and its
    // description. A proven or given reach travels with it; an estimated one is estimated
    // again on unpickling (the same samples, the same numbers: fk is called again).
    const py::object robot = py::cast(r);
    d["function"] = robot.attr("function");
    d["names"] = r.joint_names();
    d["dims"] = r.dims();
    d["origin"] = r.origin();
    d["reach"] = r.reach_estimated() ? py::none() : py::cast(r.reach());
    if (r.reach_estimated()) d["origin"] = py::none();
    d["returns"] = r.has_orientation() ? "pose" : "position";  // a function has orientation iff it returns poses
  } else {
    const RobotState s = robot_state(r);
    d["model_kind"] = s.model_kind;
    d["content"] = py::bytes(s.content);
  }
  d["name"] = r.name();
  d["lower"] = r.lower();
  d["upper"] = r.upper();
  d["rest"] = r.rest();
  std::vector<std::string> locked;
  for (int i = 0; i < r.n_joints(); ++i) {
    if (r.locked()[i]) locked.push_back(r.joint_names()[i]);
  }
  d["locked"] = locked;
  d["tool_axis"] = r.tool_axis();
  return d;
}

/// A state's tool axis (states pickled before there were tool axes have none: +z).
Robot with_state_tool_axis(const Robot& robot, const py::dict& d) {
  return d.contains("tool_axis") ? robot.with_tool_axis(to_vector(d["tool_axis"], "tool_axis")) : robot;
}

Robot robot_setstate(const py::dict& d) {
  if (d.contains("function")) {
    const py::object cls = py::module_::import("marl_ik_cpp._core").attr("Robot");
    const py::object robot =
        cls.attr("from_function")(d["function"], d["lower"], d["upper"], py::arg("rest") = d["rest"],
                                  py::arg("names") = d["names"], py::arg("dims") = d["dims"],
                                  py::arg("origin") = d["origin"], py::arg("reach") = d["reach"],
                                  py::arg("name") = d["name"],
                                  py::arg("returns") =
                                      d.contains("returns") ? py::object(d["returns"]) : py::str("position"));
    return with_state_tool_axis(robot.cast<Robot>().with_locked(d["locked"].cast<std::vector<std::string>>()), d);
  }
  RobotState s;
  s.model_kind = d["model_kind"].cast<std::string>();
  s.content = d["content"].cast<std::string>();
  s.name = d["name"].cast<std::string>();
  s.lower = to_vector(d["lower"], "lower");
  s.upper = to_vector(d["upper"], "upper");
  s.rest = to_vector(d["rest"], "rest");
  s.locked = d["locked"].cast<std::vector<std::string>>();
  return with_state_tool_axis(robot_from_state(s), d);
}

py::tuple result_getstate(const SolveResult& r) {
  py::array_t<EpisodeRecord> history(static_cast<py::ssize_t>(r.history.size()));
  std::copy(r.history.begin(), r.history.end(), history.mutable_data());
  return py::make_tuple(r.status, r.q, r.position, r.target, r.error, r.reached, r.episodes, r.actions,
                        r.fk_evaluations, r.goal_hits, r.attempts, r.target_distance, r.reach, r.seconds, history,
                        r.joint_travel, r.stages, r.angle_error, r.rotation, r.oriented, r.error_sd,
                        r.observations_of_final, r.lost_measurements, r.reason);
}

SolveResult result_setstate(const py::tuple& t) {
  // 17 items before oriented targets, 20 with the angle error, the rotation and the flag,
  // 24 with the sensing fields (error_sd, observations_of_final, lost_measurements, reason).
  if (t.size() != 17 && t.size() != 20 && t.size() != 24) {
    throw std::invalid_argument("SolveResult state must have 17, 20 or 24 items, got " + std::to_string(t.size()));
  }
  SolveResult r;
  r.status = t[0].cast<Status>();
  r.q = to_vector(t[1], "q");
  r.position = to_vector(t[2], "position");
  r.target = to_vector(t[3], "target");
  r.error = t[4].cast<double>();
  r.reached = t[5].cast<bool>();
  r.episodes = t[6].cast<int>();
  r.actions = t[7].cast<long long>();
  r.fk_evaluations = t[8].cast<long long>();
  r.goal_hits = t[9].cast<int>();
  r.attempts = t[10].cast<int>();
  r.target_distance = t[11].cast<double>();
  r.reach = t[12].cast<double>();
  r.seconds = t[13].cast<double>();
  r.joint_travel = t[15].cast<double>();
  r.stages = t[16].cast<int>();
  if (t.size() >= 20) {
    r.angle_error = t[17].cast<double>();
    r.rotation = t[18].cast<Eigen::Matrix3d>();
    r.oriented = t[19].cast<bool>();
  }
  if (t.size() == 24) {
    r.error_sd = t[20].cast<double>();
    r.observations_of_final = t[21].cast<int>();
    r.lost_measurements = t[22].cast<long long>();
    r.reason = t[23].cast<std::string>();
  }
  const auto history = py::array_t<EpisodeRecord, py::array::c_style | py::array::forcecast>::ensure(t[14]);
  if (!history) throw std::invalid_argument("SolveResult state: history must be a record array");
  r.history.assign(history.data(), history.data() + history.size());
  return r;
}

}  // namespace

void bind_io(py::module_& m) {
  // --- log
  set_log_callback(log_to_python);
  py::module_::import("atexit").attr("register")(py::cpp_function([] { set_log_callback({}); }));

  // --- robot specs
  py::class_<RobotSpec>(m, "RobotSpec",
                        "A robot named as the command lines and experiment rows name it (robot_spec.hpp).")
      .def_static(
          "parse",
          [](const std::string& robot, const std::optional<std::string>& base_link,
             const std::optional<std::string>& tip_link, std::optional<int> n_joints, std::optional<double> length,
             const std::vector<std::string>& locked) {
            RobotArgs args;
            args.robot = robot;
            args.base_link = base_link.value_or("");
            args.tip_link = tip_link.value_or("");
            args.n_joints = n_joints;
            args.length = length;
            args.locked = locked;
            return parse_robot_spec(args);
          },
          py::arg("robot"), py::kw_only(), py::arg("base_link") = py::none(), py::arg("tip_link") = py::none(),
          py::arg("n_joints") = py::none(), py::arg("length") = py::none(),
          py::arg("locked") = std::vector<std::string>{},
          "Parse 'planar[:N[:LENGTH]]', 'baxter' or a URDF path with its links and locks (loads nothing).")
      .def_static("from_json", &robot_spec_from_json, py::arg("json"), py::arg("source") = "robot spec",
                  "The spec of its canonical JSON object (to_json).")
      .def("to_json", &RobotSpec::to_json, "The canonical JSON object: kind, its fields, locked, fingerprint.")
      .def("build", &RobotSpec::build, "The robot (checks the URDF file's fingerprint when the spec has one).")
      .def("pinned", &RobotSpec::pinned, "A copy with the fingerprint of the URDF file as it is now.")
      .def_readonly("kind", &RobotSpec::kind)
      .def_readonly("n_joints", &RobotSpec::n_joints)
      .def_readonly("length", &RobotSpec::length, "[m]")
      .def_readonly("path", &RobotSpec::path)
      .def_readonly("base_link", &RobotSpec::base_link)
      .def_readonly("tip_link", &RobotSpec::tip_link)
      .def_readonly("locked", &RobotSpec::locked)
      .def_readonly("fingerprint", &RobotSpec::fingerprint)
      .def("__eq__", [](const RobotSpec& a, const RobotSpec& b) { return a == b; })
      .def("__repr__", [](const RobotSpec& s) { return "RobotSpec(" + s.to_json() + ")"; })
      .def_static("kinds", &robot_kind_names, "The kinds, as written in specs.");
  m.attr("RobotSpec").attr("__hash__") = py::none();

  // --- target files
  m.def(
      "read_targets", [](const std::filesystem::path& path) { return targets_array(read_targets(path.string())); },
      py::arg("path"),
      "Targets of a .csv/.txt, .json or .npy file (targets_file.hpp): positions [m], shape (N, 2) or (N, 3),\n"
      "or poses x, y, z [m], qw, qx, qy, qz, shape (N, 7), each quaternion of norm within 1e-3 of 1.");
  m.def(
      "parse_targets",
      [](const std::string& text, const std::string& format, const std::string& source) {
        return targets_array(parse_targets(text, format_named(format), source));
      },
      py::arg("text"), py::kw_only(), py::arg("format") = "text", py::arg("source") = "<text>",
      "Targets of file content (as read_targets: shape (N, 2), (N, 3) or (N, 7)); format 'text', 'json' or 'npy'.");

  // --- results: the core's formats, pickle and copies
  auto result = py::reinterpret_borrow<py::class_<SolveResult>>(m.attr("SolveResult"));
  result.def("to_json", [](const SolveResult& r, bool history) { return to_json(r, history); },
             py::kw_only(), py::arg("history") = false,
             "Every field as one JSON object (result_format.hpp); the per-episode history too if history=True.")
      .def("to_string", [](const SolveResult& r) { return to_string(r); }, "One 'name: value' line per field.")
      .def("__copy__", [](const SolveResult& r) { return r; })
      .def("__deepcopy__", [](const SolveResult& r, const py::dict&) { return r; }, py::arg("memo"))
      .def(py::pickle(&result_getstate, &result_setstate));

  auto robot = py::reinterpret_borrow<py::class_<Robot>>(m.attr("Robot"));
  robot.def("__copy__", [](const Robot& r) { return r; })
      .def("__deepcopy__", [](const Robot& r, const py::dict&) { return r; }, py::arg("memo"))
      .def(py::pickle(&robot_getstate, &robot_setstate));

  auto solver = py::reinterpret_borrow<py::class_<Solver>>(m.attr("Solver"));
  // Copies wait for a running sequence without the GIL, which its fk needs.
  const auto copy = [](const Solver& s) {
    py::gil_scoped_release release;
    return std::make_unique<Solver>(s);
  };
  solver.def("__copy__", copy)
      .def("__deepcopy__", [copy](const Solver& s, const py::dict&) { return copy(s); }, py::arg("memo"))
      .def(py::pickle(
          [](const Solver& s) {
            std::string experience;
            {
              py::gil_scoped_release release;
              experience = s.experience_json();
            }
            return py::make_tuple(s.robot(), s.config(), experience);
          },
          [](const py::tuple& t) {
            if (t.size() != 3) throw std::invalid_argument("Solver state must be (robot, config, experience)");
            Solver s(t[0].cast<Robot>(), t[1].cast<SolverConfig>());
            s.load_experience(t[2].cast<std::string>(), "the pickled solver's experience");
            return s;
          }));
}

}  // namespace marl_ik::bindings
