// Python bindings of marl_ik: names only. Validation lives in the C++ core;
// these files convert NumPy arrays (checking their shape by argument name),
// release the GIL around solves, and add docstrings and __repr__. One file per
// area: bind_robot.cpp, bind_config.cpp, bind_solver.cpp, bind_io.cpp, bind_model_ik.cpp,
// bind_pose.cpp, bind_noise.cpp.

#include <pybind11/pybind11.h>

#include "convert.hpp"
#include "marl_ik/agent.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/errors.hpp"
#include "marl_ik/solver.hpp"

namespace py = pybind11;
using namespace marl_ik;

PYBIND11_MODULE(_core, m) {
  m.doc() = "C++ core of marl_ik_cpp: model-free IK by multi-agent Sarsa(lambda).";
  m.attr("__version__") = MARL_IK_VERSION;

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileNotFoundError& e) {
      py::set_error(PyExc_FileNotFoundError, e.what());
    } catch (const IsADirectoryError& e) {
      py::set_error(PyExc_IsADirectoryError, e.what());
    } catch (const FileError& e) {
      // OSError(errno, message): Python picks the subclass of the errno (FileNotFoundError, ...).
      py::set_error(PyExc_OSError, py::make_tuple(e.error_number(), e.what()));
    }
  });

  // A non-finite tip from an arm's fk (errors.hpp): a ValueError; under sensor_noise > 0 a
  // solve retries it, and the peers do the same.
  py::register_exception<LostMeasurement>(m, "LostMeasurement", PyExc_ValueError)
      .attr("__doc__") = "A non-finite tip (NaN) from an arm's fk: the tracker lost the marker. A ValueError; "
                         "with SolverConfig.sensor_noise > 0 solves retry it and count it (lost_measurements).";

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

  bindings::bind_robot(m);
  bindings::bind_config(m);
  bindings::bind_solver(m);
  bindings::bind_io(m);  // after the classes it adds pickle support to
  bindings::bind_envs(m);
  bindings::bind_model_ik(m);
  bindings::bind_pose(m);
  bindings::bind_noise(m);

  m.def("status_name", [](Status s) { return to_string(s); }, py::arg("status"));
}
