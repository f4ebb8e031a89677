// The model-based reference solvers (model_ik.hpp) and the perturbed arms (perturbation.hpp).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sstream>

#include "convert.hpp"
#include "marl_ik/model_ik.hpp"
#include "marl_ik/perturbation.hpp"

namespace marl_ik::bindings {

namespace {

Eigen::VectorXd start_of(const py::object& start) {
  return start.is_none() ? Eigen::VectorXd() : to_vector(start, "start");
}

std::string repr(const ModelIkResult& r) {
  std::ostringstream out;
  out.precision(4);
  out << "ModelIkResult(status=" << to_string(r.status) << ", error=" << r.error << ", iterations=" << r.iterations
      << ", starts=" << r.starts << ", model_evaluations=" << r.model_evaluations
      << ", observations=" << r.observations << ", joint_travel=" << r.joint_travel << ")";
  return out.str();
}

}  // namespace

void bind_model_ik(py::module_& m) {
  py::enum_<ModelIkStatus>(m, "ModelIkStatus", "How a model-based solve ended.")
      .value("converged", ModelIkStatus::Converged,
             "on the model within tolerance (model_ik_corrected: the observed tip within radius)")
      .value("not_converged", ModelIkStatus::NotConverged, "every start ended farther, or the corrections stopped");

  py::class_<ModelIkSettings>(m, "ModelIkSettings", "Settings of the model-based solvers (model_ik.hpp).")
      .def(py::init([](double tolerance, int max_iterations, int restarts, std::uint64_t seed, double damping,
                       double fd_step, double max_step) {
             ModelIkSettings s{tolerance, max_iterations, restarts, seed, damping, fd_step, max_step};
             s.validate();
             return s;
           }),
           py::kw_only(), py::arg("tolerance") = 1e-5, py::arg("max_iterations") = 500, py::arg("restarts") = 20,
           py::arg("seed") = 0, py::arg("damping") = 1e-4, py::arg("fd_step") = 1e-6, py::arg("max_step") = 0.2,
           "tolerance [m] on the model; max_iterations per start; restarts: random starts after the first "
           "(seeded by seed); damping (relative), fd_step [rad or m] and max_step [rad or m] of the "
           "damped least-squares steps. Raises ValueError naming a field out of range.")
      .def_readwrite("tolerance", &ModelIkSettings::tolerance, "[m] goal on the model")
      .def_readwrite("max_iterations", &ModelIkSettings::max_iterations)
      .def_readwrite("restarts", &ModelIkSettings::restarts, "random starts after the first")
      .def_readwrite("seed", &ModelIkSettings::seed, "of the random starts")
      .def_readwrite("damping", &ModelIkSettings::damping, "first relative damping of the least-squares steps")
      .def_readwrite("fd_step", &ModelIkSettings::fd_step, "[rad or m] central-difference step of the Jacobian")
      .def_readwrite("max_step", &ModelIkSettings::max_step, "[rad or m] largest change of one joint per step")
      .def("validate", &ModelIkSettings::validate)
      .def("__repr__", [](const ModelIkSettings& s) {
        std::ostringstream out;
        out.precision(17);
        out << "ModelIkSettings(tolerance=" << s.tolerance << ", max_iterations=" << s.max_iterations
            << ", restarts=" << s.restarts << ", seed=" << s.seed << ", damping=" << s.damping
            << ", fd_step=" << s.fd_step << ", max_step=" << s.max_step << ")";
        return out.str();
      })
      .def("to_dict", [](const ModelIkSettings& s) {
        return py::dict(py::arg("tolerance") = s.tolerance, py::arg("max_iterations") = s.max_iterations,
                        py::arg("restarts") = s.restarts, py::arg("seed") = s.seed, py::arg("damping") = s.damping,
                        py::arg("fd_step") = s.fd_step, py::arg("max_step") = s.max_step);
      });

  py::class_<CorrectionSettings>(m, "CorrectionSettings", "Settings of model_ik_corrected's steps on the real arm.")
      .def(py::init([](double radius, int max_observations, int patience) {
             CorrectionSettings c{radius, max_observations, patience};
             c.validate();
             return c;
           }),
           py::kw_only(), py::arg("radius") = 0.001, py::arg("max_observations") = 100, py::arg("patience") = 6,
           "radius [m]: stop when the observed tip is within it; max_observations of the real arm; patience: "
           "observations without a new best before it stops. Raises ValueError naming a field out of range.")
      .def_readwrite("radius", &CorrectionSettings::radius, "[m]")
      .def_readwrite("max_observations", &CorrectionSettings::max_observations)
      .def_readwrite("patience", &CorrectionSettings::patience)
      .def("validate", &CorrectionSettings::validate)
      .def("__repr__", [](const CorrectionSettings& c) {
        std::ostringstream out;
        out.precision(17);
        out << "CorrectionSettings(radius=" << c.radius << ", max_observations=" << c.max_observations
            << ", patience=" << c.patience << ")";
        return out.str();
      })
      .def("to_dict", [](const CorrectionSettings& c) {
        return py::dict(py::arg("radius") = c.radius, py::arg("max_observations") = c.max_observations,
                        py::arg("patience") = c.patience);
      });

  py::class_<ModelIkResult>(m, "ModelIkResult", "What a model-based solve returns.")
      .def_readonly("status", &ModelIkResult::status)
      .def_readonly("q", &ModelIkResult::q, "[rad or m], shape (n_joints,), within the limits.")
      .def_readonly("position", &ModelIkResult::position,
                    "Tip at q [m], shape (3,): on the model (model_ik_corrected: observed on the arm).")
      .def_readonly("error", &ModelIkResult::error, "|position - target| [m].")
      .def_readonly("iterations", &ModelIkResult::iterations)
      .def_readonly("starts", &ModelIkResult::starts)
      .def_readonly("model_evaluations", &ModelIkResult::model_evaluations,
                    "FK evaluations of the model, Jacobians included.")
      .def_readonly("observations", &ModelIkResult::observations,
                    "Tip observations of the real arm (model_ik_corrected; else 0).")
      .def_readonly("corrections", &ModelIkResult::corrections, "Corrected steps on the real arm.")
      .def_readonly("joint_travel", &ModelIkResult::joint_travel,
                    "Sum of |dq|_1 over the arm's motions from the start pose [rad or m].")
      .def_readonly("seconds", &ModelIkResult::seconds, "Wall time [s].")
      .def("__repr__", &repr);

  using Solve = ModelIkResult (*)(const Robot&, const Eigen::VectorXd&, const ModelIkSettings&, const Eigen::VectorXd&);
  const auto bind_solve = [&m](const char* name, Solve solve, const std::string& doc) {
    m.def(
        name,
        [solve](const Robot& model, const py::object& target, const ModelIkSettings& settings,
                const py::object& start) {
          const Eigen::VectorXd t = to_vector(target, "target"), q0 = start_of(start);
          py::gil_scoped_release release;
          return solve(model, t, settings, q0);
        },
        py::arg("model"), py::arg("target"), py::arg_v("settings", ModelIkSettings{}, "ModelIkSettings()"),
        py::kw_only(), py::arg("start") = py::none(),
        (doc + "; target [m], shape (3,) (or (2,) for a planar arm); start: shape (n_joints,), default rest.")
            .c_str());
  };
  bind_solve("kdl_lma_solve", &kdl_lma_solve,
             "KDL's LMA (position only) on a KDL-chain model, the answer clipped to the limits");
  bind_solve("dls_solve", &dls_solve,
             "Damped least squares within the limits, with a central-difference Jacobian of the model (any model; "
             "the continuum arm's solver)");
  bind_solve("model_ik_solve", &model_ik_solve, "kdl_lma_solve on a KDL chain without mimic joints, else dls_solve");
  m.def(
      "model_ik_corrected",
      [](const Robot& model, const Robot& arm, const py::object& target, const ModelIkSettings& settings,
         const CorrectionSettings& correction) {
        const Eigen::VectorXd t = to_vector(target, "target");
        py::gil_scoped_release release;
        return model_ik_corrected(model, arm, t, settings, correction);
      },
      py::arg("model"), py::arg("arm"), py::arg("target"),
      py::arg_v("settings", ModelIkSettings{}, "ModelIkSettings()"),
      py::arg_v("correction", CorrectionSettings{}, "CorrectionSettings()"),
      "model_ik_solve on `model`, then steps on `arm` (the real one: observed, never modelled) with the model's "
      "Jacobian and the observed error until the tip is within correction.radius; returns the best observed pose "
      "(observations: the arm's samples; joint_travel: its motion from rest).");
  m.def("perturbed_robot", &perturbed_robot, py::arg("nominal"), py::arg("perturbation"), py::arg("seed"),
        "A 'true' arm: `nominal` with its geometry off by the relative error `perturbation` (lengths x (1 + e u), "
        "axes tilted, zero offsets and bending-plane offsets of e u rad, u uniform in [-1, 1) from `seed`); the same "
        "names, limits, rest, locks and tool axis. KDL chains and continuum arms; see perturbation.hpp.");
}

}  // namespace marl_ik::bindings
