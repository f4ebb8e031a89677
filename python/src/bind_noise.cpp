// Measuring the sensor noise (noise_estimate.hpp): the helper that tells a user what to set
// SolverConfig.sensor_noise to. Names and conversions only: the checks are the core's.

#include <pybind11/eigen.h>

#include <sstream>

#include "convert.hpp"
#include "marl_ik/noise_estimate.hpp"

namespace marl_ik::bindings {

void bind_noise(py::module_& m) {
  py::class_<NoiseEstimate>(m, "NoiseEstimate",
                            "The noise of a tip sensor measured at one pose (estimate_sensor_noise).")
      .def_readonly("sigma", &NoiseEstimate::sigma,
                    "[m] pooled per-coordinate standard deviation: what SolverConfig.sensor_noise takes")
      .def_readonly("sigma_low", &NoiseEstimate::sigma_low, "[m] lower end of its confidence interval (chi-square)")
      .def_readonly("sigma_high", &NoiseEstimate::sigma_high, "[m] upper end of its confidence interval")
      .def_readonly("confidence", &NoiseEstimate::confidence, "of [sigma_low, sigma_high]")
      .def_readonly("observations", &NoiseEstimate::observations, "observations kept (finite, not outliers)")
      .def_readonly("lost", &NoiseEstimate::lost, "observations lost: fk gave a non-finite tip")
      .def_readonly("outliers", &NoiseEstimate::outliers,
                    "finite observations dropped: beyond 5 robust sigmas of the median (glitches)")
      .def_readonly("dims", &NoiseEstimate::dims, "coordinates measured: 2 for a planar arm, else 3")
      .def_readonly("mean", &NoiseEstimate::mean, "[m] mean tip of the kept observations, shape (3,)")
      .def("__repr__", [](const NoiseEstimate& e) {
        std::ostringstream out;
        out.precision(4);
        out << "NoiseEstimate(sigma=" << e.sigma << " m, interval=[" << e.sigma_low << ", " << e.sigma_high
            << "] at " << e.confidence << ", observations=" << e.observations << ", lost=" << e.lost
            << ", outliers=" << e.outliers << ")";
        return out.str();
      });
  m.def(
      "estimate_sensor_noise",
      [](const Robot& robot, const py::object& q, int n, double confidence) {
        const Eigen::VectorXd at = q.is_none() ? Eigen::VectorXd(robot.rest()) : to_vector(q, "q");
        py::gil_scoped_release release;  // a Python fk takes the GIL around each call
        return estimate_sensor_noise(robot, at, n, confidence);
      },
      py::arg("robot"), py::arg("q") = py::none(), py::arg("n") = 30, py::arg("confidence") = 0.95,
      "Measures the tip sensor's noise: n >= 2 observations of the tip at joint values q, shape (n_joints,)\n"
      "(None: the rest pose), the arm held still (n fk calls). Observations farther than 5 robust sigmas\n"
      "(1.4826 x the median absolute deviation) from the componentwise median are dropped as outliers,\n"
      "non-finite ones counted as lost; sigma [m] is the pooled per-coordinate standard deviation of the\n"
      "rest, with its chi-square interval at `confidence`. Use it as\n"
      "SolverConfig.for_robot(robot).replace(sensor_noise=estimate_sensor_noise(robot).sigma).\n"
      "ValueError naming the argument: n < 2, q of the wrong shape or outside the limits, or the robot\n"
      "when its fk gives fewer than 2 finite tips (docs/sensing.md).");
}

}  // namespace marl_ik::bindings
