// Solver, SolveResult, TileCoder and Reward.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cerrno>
#include <filesystem>

#include "convert.hpp"
#include "marl_ik/errors.hpp"
#include "marl_ik/result_format.hpp"
#include "marl_ik/reward.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/task.hpp"
#include "marl_ik/tile_coder.hpp"

namespace marl_ik::bindings {

namespace {

py::array history_array(const std::vector<EpisodeRecord>& h) {
  py::array_t<EpisodeRecord> out(static_cast<py::ssize_t>(h.size()));
  std::copy(h.begin(), h.end(), out.mutable_data());
  return std::move(out);
}

/// True if `targets` holds oriented targets: an (N, 4, 4) or (4, 4) array, or directions are given.
bool oriented(const Array& a, const py::object& directions, int pose_ndim) {
  return a.ndim() == pose_ndim || !directions.is_none();
}

/// The shape of an array, "(3, 4)", for messages.
std::string shape_of(const Array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out += (i ? ", " : "") + std::to_string(a.shape(i));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

/// A pose target from a 4 x 4 block (checked by the core as check_pose, naming `name`).
Target pose_target(const double* data, const std::string& name) {
  using RowMajor4 = Eigen::Matrix<double, 4, 4, Eigen::RowMajor>;
  const Eigen::Isometry3d pose = check_pose(Eigen::Map<const RowMajor4>(data), name);
  Target t;
  t.position = pose.translation();
  t.rotation = pose.linear();
  return t;
}

/// One target: a position (shape (3,) or (2,)), a pose (shape (4, 4)), or a position with
/// a direction (shape (3,)).
Target one_target(const py::object& target, const py::object& direction) {
  const Array a = to_array(target, "target");
  if (a.ndim() == 2) {
    if (a.shape(0) != 4 || a.shape(1) != 4) {
      throw py::value_error("target must be 1-D (a position, shape (3,) or (2,)) or a pose of shape (4, 4), got " +
                            shape_of(a));
    }
    if (!direction.is_none()) throw py::value_error("target is a pose (4, 4): it takes no direction");
    return pose_target(a.data(), "target");
  }
  const Eigen::VectorXd p = to_vector(target, "target");
  if (p.size() != 3) throw py::value_error("target with a direction must have shape (3,), got " + shape_of(a));
  const Eigen::VectorXd d = to_vector(direction, "direction");
  if (d.size() != 3) throw py::value_error("direction must have shape (3,), got (" + std::to_string(d.size()) + ",)");
  Target t;
  t.position = p;
  t.direction = d;  // finite and of non-zero length: checked by the core
  return t;
}

/// Targets: positions (N, 3) / (N, 2), poses (N, 4, 4), or positions with directions (N, 3).
std::vector<Target> many_targets(const py::object& targets, const py::object& directions) {
  const Array a = to_array(targets, "targets");
  std::vector<Target> out;
  if (a.ndim() == 3) {
    if (a.shape(1) != 4 || a.shape(2) != 4) {
      throw py::value_error("targets must have shape (N, 3), (N, 2) or (N, 4, 4), got " + shape_of(a));
    }
    if (!directions.is_none()) throw py::value_error("targets are poses (N, 4, 4): they take no directions");
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      out.push_back(pose_target(a.data() + 16 * i, "targets[" + std::to_string(i) + "]"));
    }
    return out;
  }
  const Eigen::MatrixXd p = to_matrix(targets, "targets");
  const Eigen::MatrixXd d = to_matrix(directions, "directions", "one direction per row");
  if (d.rows() != p.rows() || d.cols() != 3) {
    throw py::value_error("directions must have shape (" + std::to_string(p.rows()) + ", 3), one per target, got (" +
                          std::to_string(d.rows()) + ", " + std::to_string(d.cols()) + ")");
  }
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    if (p.cols() != 3) throw py::value_error("targets with directions must have shape (N, 3)");
    Target t;
    t.position = p.row(i).transpose();
    t.direction = d.row(i).transpose();
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace

void bind_solver(py::module_& m) {
  PYBIND11_NUMPY_DTYPE(EpisodeRecord, accumulated_reward, best_reward, steps, epsilon, reached_goal, attempt);

  // --- results ---
  py::class_<SolveResult>(m, "SolveResult", "What a solve returns.")
      .def_readonly("status", &SolveResult::status)
      .def_readonly("q", &SolveResult::q, "Best joint values found [rad], shape (n_joints,).")
      .def_readonly("position", &SolveResult::position, "Tip position at q [m], shape (3,).")
      .def_readonly("target", &SolveResult::target, "Target [m], shape (3,).")
      .def_readonly("error", &SolveResult::error,
                    "|position - target| [m]; under sensor noise the estimate from the observations of q (their "
                    "mean, bias-corrected; docs/sensing.md).")
      .def_readonly("error_sd", &SolveResult::error_sd,
                    "Standard error of error [m]: sensor_noise / sqrt(observations_of_final); 0 if exact.")
      .def_readonly("observations_of_final", &SolveResult::observations_of_final,
                    "Observations of q behind position and error (1 when measurements are exact).")
      .def_readonly("lost_measurements", &SolveResult::lost_measurements,
                    "Sensor noise: fk calls that returned NaN and were retried (counted in fk_evaluations).")
      .def_readonly("reason", &SolveResult::reason,
                    "Why a noisy solve is not reached although it got close (empty otherwise).")
      .def_readonly("reached", &SolveResult::reached,
                    "error <= target_radius (and, for poses and directions, angle_error <= orientation_tolerance); "
                    "under sensor noise: confirmed by repeated observations at config.confidence.")
      .def_readonly("oriented", &SolveResult::oriented, "True if the target was a pose or a direction.")
      .def_readonly("angle_error", &SolveResult::angle_error,
                    "Pose and direction targets: the orientation error at q [rad]; 0 for positions.")
      .def_readonly("rotation", &SolveResult::rotation,
                    "Pose and direction targets: the tip's rotation at q, shape (3, 3); the identity for positions.")
      .def_readonly("episodes", &SolveResult::episodes, "Episodes run (to convergence when converged).")
      .def_readonly("actions", &SolveResult::actions, "Actions taken over all episodes.")
      .def_readonly("fk_evaluations", &SolveResult::fk_evaluations)
      .def_readonly("goal_hits", &SolveResult::goal_hits, "Episodes that ended in the goal.")
      .def_readonly("attempts", &SolveResult::attempts, "Attempts made (config.attempts is the most).")
      .def_readonly("joint_travel", &SolveResult::joint_travel,
                    "Sum over every motion of |dq|_1 [rad or m]: learning steps, returns to the best pose, "
                    "probes and finish steps.")
      .def_readonly("stages", &SolveResult::stages, "Learning stages run (1 in the paper's mode).")
      .def_readonly("target_distance", &SolveResult::target_distance,
                    "|target - first joint origin| [m].")
      .def_readonly("reach", &SolveResult::reach, "The robot's reach bound [m] (Robot.reach).")
      .def_readonly("seconds", &SolveResult::seconds, "Wall time of the solve [s].")
      .def_property_readonly(
          "history", [](const SolveResult& r) { return history_array(r.history); },
          "Per-episode record array with fields accumulated_reward, best_reward, steps, epsilon, reached_goal, attempt.")
      .def("__repr__", [](const SolveResult& r) { return "SolveResult(" + to_string(r, TextLayout::OneLine) + ")"; });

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
           [](const Solver& s, const py::object& target, uint64_t seed, const py::object& direction) {
             const Array a = to_array(target, "target");
             if (!oriented(a, direction, 2)) {
               const Eigen::VectorXd t = to_vector(target, "target");
               return run_interruptible<SolveResult>(
                   [&](const std::atomic<bool>* stop) { return s.solve(t, seed, stop); });
             }
             const Target t = one_target(target, direction);
             return run_interruptible<SolveResult>([&](const std::atomic<bool>* stop) { return s.solve(t, seed, stop); });
           },
           py::arg("target"), py::kw_only(), py::arg("seed") = 0, py::arg("direction") = py::none(),
           "Solve for target: a position [m], shape (3,) or (2,) for planar arms; a pose, shape (4, 4) (a\n"
           "homogeneous transform: reached within target_radius and orientation_tolerance); or a position\n"
           "with direction, shape (3,), a vector the robot's tool axis must point along (it may spin about\n"
           "it). Oriented targets need an arm with frames (Robot.has_orientation). The same seed gives the\n"
           "same result. The GIL is released; Ctrl-C stops the solve within 0.5 s and raises KeyboardInterrupt.")
      .def("solve_many",
           [](const Solver& s, const py::object& targets, uint64_t seed, int threads, const py::object& directions) {
             if (!oriented(to_array(targets, "targets"), directions, 3)) {
               const Eigen::MatrixXd t = to_matrix(targets, "targets");
               return run_interruptible<std::vector<SolveResult>>(
                   [&](const std::atomic<bool>* stop) { return s.solve_many(t, seed, threads, stop); });
             }
             const std::vector<Target> t = many_targets(targets, directions);
             return run_interruptible<std::vector<SolveResult>>(
                 [&](const std::atomic<bool>* stop) { return s.solve_many(t, seed, threads, stop); });
           },
           py::arg("targets"), py::kw_only(), py::arg("seed") = 0, py::arg("threads") = 0,
           py::arg("directions") = py::none(),
           "Solve each target, shape (N, 3) or (N, 2), poses (N, 4, 4), or positions (N, 3) with directions "
           "(N, 3), with seed + i, on workers(threads, N) threads "
           "(threads = 0: all cores; more than the cores are capped). Equal to solving them one by one. "
           "RuntimeError if a thread cannot be started.")
      .def("workers", &Solver::workers, py::arg("threads"), py::arg("n_targets"),
           "Threads solve_many uses: threads (0: all cores) capped at the cores and at n_targets (>= 1); 1 "
           "for a model that is not concurrent.")
      .def_property_readonly_static("cores", [](const py::object&) { return Solver::cores(); },
                                    "The cores as C++ sees them (std::thread::hardware_concurrency, at least 1).")
      .def_property_readonly("idle_learners", &Solver::idle_learners,
                             "Learners kept for the next solves (at most cores).")
      .def("solve_sequence",
           [](Solver& s, const py::object& targets, uint64_t seed, const py::object& directions) {
             s.check_not_inside_sequence("runs solve_sequence");  // here: the sequence runs on another thread
             if (!oriented(to_array(targets, "targets"), directions, 3)) {
               const Eigen::MatrixXd t = to_matrix(targets, "targets");
               return run_interruptible<std::vector<SolveResult>>(
                   [&](const std::atomic<bool>* stop) { return s.solve_sequence(t, seed, stop); });
             }
             const std::vector<Target> t = many_targets(targets, directions);
             return run_interruptible<std::vector<SolveResult>>(
                 [&](const std::atomic<bool>* stop) { return s.solve_sequence(t, seed, stop); });
           },
           py::arg("targets"), py::kw_only(), py::arg("seed") = 0, py::arg("directions") = py::none(),
           "Solve the targets, shape (N, 3) or (N, 2), in order as one arm would, carrying what was learnt "
           "from one target to the next (the pose, a memory of solved targets with their poses and Jacobian "
           "estimates, the learners). Target i uses seed + i. The experience persists across calls.")
      // The experience's readers wait for a running sequence without the GIL, which its fk needs.
      .def("forget", &Solver::forget, py::call_guard<py::gil_scoped_release>(),
           "Forget what solve_sequence has learnt.")
      .def("save", [](const Solver& s, const std::filesystem::path& path) { s.save(path.string()); },
           py::arg("path"), py::call_guard<py::gil_scoped_release>(),
           "Write the solver to a JSON file: its robot by content, its config and what solve_sequence has "
           "learnt (a robot from a Python function cannot be saved). An existing file is replaced at once "
           "(keeping its permissions), a symlink's target replaced, a device or FIFO written through; OSError "
           "(FileNotFoundError, PermissionError, ...) gives the system's reason.")
      .def_static("load",
                  [](const std::filesystem::path& path) {
                    while (true) {  // a signal (Ctrl-C) while open() waits on a FIFO: its handler runs
                      try {
                        py::gil_scoped_release release;
                        return Solver::load(path.string());
                      } catch (const FileError& e) {
                        if (e.error_number() != EINTR) throw;
                      }
                      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
                    }
                  },
                  py::arg("path"),
                  "The solver save() wrote; solve_sequence carries on exactly as it would have. Reads at most "
                  "max_file_bytes; ValueError names the file and the field that is wrong.")
      .def_property_readonly_static("max_file_bytes", [](const py::object&) { return Solver::kMaxFileBytes; },
                                    "The most bytes of a solver file that load reads.")
      .def_property_readonly("solved_targets",
                             [](const Solver& s) {
                               const Experience e = [&] {
                                 py::gil_scoped_release release;
                                 return s.experience();
                               }();
                               Eigen::MatrixX3d out(static_cast<Eigen::Index>(e.solved.size()), 3);
                               for (std::size_t i = 0; i < e.solved.size(); ++i)
                                 out.row(static_cast<Eigen::Index>(i)) = e.solved[i].target.transpose();
                               return out;
                             },
                             "The targets solve_sequence has reached so far [m], shape (N, 3).")
      .def_property_readonly("robot", &Solver::robot)
      .def_property_readonly("config", [](const Solver& s) { return s.config(); },
                             "A copy of the solver's config (the solver itself is immutable).")
      .def_property_readonly("tile_coder", &Solver::tile_coder, py::return_value_policy::reference_internal)
      .def_property_readonly("learner_bytes", &Solver::learner_bytes,
                             "Bytes of learner state (weights, trace slots) one solve allocates.")
      .def_property_readonly("setup_evaluations", &Solver::setup_evaluations,
                             "FK evaluations building the solver made: the tile coder's estimated ranges "
                             "(4097 when ranges = estimate and its solves can run learners), else 0. On an arm "
                             "that moves each is a motion: charge them to the targets they serve.")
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

}

}  // namespace marl_ik::bindings
