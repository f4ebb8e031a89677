// Robot: the factories of every arm kind and the read-only description.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

#include <optional>

#include "convert.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik::bindings {

namespace {

/// A Python callable owned from C++: dropped with the GIL held, whichever thread
/// releases the last reference to the model.
struct PyCallable {
  py::object fn;
  explicit PyCallable(py::object f) : fn(std::move(f)) {}
  PyCallable(const PyCallable&) = delete;
  PyCallable& operator=(const PyCallable&) = delete;
  ~PyCallable() {
    if (!Py_IsInitialized()) {
      fn.release();  // the interpreter is gone: nothing left to free
      return;
    }
    py::gil_scoped_acquire gil;
    fn = py::object();
  }
};

std::string callable_name(const py::handle& fn) {
  for (const char* attr : {"__name__", "__qualname__"}) {
    if (py::hasattr(fn, attr)) return py::str(fn.attr(attr));
  }
  return py::str(py::type::of(fn).attr("__name__"));
}

/// fk's return as a float64 array in `a`; false if it is not an array of real numbers:
/// strings ("0.1"), bools and complex numbers are refused rather than cast.
bool real_array(const py::object& out, Array& a) {
  py::array raw;
  try {
    raw = py::array::ensure(out);
  } catch (const py::error_already_set&) {
  }
  if (!raw) return false;
  const char kind = raw.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') return false;
  a = Array::ensure(raw);
  return static_cast<bool>(a);
}

std::string returned(const py::object& out) {
  py::array raw;
  try {
    raw = py::array::ensure(out);
  } catch (const py::error_already_set&) {
  }
  const std::string dtype = raw ? " (dtype " + std::string(py::str(raw.dtype())) + ")" : "";
  return std::string(py::str(py::repr(out))) + dtype;
}

/// The C++ side of Robot.from_function's fk: takes the GIL around the call only
/// (the solve runs without it), passes q as a fresh float64 array, and turns the
/// return into a vector; FunctionModel checks its size and values.
struct PythonFk {
  std::shared_ptr<PyCallable> holder;
  std::string name;

  Eigen::VectorXd operator()(const Eigen::VectorXd& q) const {
    py::gil_scoped_acquire gil;
    py::array_t<double> qa(q.size());
    std::copy(q.data(), q.data() + q.size(), qa.mutable_data());
    const py::object out = holder->fn(qa);  // a Python exception propagates as error_already_set
    Array a;
    if (!real_array(out, a) || a.ndim() != 1) {
      throw std::invalid_argument("fk function '" + name + "' must return an array of 2 or 3 numbers (the tip "
                                  "position [m], real: no strings, bools or complex numbers), got " + returned(out));
    }
    return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
  }
};

/// The C++ side of Robot.from_function(..., returns="pose")'s fk: as PythonFk, but the
/// return is a 2-D array, the tip frame; FunctionModel checks its shape and entries.
struct PythonPoseFk {
  std::shared_ptr<PyCallable> holder;
  std::string name, robot;

  Eigen::MatrixXd operator()(const Eigen::VectorXd& q) const {
    py::gil_scoped_acquire gil;
    py::array_t<double> qa(q.size());
    std::copy(q.data(), q.data() + q.size(), qa.mutable_data());
    const py::object out = holder->fn(qa);
    Array a;
    if (!real_array(out, a) || a.ndim() != 2) {
      throw std::invalid_argument("fk function '" + name + "' of robot '" + robot + "' must return the 4 x 4 tip "
                                  "frame (returns='pose'), got " + returned(out) + "; its entries real numbers");
    }
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    return Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
  }
};

py::dict continuum_dict(const ContinuumParams& p) {
  return py::dict(py::arg("sections") = p.sections, py::arg("section_length") = p.section_length,
                  py::arg("lengths") = p.lengths, py::arg("actuation") = to_string(p.actuation),
                  py::arg("bend_max") = p.bend_max, py::arg("tendon_radius") = p.tendon_radius,
                  py::arg("stretch") = p.stretch, py::arg("name") = p.name, py::arg("length_scale") = p.length_scale,
                  py::arg("phi_offset") = p.phi_offset);
}

}  // namespace

void bind_robot(py::module_& m) {
  py::class_<Robot>(m, "Robot",
                    "An immutable arm: a forward model (KDL chain, ...), limits, rest pose, locked joints.")
      .def_static("planar", &Robot::planar, py::kw_only(), py::arg("n_joints") = 6, py::arg("length") = 1.0,
                  "Planar arm in the x-y plane: n_joints equal links of total length [m], joints in [-pi, pi].")
      .def_static("baxter_left_arm", &Robot::baxter_left_arm,
                  "The shipped Baxter left arm, base -> left_gripper, rest = neutral pose, left_w2 locked.")
      .def_static(
          "from_urdf",
          [](const std::filesystem::path& path, const std::string& base_link, const std::string& tip_link) {
            return Robot::from_urdf(path.string(), base_link, tip_link);
          },
          py::arg("path"), py::kw_only(), py::arg("base_link"), py::arg("tip_link"),
          "Chain base_link -> tip_link of a URDF file (str or os.PathLike); limits from the file. A <mimic> "
          "joint follows its leader and is not one of the robot's joints.")
      .def_static("from_urdf_string", &Robot::from_urdf_string, py::arg("xml"), py::kw_only(),
                  py::arg("base_link"), py::arg("tip_link"), py::arg("source") = "<urdf string>",
                  "Same as from_urdf, from URDF text.")
      .def_static("baxter_left_arm_urdf", &Robot::baxter_left_arm_urdf, "The shipped Baxter left arm URDF text.")
      .def_static(
          "continuum",
          [](int sections, double section_length, const std::string& actuation, double bend_max,
             double tendon_radius, double stretch, const std::optional<std::vector<double>>& lengths,
             const std::string& name, const std::optional<std::vector<double>>& length_scale,
             const std::optional<std::vector<double>>& phi_offset) {
            ContinuumParams p;
            p.sections = sections;
            p.section_length = section_length;
            p.actuation = parse_continuum_actuation(actuation);
            p.bend_max = bend_max;
            p.tendon_radius = tendon_radius;
            p.stretch = stretch;
            p.lengths = lengths.value_or(std::vector<double>{});
            p.name = name;
            p.length_scale = length_scale.value_or(std::vector<double>{});
            p.phi_offset = phi_offset.value_or(std::vector<double>{});
            return Robot::continuum(p);
          },
          py::kw_only(), py::arg("sections") = 3, py::arg("section_length") = 0.04, py::arg("actuation") = "bend",
          py::arg("bend_max") = M_PI / 2, py::arg("tendon_radius") = 0.01, py::arg("stretch") = 0.2,
          py::arg("lengths") = py::none(), py::arg("name") = "", py::arg("length_scale") = py::none(),
          py::arg("phi_offset") = py::none(),
          "Constant-curvature continuum arm (Webster & Jones 2010), base at the origin along +z.\n"
          "actuation='bend': per section (theta in [0, bend_max], phi in [-pi, pi]) [rad];\n"
          "actuation='tendons': per section three tendon lengths [m] at tendon_radius [m] from the axis, in\n"
          "section_length x [1 - stretch, 1 + stretch]. lengths: per-section lengths [m] instead of\n"
          "section_length. length_scale, phi_offset: per section, the arc scaled (same bend) and the bending plane\n"
          "turned by phi_offset [rad] (calibration errors; perturbed_robot sets them). See docs/arms.md.")
      .def_static("continuum_preset",
                  [](const std::string& preset) { return Robot::continuum(ContinuumParams::preset(preset)); },
                  py::arg("preset"),
                  "A named continuum arm: 'stiff_flop' (3 x 50 mm, 9 chamber lengths), '2x40' or '3x40' "
                  "(40 mm sections, theta in [0, pi/2]).")
      .def_static(
          "from_function",
          [](const py::object& fk, const py::object& lower, const py::object& upper, const py::object& rest,
             const std::optional<std::vector<std::string>>& names, std::optional<int> dims_given,
             const py::object& origin,
             const std::optional<double>& reach, const std::optional<std::string>& name,
             const std::optional<int>& dim, const std::string& returns) {
            const FunctionReturns kind = parse_function_returns(returns);
            if (!PyCallable_Check(fk.ptr())) {
              throw py::type_error("fk must be callable (q -> tip position), got " +
                                   std::string(py::str(py::type::of(fk).attr("__name__"))));
            }
            ArmDescription arm;
            arm.lower = to_vector(lower, "lower");
            arm.upper = to_vector(upper, "upper");
            if (!rest.is_none()) arm.rest = to_vector(rest, "rest");
            if (!origin.is_none()) {
              const Eigen::VectorXd o = to_vector(origin, "origin");
              if (o.size() != 3) throw py::value_error("origin must have size 3, got " + std::to_string(o.size()));
              arm.origin = Eigen::Vector3d(o);
            }
            arm.reach = reach;
            const auto n = static_cast<int>(arm.lower.size());
            if (names) {
              arm.joint_names = *names;
            } else {
              for (int i = 0; i < n; ++i) arm.joint_names.push_back("q" + std::to_string(i));
            }
            const std::string fn_name = callable_name(fk);
            if (dim && dims_given && *dim != *dims_given) {
              throw py::value_error("dim and dims name the same setting; got dim = " + std::to_string(*dim) +
                                    " and dims = " + std::to_string(*dims_given));
            }
            const int dims = dims_given ? *dims_given : dim.value_or(3);
            arm.dims = dims;
            arm.name = name.value_or(fn_name);
            if (kind == FunctionReturns::Pose) {
              if (dims != 3) {
                throw py::value_error("returns='pose' needs dims = 3 (a 4 x 4 frame is 3-D), got dims = " +
                                      std::to_string(dims));
              }
              auto model = FunctionModel::returning_pose(
                  n, PythonPoseFk{std::make_shared<PyCallable>(fk), fn_name, arm.name}, fn_name, arm.name);
              return Robot::from_model(std::move(model), std::move(arm));
            }
            auto model = std::make_shared<FunctionModel>(
                n, PythonFk{std::make_shared<PyCallable>(fk), fn_name}, dims, fn_name);
            return Robot::from_model(std::move(model), std::move(arm));
          },
          py::arg("fk"), py::arg("lower"), py::arg("upper"), py::kw_only(), py::arg("rest") = py::none(),
          py::arg("names") = py::none(), py::arg("dims") = py::none(), py::arg("origin") = py::none(),
          py::arg("reach") = py::none(), py::arg("name") = py::none(), py::arg("dim") = py::none(),
          py::arg("returns") = "position",
          "An arm whose forward kinematics is a Python callable fk(q) -> tip [m], shape (3,) (or (2,) when\n"
          "dims = 2; default 3; dim is another name for dims, and both must agree); fk must return real numbers\n"
          "(strings, bools and complex numbers are refused), each within 1e6 m; q is a float64 array of shape (n_joints,) with\n"
          "n_joints = len(lower). fk may run a simulator or move real hardware. Solves call it with the\n"
          "GIL held only around the call; its exceptions end the solve and reach the caller. Solves on it\n"
          "run one at a time (concurrent is False), also in solve_many. Without origin / reach they are\n"
          "estimated from 1025 fk calls (rest pose + 1024 uniform samples: bounding-box centre, 1.1 x the\n"
          "farthest tip); pass them for hardware. names default to q0, q1, ...; rest to 0 where the\n"
          "limits allow, else mid-range.\n"
          "returns='pose': fk(q) returns the 4 x 4 tip frame [R p; 0 0 0 1] (p [m]) instead, checked on\n"
          "every call (4 x 4, finite, last row 0 0 0 1, R orthonormal within 1e-6 and det +1; a ValueError\n"
          "names the function and the robot); the robot then has_orientation and fk_pose. Needs dims = 3.")
      .def_property_readonly("continuum_params",
                             [](const Robot& r) -> py::object {
                               const ContinuumParams* p = continuum_params(r);
                               return p ? py::object(continuum_dict(*p)) : py::none();
                             },
                             "The parameters of a continuum arm (the keywords of Robot.continuum), else None.")
      .def_property_readonly("function",
                             [](const Robot& r) -> py::object {
                               const FunctionModel* f = function_model(r);
                               if (!f) return py::none();
                               if (const PythonFk* py_fk = f->function().target<PythonFk>()) return py_fk->holder->fn;
                               if (const auto* pose_fk = f->pose_function().target<PythonPoseFk>()) {
                                 return pose_fk->holder->fn;
                               }
                               return py::none();
                             },
                             "The fk callable given to Robot.from_function, else None.")
      .def("fk", [](const Robot& r, const py::object& q) { return r.fk(to_vector(q, "q")); }, py::arg("q"),
           "Tip position [m] in the base frame, shape (3,), for joint values q, shape (n_joints,).")
      .def("fk_pose", [](const Robot& r, const py::object& q) { return r.fk_pose(to_vector(q, "q")); }, py::arg("q"),
           "Tip frame in the base frame, shape (4, 4): [R p; 0 0 0 1], R the tip's axes as columns, p [m] = fk(q),\n"
           "for joint values q, shape (n_joints,). ValueError naming the robot if it has no orientation\n"
           "(has_orientation is False: a from_function arm returning positions).")
      .def("with_tool_axis",
           [](const Robot& r, const py::object& axis) { return r.with_tool_axis(to_vector(axis, "tool_axis")); },
           py::arg("tool_axis"),
           "Copy with another tool axis, shape (3,), in the tip frame (finite, not of length 0; normalised).")
      .def("points",
           [](const Robot& r, const py::object& q, int per_section) {
             return Eigen::MatrixX3d(r.points(to_vector(q, "q"), per_section).transpose());
           },
           py::arg("q"), py::kw_only(), py::arg("per_section") = 1,
           "The arm's shape at q [m], shape (K, 3): the base, every joint origin or section end (per_section > 1 "
           "adds points along curved sections), the tip last.")
      .def("with_rest", [](const Robot& r, const py::object& q) { return r.with_rest(to_vector(q, "rest")); },
           py::arg("rest"), "Copy with another rest pose, shape (n_joints,).")
      .def("with_locked", &Robot::with_locked, py::arg("joint_names"),
           "Copy in which the named joints are locked at their rest value (all others free).")
      .def("with_limits",
           [](const Robot& r, const py::object& lo, const py::object& hi) {
             return r.with_limits(to_vector(lo, "lower"), to_vector(hi, "upper"));
           },
           py::arg("lower"), py::arg("upper"), "Copy with other joint limits, each shape (n_joints,).")
      .def_property_readonly("n_joints", &Robot::n_joints, "Actuators (locked included).")
      .def_property_readonly("n_active", &Robot::n_active, "Unlocked joints: one learning agent each.")
      .def_property_readonly("joint_names", &Robot::joint_names, "Joint (actuator) names.")
      .def_property_readonly("lower", &Robot::lower, "Lower joint limits [rad or m], shape (n_joints,).")
      .def_property_readonly("upper", &Robot::upper, "Upper joint limits [rad or m], shape (n_joints,).")
      .def_property_readonly("rest", &Robot::rest, "Rest pose [rad or m], shape (n_joints,).")
      .def_property_readonly("locked", &Robot::locked, "Locked flag per joint.")
      .def_property_readonly("locked_joints",
                             [](const Robot& r) {
                               std::vector<std::string> out;
                               for (int i = 0; i < r.n_joints(); ++i)
                                 if (r.locked()[i]) out.push_back(r.joint_names()[i]);
                               return out;
                             }, "Names of the locked joints.")
      .def_property_readonly("active_joints", &Robot::active_joints, "Indices of the unlocked joints.")
      .def_property_readonly("dims", &Robot::dims, "Task-space dimension: 2 (x-y plane) or 3.")
      .def_property_readonly("is_planar", &Robot::is_planar, "dims == 2.")
      .def_property_readonly("origin", &Robot::origin,
                             "Centre [m] of the tile coding and of the reach bound, shape (3,) (KDL chains: the "
                             "first movable joint's origin).")
      .def_property_readonly("reach", &Robot::reach, "Bound on the distance [m] from origin to the tip.")
      .def_property_readonly("reach_estimated", &Robot::reach_estimated,
                             "True if origin and reach were estimated from FK samples, not proven.")
      .def_property_readonly("setup_evaluations", &Robot::setup_evaluations,
                             "FK evaluations building the robot made: 1025 for an estimated origin or reach "
                             "(a function arm without them), else 0.")
      .def_property_readonly("base_link", &Robot::base_link)
      .def_property_readonly("tip_link", &Robot::tip_link)
      .def_property_readonly("name", &Robot::name)
      .def_property_readonly("model_kind", [](const Robot& r) { return r.model().kind(); },
                             "The forward model: 'kdl_chain', 'continuum' or 'function'.")
      .def_property_readonly("has_orientation", &Robot::has_orientation,
                             "True if fk_pose gives the tip frame: KDL chains, continuum arms, from_function arms "
                             "with returns='pose'.")
      .def_property_readonly("tool_axis", &Robot::tool_axis,
                             "The tool's pointing axis in the tip frame, unit, shape (3,) (default +z): what a "
                             "direction target points. Not part of the fingerprint.")
      .def_property_readonly("concurrent", &Robot::concurrent,
                             "False if solves on this robot run one at a time (e.g. a Python function).")
      .def_property_readonly("fingerprint", &Robot::fingerprint,
                             "16 hex digits identifying the model content, limits, rest and locks ('' for a "
                             "function).")
      .def("__repr__", [](const Robot& r) {
        return "Robot(name='" + r.name() + "', kind='" + r.model().kind() + "', n_joints=" +
               std::to_string(r.n_joints()) + ", n_active=" + std::to_string(r.n_active()) + ", base_link='" +
               r.base_link() + "', tip_link='" + r.tip_link() + "')";
      });
}

}  // namespace marl_ik::bindings
