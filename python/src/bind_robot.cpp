// Robot: the factories of every arm kind and the read-only description.

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

#include "convert.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik::bindings {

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
      .def("fk", [](const Robot& r, const py::object& q) { return r.fk(to_vector(q, "q")); }, py::arg("q"),
           "Tip position [m] in the base frame, shape (3,), for joint values q, shape (n_joints,).")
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
      .def_property_readonly("base_link", &Robot::base_link)
      .def_property_readonly("tip_link", &Robot::tip_link)
      .def_property_readonly("name", &Robot::name)
      .def_property_readonly("model_kind", [](const Robot& r) { return r.model().kind(); },
                             "The forward model: 'kdl_chain', 'continuum' or 'function'.")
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
