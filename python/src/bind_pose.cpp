// Poses and orientations (pose.hpp): the checks and conversions users need for pose
// targets, and the orientation errors. Names and conversions only: the checks are the core's.

#include <pybind11/eigen.h>

#include "convert.hpp"
#include "marl_ik/pose.hpp"

namespace marl_ik::bindings {

namespace {

constexpr const char* kPoseRows = "4 rows of 4 numbers (a 4 x 4 homogeneous transform)";
constexpr const char* kRotationRows = "3 rows of 3 numbers (a 3 x 3 rotation matrix)";

Eigen::Matrix3d rotation_arg(const py::object& obj, const char* name) {
  return check_rotation(to_matrix(obj, name, kRotationRows), name);
}

}  // namespace

void bind_pose(py::module_& m) {
  m.def(
      "check_pose",
      [](const py::object& pose, const std::string& name) {
        return Eigen::Matrix4d(check_pose(to_matrix(pose, name.c_str(), kPoseRows), name).matrix());
      },
      py::arg("pose"), py::kw_only(), py::arg("name") = "pose",
      "The pose, shape (4, 4), unchanged, if it is a homogeneous transform [R p; 0 0 0 1]: finite, last row\n"
      "(0, 0, 0, 1), R orthonormal within 1e-6 with det +1. ValueError naming `name` (and the entry) otherwise.");
  m.def(
      "check_rotation",
      [](const py::object& rotation, const std::string& name) {
        return check_rotation(to_matrix(rotation, name.c_str(), kRotationRows), name);
      },
      py::arg("rotation"), py::kw_only(), py::arg("name") = "rotation",
      "The rotation, shape (3, 3), unchanged, if it is one: finite, orthonormal within 1e-6, det +1.\n"
      "ValueError naming `name` otherwise.");
  m.def(
      "check_direction",
      [](const py::object& direction, const std::string& name) {
        return check_direction(to_vector(direction, name.c_str()), name);
      },
      py::arg("direction"), py::kw_only(), py::arg("name") = "direction",
      "The unit vector along direction, shape (3,). ValueError naming `name` for another size, a NaN or\n"
      "infinity, or length 0.");
  m.def(
      "rotation_from_quaternion",
      [](const py::object& quaternion) { return rotation_from_quaternion(to_vector(quaternion, "quaternion")); },
      py::arg("quaternion"),
      "The rotation matrix, shape (3, 3), of the quaternion (w, x, y, z): its norm must be within 1e-3 of 1\n"
      "(it is normalised); ValueError naming `quaternion` otherwise.");
  m.def(
      "quaternion_from_rotation",
      [](const py::object& rotation) {
        return quaternion_from_rotation(to_matrix(rotation, "rotation", kRotationRows));
      },
      py::arg("rotation"),
      "The unit quaternion (w, x, y, z), shape (4,), w >= 0, of a rotation matrix (checked as check_rotation).");
  m.def(
      "pose_from_quaternion",
      [](const py::object& position, const py::object& quaternion) {
        return pose_from_quaternion(to_vector(position, "position"), to_vector(quaternion, "quaternion"));
      },
      py::arg("position"), py::arg("quaternion"),
      "The 4 x 4 pose of a position [m], shape (3,), and a quaternion (w, x, y, z) (as rotation_from_quaternion).");
  m.def(
      "rotation_error",
      [](const py::object& current, const py::object& target) {
        return rotation_error(rotation_arg(current, "current"), rotation_arg(target, "target"));
      },
      py::arg("current"), py::arg("target"),
      "The rotation vector [rad], shape (3,), axis times angle (angle in [0, pi]), of the rotation that takes\n"
      "`current` to `target` in the base frame: expm([w]x) @ current = target. Both rotations (3, 3), checked.\n"
      "Exact to rounding near 0 and near pi. Its norm is the angle between the two orientations.");
  m.def(
      "angle_between",
      [](const py::object& a, const py::object& b) {
        return angle_between(check_direction(to_vector(a, "a"), "a"), check_direction(to_vector(b, "b"), "b"));
      },
      py::arg("a"), py::arg("b"),
      "The angle [rad] in [0, pi] between two directions, shape (3,), not of length 0 (e.g. a tool axis and a\n"
      "target direction): atan2(|a x b|, a . b), exact near 0 and near pi.");
  m.def(
      "direction_error",
      [](const py::object& current, const py::object& target) {
        return direction_error(check_direction(to_vector(current, "current"), "current"),
                               check_direction(to_vector(target, "target"), "target"));
      },
      py::arg("current"), py::arg("target"),
      "The rotation vector [rad], shape (3,), of the shortest rotation turning direction `current` onto\n"
      "`target` (both shape (3,), not of length 0): axis current x target, norm angle_between.");
}

}  // namespace marl_ik::bindings
