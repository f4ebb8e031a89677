#include "marl_ik/pose.hpp"

#include <cmath>
#include <sstream>

#include "validation.hpp"

namespace marl_ik {

using detail::fail;

namespace {

/// Entry (i, j) of `m` must be finite; the message names it as name[i, j].
void require_finite_entries(const std::string& name, const Eigen::MatrixXd& m) {
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      if (!std::isfinite(m(i, j))) fail(name, "[", i, ", ", j, "] must be finite, got ", m(i, j));
    }
  }
}

/// A tolerance as written in the header ("1e-06"), not to 17 digits.
std::string short_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

/// The rotation vector of a rotation matrix: through its quaternion (Eigen uses
/// Shepperd's method, stable for every angle), angle 2 atan2(|v|, w) with w >= 0.
/// Neither acos nor a division by sin(angle): exact to rounding near 0 and near pi.
Eigen::Vector3d log_map(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s == 0.0) return Eigen::Vector3d::Zero();
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();  // q need not be unit: the ratios are the same
}

}  // namespace

Eigen::Matrix3d check_rotation(const Eigen::MatrixXd& rotation, const std::string& name) {
  if (rotation.rows() != 3 || rotation.cols() != 3) {
    fail(name, " must be a 3 x 3 rotation matrix, got shape (", rotation.rows(), ", ", rotation.cols(), ")");
  }
  require_finite_entries(name, rotation);
  const Eigen::Matrix3d r = rotation;
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= kRotationTolerance)) {
    fail(name, " is not a rotation: its columns are not orthonormal (the largest entry of |R^T R - I| is ", off,
         ", more than kRotationTolerance = ", short_number(kRotationTolerance), ")");
  }
  const double det = r.determinant();
  if (det < 0.0) fail(name, " is a reflection, not a rotation: its determinant is ", det, " (a rotation's is +1)");
  return r;
}

Eigen::Isometry3d check_pose(const Eigen::MatrixXd& pose, const std::string& name) {
  if (pose.rows() != 4 || pose.cols() != 4) {
    fail(name, " must be a 4 x 4 homogeneous transform, got shape (", pose.rows(), ", ", pose.cols(), ")");
  }
  require_finite_entries(name, pose);
  if (pose(3, 0) != 0.0 || pose(3, 1) != 0.0 || pose(3, 2) != 0.0 || pose(3, 3) != 1.0) {
    fail(name, "[3, :] (the last row) must be (0, 0, 0, 1), got (", pose(3, 0), ", ", pose(3, 1), ", ", pose(3, 2),
         ", ", pose(3, 3), ")");
  }
  check_rotation(pose.topLeftCorner(3, 3), name + "[:3, :3]");
  Eigen::Isometry3d out;
  out.matrix() = pose;
  return out;
}

Eigen::Vector3d check_direction(const Eigen::VectorXd& direction, const std::string& name) {
  detail::require_size(name, direction.size(), 3);
  detail::require_finite(name, direction);
  const double length = direction.stableNorm();
  if (length == 0.0) fail(name, " must be a direction, got a vector of length 0");
  return direction / length;
}

Eigen::Matrix3d rotation_from_quaternion(const Eigen::VectorXd& wxyz, const std::string& name) {
  detail::require_size(name, wxyz.size(), 4);
  detail::require_finite(name, wxyz);
  const double norm = wxyz.norm();
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    fail(name, " (w, x, y, z) must be a unit quaternion: its norm is ", norm, ", more than kQuaternionNormTolerance = ",
         short_number(kQuaternionNormTolerance), " from 1");
  }
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
}

Eigen::Vector4d quaternion_from_rotation(const Eigen::MatrixXd& rotation, const std::string& name) {
  Eigen::Quaterniond q(check_rotation(rotation, name));
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return {q.w(), q.x(), q.y(), q.z()};
}

Eigen::Matrix4d pose_from_quaternion(const Eigen::VectorXd& position, const Eigen::VectorXd& wxyz) {
  detail::require_size("position", position.size(), 3);
  detail::require_finite("position", position);
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = rotation_from_quaternion(wxyz, "quaternion");
  out.topRightCorner<3, 1>() = position;
  return out;
}

Eigen::Vector3d rotation_error(const Eigen::Matrix3d& current, const Eigen::Matrix3d& target) {
  return log_map(target * current.transpose());
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Eigen::Vector3d direction_error(const Eigen::Vector3d& current, const Eigen::Vector3d& target) {
  const Eigen::Vector3d axis = current.cross(target);
  const double s = axis.norm(), c = current.dot(target);
  if (s > 0.0) return (std::atan2(s, c) / s) * axis;
  if (c >= 0.0) return Eigen::Vector3d::Zero();
  Eigen::Index k = 0;  // antiparallel: turn by pi about a normal of `current`
  current.cwiseAbs().minCoeff(&k);
  return M_PI * current.cross(Eigen::Vector3d::Unit(k)).normalized();
}

}  // namespace marl_ik
