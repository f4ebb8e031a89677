// Python bindings of marl_ik: names only. Validation lives in the C++ core;
// this file converts NumPy arrays (checking their shape by argument name),
// releases the GIL around solves, and adds docstrings and __repr__.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <map>
#include <sstream>
#include <thread>

#include "marl_ik/agent.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/errors.hpp"
#include "marl_ik/reward.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/tile_coder.hpp"

namespace py = pybind11;
using namespace marl_ik;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A 1-D float64 vector from any array-like; other shapes raise ValueError naming `name`.
Eigen::VectorXd to_vector(const py::handle& obj, const char* name) {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(name) + " must be an array of numbers");
  if (a.ndim() != 1) {
    throw py::value_error(std::string(name) + " must be 1-D, got an array with " +
                          std::to_string(a.ndim()) + " dimensions");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

/// A row-major (N, k) float64 matrix from any array-like; other shapes raise ValueError.
Eigen::MatrixXd to_matrix(const py::handle& obj, const char* name) {
  Array a;
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(name) + " must be an array of numbers");
  if (a.ndim() != 2) {
    throw py::value_error(std::string(name) + " must be 2-D with one target per row, got " +
                          std::to_string(a.ndim()) + " dimensions");
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
}

std::string vec_repr(const Eigen::VectorXd& v) {
  std::ostringstream out;
  out.precision(6);
  out << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v[i];
  out << "]";
  return out.str();
}

/// Setters of every SolverConfig field by Python name, without validation:
/// keyword constructors set them all, then validate once, so the order of the
/// keywords never matters.
using RawSetter = std::function<void(SolverConfig&, const py::handle&)>;
std::map<std::string, RawSetter>& config_setters() {
  static std::map<std::string, RawSetter> setters;
  return setters;
}

/// A copy of `base` with the given fields set, validated once.
SolverConfig config_with(SolverConfig base, const py::dict& fields) {
  for (const auto& [key, value] : fields) {
    const std::string name = py::str(key);
    const auto it = config_setters().find(name);
    if (it == config_setters().end()) {
      throw py::type_error("SolverConfig has no field '" + name + "'");
    }
    it->second(base, value);
  }
  base.validate();
  return base;
}

/// Binds a SolverConfig field as a property whose setter validates the whole
/// config with the new value before keeping it, so a bad value raises at once.
template <typename T>
void validated_field(py::class_<SolverConfig>& cls, const char* name, T SolverConfig::*field,
                     const char* doc) {
  config_setters()[name] = [field](SolverConfig& c, const py::handle& value) {
    c.*field = value.cast<T>();
  };
  cls.def_property(
      name, [field](const SolverConfig& c) { return c.*field; },
      [field](SolverConfig& c, T value) {
        SolverConfig next = c;
        next.*field = value;
        next.validate();
        c = next;
      },
      doc);
}

/// The config of a to_dict() dict; the enum fields may be names ("replacing").
SolverConfig config_from_dict(const py::dict& d) {
  py::dict fields;
  const py::module_ core = py::module_::import("marl_ik_cpp._core");
  const std::map<std::string, const char*> enums = {
      {"trace_mode", "TraceMode"}, {"offsets", "OffsetMode"}, {"ranges", "RangeMode"}};
  for (const auto& [key, value] : d) {
    const std::string name = py::str(key);
    const auto e = enums.find(name);
    fields[key] = (e != enums.end() && py::isinstance<py::str>(value))
                      ? core.attr(e->second).attr("__members__")[value]
                      : py::reinterpret_borrow<py::object>(value);
  }
  return config_with(SolverConfig{}, fields);
}

py::dict config_to_dict(const SolverConfig& c) {
  py::dict d;
  d["tilings"] = c.tilings;
  d["tiles"] = py::make_tuple(c.tiles[0], c.tiles[1], c.tiles[2]);
  d["offsets"] = to_string(c.offsets);
  d["ranges"] = to_string(c.ranges);
  d["r_min"] = c.r_min;
  d["r_max"] = c.r_max;
  d["theta_min"] = c.theta_min;
  d["theta_max"] = c.theta_max;
  d["alpha"] = c.alpha;
  d["epsilon"] = c.epsilon;
  d["lambda_"] = c.lambda;
  d["gamma"] = c.gamma;
  d["trace_mode"] = to_string(c.trace_mode);
  d["trace_cutoff"] = c.trace_cutoff;
  d["actions"] = c.actions;
  d["episodes"] = c.episodes;
  d["steps"] = c.steps;
  d["target_radius"] = c.target_radius;
  d["reward_quantum"] = c.reward_quantum;
  d["reward_guided"] = c.reward_guided;
  d["greedy_after"] = c.greedy_after;
  d["stop_on_convergence"] = c.stop_on_convergence;
  d["attempts"] = c.attempts;
  d["divergence_limit"] = c.divergence_limit;
  d["max_seconds"] = c.max_seconds;
  return d;
}

/// Runs `solve` on a worker thread while this thread, which holds the GIL,
/// checks for signals every 50 ms. On Ctrl-C the stop flag ends the solve
/// within a few hundred steps, the worker is joined, and KeyboardInterrupt
/// (or whatever the signal handler raised) propagates: no thread is left running.
template <typename Result>
Result run_interruptible(const std::function<Result(const std::atomic<bool>*)>& solve) {
  std::atomic<bool> stop{false};
  std::packaged_task<Result()> task([&] { return solve(&stop); });
  std::future<Result> done = task.get_future();
  std::thread worker(std::move(task));
  while (true) {
    bool ready;
    {
      py::gil_scoped_release release;
      ready = done.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      stop = true;
      {
        py::gil_scoped_release release;
        worker.join();
      }
      throw py::error_already_set();
    }
  }
  worker.join();
  return done.get();  // rethrows the solver's exception (e.g. its input checks), if any
}

py::array history_array(const std::vector<EpisodeRecord>& h) {
  py::array_t<EpisodeRecord> out(static_cast<py::ssize_t>(h.size()));
  std::copy(h.begin(), h.end(), out.mutable_data());
  return std::move(out);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "C++ core of marl_ik_cpp: model-free IK by multi-agent Sarsa(lambda).";
  m.attr("__version__") = MARL_IK_VERSION;

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileNotFoundError& e) {
      py::set_error(PyExc_FileNotFoundError, e.what());
    }
  });

  PYBIND11_NUMPY_DTYPE(EpisodeRecord, accumulated_reward, best_reward, steps, epsilon, reached_goal, attempt);

  py::enum_<Status>(m, "Status", "Outcome of a solve.")
      .value("converged", Status::Converged, "a greedy episode reached the goal")
      .value("reached", Status::Reached, "the goal was reached, the policy did not converge")
      .value("not_reached", Status::NotReached, "the budget ran out outside the target radius")
      .value("diverged", Status::Diverged, "the weights blew up; the best pose so far is returned")
      .value("out_of_reach", Status::OutOfReach, "the target is farther than the robot's reach")
      .value("time_limit", Status::TimeLimit, "config.max_seconds ran out")
      .value("interrupted", Status::Interrupted, "the solve was stopped by the caller");
  py::enum_<TraceMode>(m, "TraceMode", "Eligibility trace rule.")
      .value("accumulating", TraceMode::Accumulating)
      .value("replacing", TraceMode::Replacing);
  py::enum_<OffsetMode>(m, "OffsetMode", "Displacement of the tilings.")
      .value("uniform", OffsetMode::Uniform)
      .value("asymmetric", OffsetMode::Asymmetric);
  py::enum_<RangeMode>(m, "RangeMode", "Where the tile coder's ranges come from.")
      .value("given", RangeMode::Given)
      .value("estimate", RangeMode::Estimate);

  // --- Robot ---
  py::class_<Robot>(m, "Robot", "An immutable serial manipulator: a KDL chain, limits, rest pose, locked joints.")
      .def_static("planar", &Robot::planar, py::kw_only(), py::arg("n_joints") = 6, py::arg("length") = 1.0,
                  "Planar arm in the x-y plane: n_joints equal links of total length [m], joints in [-pi, pi].")
      .def_static("baxter_left_arm", &Robot::baxter_left_arm,
                  "The shipped Baxter left arm, base -> left_gripper, rest = neutral pose, left_w2 locked.")
      .def_static("from_urdf", &Robot::from_urdf, py::arg("path"), py::kw_only(), py::arg("base_link"),
                  py::arg("tip_link"), "Chain base_link -> tip_link of a URDF file; limits from the file.")
      .def_static("from_urdf_string", &Robot::from_urdf_string, py::arg("xml"), py::kw_only(),
                  py::arg("base_link"), py::arg("tip_link"), py::arg("source") = "<urdf string>",
                  "Same as from_urdf, from URDF text.")
      .def_static("baxter_left_arm_urdf", &Robot::baxter_left_arm_urdf, "The shipped Baxter left arm URDF text.")
      .def("fk", [](const Robot& r, const py::object& q) { return r.fk(to_vector(q, "q")); }, py::arg("q"),
           "Tip position [m] in the base frame, shape (3,), for joint values q [rad], shape (n_joints,).")
      .def("with_rest", [](const Robot& r, const py::object& q) { return r.with_rest(to_vector(q, "rest")); },
           py::arg("rest"), "Copy with another rest pose [rad], shape (n_joints,).")
      .def("with_locked", &Robot::with_locked, py::arg("joint_names"),
           "Copy in which the named joints are locked at their rest value (all others free).")
      .def("with_limits",
           [](const Robot& r, const py::object& lo, const py::object& hi) {
             return r.with_limits(to_vector(lo, "lower"), to_vector(hi, "upper"));
           },
           py::arg("lower"), py::arg("upper"), "Copy with other joint limits, each shape (n_joints,).")
      .def_property_readonly("n_joints", &Robot::n_joints, "Movable joints in the chain (locked included).")
      .def_property_readonly("n_active", &Robot::n_active, "Unlocked joints: one learning agent each.")
      .def_property_readonly("joint_names", &Robot::joint_names)
      .def_property_readonly("lower", &Robot::lower, "Lower joint limits [rad], shape (n_joints,).")
      .def_property_readonly("upper", &Robot::upper, "Upper joint limits [rad], shape (n_joints,).")
      .def_property_readonly("rest", &Robot::rest, "Rest pose [rad], shape (n_joints,).")
      .def_property_readonly("locked", &Robot::locked, "Locked flag per joint.")
      .def_property_readonly("locked_joints",
                             [](const Robot& r) {
                               std::vector<std::string> out;
                               for (int i = 0; i < r.n_joints(); ++i)
                                 if (r.locked()[i]) out.push_back(r.joint_names()[i]);
                               return out;
                             })
      .def_property_readonly("active_joints", &Robot::active_joints, "Indices of the unlocked joints.")
      .def_property_readonly("is_planar", &Robot::is_planar)
      .def_property_readonly("reach", &Robot::reach,
                             "Upper bound on the distance [m] from first_joint_origin to the tip.")
      .def_property_readonly("first_joint_origin", &Robot::first_joint_origin,
                             "Origin of the first movable joint [m], the default tile-coder origin.")
      .def_property_readonly("base_link", &Robot::base_link)
      .def_property_readonly("tip_link", &Robot::tip_link)
      .def_property_readonly("name", &Robot::name)
      .def("__repr__", [](const Robot& r) {
        return "Robot(name='" + r.name() + "', n_joints=" + std::to_string(r.n_joints()) +
               ", n_active=" + std::to_string(r.n_active()) + ", base_link='" + r.base_link() +
               "', tip_link='" + r.tip_link() + "')";
      });

  // --- SolverConfig ---
  py::class_<SolverConfig> cfg(m, "SolverConfig",
                               "Every parameter of a solve. Setting a field validates it at once.");
  cfg.def(py::init([](const py::kwargs& kwargs) { return config_with(SolverConfig{}, kwargs); }),
          "SolverConfig(**fields): the defaults are Table 1 of the paper; keywords set fields.")
      .def_static("paper_planar", &SolverConfig::paper_planar, "Table 1 of the paper: the planar 6-DOF arm.")
      .def_static("paper_baxter", &SolverConfig::paper_baxter, "Table 3 of the paper: the Baxter left arm.")
      .def("validate", &SolverConfig::validate, "Raise ValueError naming the first field out of range.")
      .def("to_dict", &config_to_dict, "All fields as a dict of plain Python values.")
      .def("replace", [](const SolverConfig& c, const py::kwargs& kwargs) { return config_with(c, kwargs); },
           "A copy with the given fields changed (validated once, in any order).")
      .def("__copy__", [](const SolverConfig& c) { return c; })
      .def("__deepcopy__", [](const SolverConfig& c, const py::dict&) { return c; }, py::arg("memo"))
      .def(py::pickle([](const SolverConfig& c) { return config_to_dict(c); },
                      [](const py::dict& d) { return config_from_dict(d); }))
      .def_static("from_dict", &config_from_dict, py::arg("fields"),
                  "The config of to_dict(): enum fields may be given by name.")
      .def("__repr__", [](const SolverConfig& c) {
        std::ostringstream out;
        out << "SolverConfig(tilings=" << c.tilings << ", tiles=(" << c.tiles[0] << ", " << c.tiles[1] << ", "
            << c.tiles[2] << "), alpha=" << c.alpha << ", epsilon=" << c.epsilon << ", lambda_=" << c.lambda
            << ", gamma=" << c.gamma << ", trace_mode='" << to_string(c.trace_mode) << "', actions="
            << c.actions.size() << ", episodes=" << c.episodes << ", steps=" << c.steps
            << ", target_radius=" << c.target_radius << ", reward_guided=" << (c.reward_guided ? "True" : "False")
            << ", ranges='" << to_string(c.ranges) << "')";
        return out.str();
      });
  validated_field(cfg, "tilings", &SolverConfig::tilings, "T, number of offset tilings (>= 1).");
  validated_field(cfg, "tiles", &SolverConfig::tiles, "Tiles per tiling in (R, phi, theta), each >= 1.");
  validated_field(cfg, "offsets", &SolverConfig::offsets, "Tiling displacement: uniform or asymmetric.");
  validated_field(cfg, "ranges", &SolverConfig::ranges, "Spherical ranges: given (fields below) or estimate.");
  validated_field(cfg, "r_min", &SolverConfig::r_min, "[m] lower R of the tilings (ranges = given).");
  validated_field(cfg, "r_max", &SolverConfig::r_max, "[m] upper R of the tilings (ranges = given).");
  validated_field(cfg, "theta_min", &SolverConfig::theta_min, "[rad] lower zenith angle (ranges = given).");
  validated_field(cfg, "theta_max", &SolverConfig::theta_max, "[rad] upper zenith angle (ranges = given).");
  validated_field(cfg, "alpha", &SolverConfig::alpha, "Step size per active feature, in (0, 1].");
  validated_field(cfg, "epsilon", &SolverConfig::epsilon, "Initial exploration rate, in [0, 1].");
  validated_field(cfg, "lambda_", &SolverConfig::lambda, "Trace decay lambda, in [0, 1].");
  validated_field(cfg, "gamma", &SolverConfig::gamma, "Discount, in [0, 1].");
  validated_field(cfg, "trace_mode", &SolverConfig::trace_mode, "accumulating (paper) or replacing traces.");
  validated_field(cfg, "trace_cutoff", &SolverConfig::trace_cutoff, "Traces below this are dropped, in (0, 1].");
  validated_field(cfg, "actions", &SolverConfig::actions, "Joint increments [rad]: non-empty, finite, distinct.");
  validated_field(cfg, "episodes", &SolverConfig::episodes, "Episodes per target (>= 1).");
  validated_field(cfg, "steps", &SolverConfig::steps, "Actions per episode (>= 1).");
  validated_field(cfg, "target_radius", &SolverConfig::target_radius, "[m] goal radius (> 0).");
  validated_field(cfg, "reward_quantum", &SolverConfig::reward_quantum, "[m] distance per reward level (> 0).");
  validated_field(cfg, "reward_guided", &SolverConfig::reward_guided,
                  "Start episodes from the best pose and halve epsilon on each improvement.");
  validated_field(cfg, "greedy_after", &SolverConfig::greedy_after, "K: epsilon = 0 after K goal hits (>= 1).");
  validated_field(cfg, "stop_on_convergence", &SolverConfig::stop_on_convergence,
                  "Stop at the first greedy episode that reaches the goal.");
  validated_field(cfg, "attempts", &SolverConfig::attempts,
                  "Fresh learners (new seeds) tried in turn until one reaches the goal (>= 1; 1 = the paper).");
  validated_field(cfg, "divergence_limit", &SolverConfig::divergence_limit,
                  "|TD error| above this ends the solve as diverged (> 0).");
  validated_field(cfg, "max_seconds", &SolverConfig::max_seconds,
                  "Wall-time budget per solve [s], 0 = none; when it runs out the status is time_limit.");

  // --- results ---
  py::class_<SolveResult>(m, "SolveResult", "What a solve returns.")
      .def_readonly("status", &SolveResult::status)
      .def_readonly("q", &SolveResult::q, "Best joint values found [rad], shape (n_joints,).")
      .def_readonly("position", &SolveResult::position, "Tip position at q [m], shape (3,).")
      .def_readonly("target", &SolveResult::target, "Target [m], shape (3,).")
      .def_readonly("error", &SolveResult::error, "|position - target| [m].")
      .def_readonly("reached", &SolveResult::reached, "error <= target_radius.")
      .def_readonly("episodes", &SolveResult::episodes, "Episodes run (to convergence when converged).")
      .def_readonly("actions", &SolveResult::actions, "Actions taken over all episodes.")
      .def_readonly("fk_evaluations", &SolveResult::fk_evaluations)
      .def_readonly("goal_hits", &SolveResult::goal_hits, "Episodes that ended in the goal.")
      .def_readonly("attempts", &SolveResult::attempts, "Attempts made (config.attempts is the most).")
      .def_readonly("target_distance", &SolveResult::target_distance,
                    "|target - first joint origin| [m].")
      .def_readonly("reach", &SolveResult::reach, "The robot's reach bound [m] (Robot.reach).")
      .def_readonly("seconds", &SolveResult::seconds, "Wall time of the solve [s].")
      .def_property_readonly(
          "history", [](const SolveResult& r) { return history_array(r.history); },
          "Per-episode record array with fields accumulated_reward, best_reward, steps, epsilon, reached_goal, attempt.")
      .def("__repr__", [](const SolveResult& r) {
        std::ostringstream out;
        out.precision(6);
        out << "SolveResult(status=" << to_string(r.status) << ", error=" << r.error * 1000.0
            << " mm, reached=" << (r.reached ? "True" : "False") << ", episodes=" << r.episodes
            << ", actions=" << r.actions << ", q=" << vec_repr(r.q) << ")";
        return out.str();
      });

  py::class_<TileCoder>(m, "TileCoder", "Spherical tile coder (read-only view of a solver's).")
      .def_property_readonly("tilings", &TileCoder::tilings)
      .def_property_readonly("dims", &TileCoder::dims)
      .def_property_readonly("tiles_per_tiling", &TileCoder::tiles_per_tiling)
      .def_property_readonly("n_features", &TileCoder::n_features)
      .def_property_readonly("offsets", &TileCoder::offsets, "Offsets in tile widths, shape (T, dims).")
      .def_property_readonly("widths", &TileCoder::widths, "Tile widths [m, rad, rad], shape (dims,).")
      .def_property_readonly("origin", &TileCoder::origin)
      .def_property_readonly("ranges", [](const TileCoder& t) {
        const auto& r = t.ranges();
        return py::dict(py::arg("r_min") = r.r_min, py::arg("r_max") = r.r_max,
                        py::arg("theta_min") = r.theta_min, py::arg("theta_max") = r.theta_max);
      })
      .def("spherical", [](const TileCoder& t, const py::object& p) {
             const Eigen::VectorXd v = to_vector(p, "p");
             if (v.size() != 3) throw py::value_error("p must have size 3, got " + std::to_string(v.size()));
             return t.spherical(v);
           }, py::arg("p"), "(R [m], phi [rad], theta [rad]) of p about the origin.")
      .def("active_features", [](const TileCoder& t, const py::object& p) {
             const Eigen::VectorXd v = to_vector(p, "p");
             if (v.size() != 3) throw py::value_error("p must have size 3, got " + std::to_string(v.size()));
             return t.active_features(Eigen::Vector3d(v));
           }, py::arg("p"), "The T active feature indices of position p [m].");

  // --- solver ---
  py::class_<Solver>(m, "Solver", "Multi-agent Sarsa(lambda) IK solver for one robot and config.")
      .def(py::init<Robot, SolverConfig>(), py::arg("robot"), py::arg("config") = SolverConfig::paper_planar())
      .def("solve",
           [](const Solver& s, const py::object& target, uint64_t seed) {
             const Eigen::VectorXd t = to_vector(target, "target");
             return run_interruptible<SolveResult>(
                 [&](const std::atomic<bool>* stop) { return s.solve(t, seed, stop); });
           },
           py::arg("target"), py::kw_only(), py::arg("seed") = 0,
           "Solve for target [m], shape (3,) or (2,) for planar arms. The same seed gives the same result.\n"
           "The GIL is released; Ctrl-C stops the solve within 0.5 s and raises KeyboardInterrupt.")
      .def("solve_many",
           [](const Solver& s, const py::object& targets, uint64_t seed, int threads) {
             const Eigen::MatrixXd t = to_matrix(targets, "targets");
             return run_interruptible<std::vector<SolveResult>>(
                 [&](const std::atomic<bool>* stop) { return s.solve_many(t, seed, threads, stop); });
           },
           py::arg("targets"), py::kw_only(), py::arg("seed") = 0, py::arg("threads") = 0,
           "Solve each row of targets, shape (N, 3) or (N, 2), with seed + i, on a thread pool "
           "(threads = 0: all cores). Equal to solving them one by one.")
      .def_property_readonly("robot", &Solver::robot)
      .def_property_readonly("config", [](const Solver& s) { return s.config(); },
                             "A copy of the solver's config (the solver itself is immutable).")
      .def_property_readonly("tile_coder", &Solver::tile_coder, py::return_value_policy::reference_internal)
      .def_property_readonly("learner_bytes", &Solver::learner_bytes,
                             "Bytes of learner state (weights, trace slots) one solve allocates.")
      .def("__repr__", [](const Solver& s) {
        return "Solver(robot='" + s.robot().name() + "', n_agents=" + std::to_string(s.robot().n_active()) +
               ", features=" + std::to_string(s.tile_coder().n_features()) + ")";
      });

  // --- building blocks, for tests and experiments ---
  py::class_<Reward>(m, "Reward", "r = 0 inside target_radius, else -ceil((d - target_radius) / quantum).")
      .def(py::init([](double radius, double quantum) {
             Reward r{radius, quantum};
             r.validate();
             return r;
           }),
           py::kw_only(), py::arg("target_radius") = 0.008, py::arg("quantum") = 0.001)
      .def("__call__", &Reward::operator(), py::arg("distance"))
      .def_readonly("target_radius", &Reward::target_radius)
      .def_readonly("quantum", &Reward::quantum);

  m.def("status_name", [](Status s) { return to_string(s); }, py::arg("status"));
}
