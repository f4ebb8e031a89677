#pragma once
/// \file pose.hpp
/// Poses and orientations: the checks of what users give (4 x 4 homogeneous transforms,
/// rotation matrices, quaternions w x y z, directions), each throwing
/// std::invalid_argument that names the argument, and the errors between orientations
/// (rotation vector, angle between two axes), exact near 0 and near pi.
/// Conventions: a rotation R has the tip's axes as columns, in the base frame; a pose is
/// [R p; 0 0 0 1] with the position p [m]; a quaternion is (w, x, y, z), w the scalar part.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace marl_ik {

/// The largest |(R^T R - I)_ij| a rotation matrix may have [-]. Rotations computed in
/// double precision are orthonormal to about 1e-15; 1e-6 also passes matrices rounded
/// to float32 (about 1e-7) and refuses anything that scales or shears by a visible amount.
inline constexpr double kRotationTolerance = 1e-6;
/// The largest | |q| - 1 | a unit quaternion may have [-]: values printed with 4 decimals
/// (e.g. 0.7071) pass, (1, 1, 0, 0) does not. Quaternions within it are normalised.
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// `pose` as an isometry, unchanged, if it is a homogeneous transform: shape 4 x 4, finite,
/// last row (0, 0, 0, 1), top-left 3 x 3 a rotation (as check_rotation). Throws
/// std::invalid_argument naming `name` (and the entry, e.g. "target[1, 2]").
Eigen::Isometry3d check_pose(const Eigen::MatrixXd& pose, const std::string& name);
/// `rotation`, unchanged, if it is a rotation matrix: shape 3 x 3, finite, orthonormal within
/// kRotationTolerance and det > 0 (not a reflection). Throws std::invalid_argument naming `name`.
Eigen::Matrix3d check_rotation(const Eigen::MatrixXd& rotation, const std::string& name);
/// The unit vector along `direction` (size 3, finite, not of length 0). Throws
/// std::invalid_argument naming `name`.
Eigen::Vector3d check_direction(const Eigen::VectorXd& direction, const std::string& name);

/// The rotation matrix of the quaternion (w, x, y, z), size 4, finite, of norm within
/// kQuaternionNormTolerance of 1 (it is normalised first). Throws std::invalid_argument naming `name`.
Eigen::Matrix3d rotation_from_quaternion(const Eigen::VectorXd& wxyz, const std::string& name = "quaternion");
/// The unit quaternion (w, x, y, z) of a rotation (checked as check_rotation, naming `name`),
/// with w >= 0 (q and -q are the same rotation).
Eigen::Vector4d quaternion_from_rotation(const Eigen::MatrixXd& rotation, const std::string& name = "rotation");
/// The 4 x 4 pose of a position [m], size 3 (finite), and a quaternion (w, x, y, z) (as
/// rotation_from_quaternion). Throws std::invalid_argument naming `position` or `quaternion`.
Eigen::Matrix4d pose_from_quaternion(const Eigen::VectorXd& position, const Eigen::VectorXd& wxyz);

/// The rotation vector (axis times angle [rad], |w| in [0, pi]) of the rotation that takes
/// `current` to `target` in the base frame: exp([w]x) current = target, w = log(target current^T).
/// Rotations unchecked (pass checked ones). Computed through the quaternion, so it is exact
/// to rounding near 0 and near pi (at exactly pi the axis's sign is arbitrary).
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& current, const Eigen::Matrix3d& target);
/// The angle [rad] in [0, pi] between two non-zero directions (need not be unit):
/// atan2(|a x b|, a . b), exact to rounding near 0 and near pi (unlike acos of the dot product).
double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
/// The rotation vector [rad] of the shortest rotation that turns direction `current` onto
/// `target` (both non-zero, need not be unit): axis current x target, angle angle_between.
/// At an angle of exactly pi every axis normal to `current` is shortest: it takes the one
/// normal to `current` and to the base axis least aligned with it.
Eigen::Vector3d direction_error(const Eigen::Vector3d& current, const Eigen::Vector3d& target);

}  // namespace marl_ik
