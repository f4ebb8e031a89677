// Tests of pose.hpp: the checks of homogeneous transforms, rotations, quaternions and
// directions (each rule with its message), the quaternion conversions, and the
// orientation errors against closed forms, near 0 and near pi.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "marl_ik/pose.hpp"

namespace {

using marl_ik::testing::contains;
using marl_ik::testing::error_message;

Eigen::Matrix3d axis_angle(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Eigen::Matrix4d pose_of(const Eigen::Matrix3d& r, const Eigen::Vector3d& p) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = r;
  out.topRightCorner<3, 1>() = p;
  return out;
}

std::string pose_error(const Eigen::MatrixXd& m) {
  return error_message<std::invalid_argument>([&] { marl_ik::check_pose(m, "target"); });
}

std::string direction_message(const Eigen::VectorXd& v) {
  return error_message<std::invalid_argument>([&] { marl_ik::check_direction(v, "direction"); });
}

std::string quaternion_message(const Eigen::VectorXd& q) {
  return error_message<std::invalid_argument>([&] { marl_ik::rotation_from_quaternion(q); });
}

/// A rotation drawn uniformly (a normalised Gaussian quaternion).
Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

// --- checks --------------------------------------------------------------------------

TEST(PoseValidation, APoseIsReturnedUnchanged) {
  const Eigen::Matrix4d m = pose_of(axis_angle(0.7, {1, 2, 3}), {0.1, -0.2, 0.3});
  const Eigen::Isometry3d iso = marl_ik::check_pose(m, "target");
  EXPECT_EQ(iso.matrix(), m);
}

TEST(PoseValidation, ShapeOtherThanFourByFourIsNamed) {
  EXPECT_EQ(pose_error(Eigen::MatrixXd::Identity(3, 4)),
            "target must be a 4 x 4 homogeneous transform, got shape (3, 4)");
}

TEST(PoseValidation, NanEntryIsNamedByItsIndex) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(1, 2) = NAN;
  EXPECT_EQ(pose_error(m), "target[1, 2] must be finite, got nan");
}

TEST(PoseValidation, LastRowOtherThanZeroZeroZeroOneIsRefused) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(3, 2) = 0.5;
  EXPECT_EQ(pose_error(m), "target[3, :] (the last row) must be (0, 0, 0, 1), got (0, 0, 0.5, 1)");
  m(3, 2) = 0.0;
  m(3, 3) = 2.0;
  EXPECT_TRUE(contains(pose_error(m), "got (0, 0, 0, 2)"));
}

TEST(PoseValidation, ScaledOrShearedRotationIsNotARotation) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 1.5;
  EXPECT_EQ(pose_error(m),
            "target[:3, :3] is not a rotation: its columns are not orthonormal (the largest entry of |R^T R - I| "
            "is 1.25, more than kRotationTolerance = 1e-06)");
  m = Eigen::Matrix4d::Identity();
  m(0, 1) = 0.1;  // a shear
  EXPECT_TRUE(contains(pose_error(m), "target[:3, :3] is not a rotation"));
}

TEST(PoseValidation, ReflectionIsRefusedByItsDeterminant) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(2, 2) = -1.0;
  EXPECT_EQ(pose_error(m),
            "target[:3, :3] is a reflection, not a rotation: its determinant is -1 (a rotation's is +1)");
}

TEST(PoseValidation, RotationWithinTheToleranceIsAccepted) {
  Eigen::Matrix3d r = axis_angle(1.0, {0, 1, 1});
  r(0, 0) += 0.4 * marl_ik::kRotationTolerance;
  EXPECT_EQ(marl_ik::check_rotation(r, "R"), r);
  r(0, 0) += 2.0 * marl_ik::kRotationTolerance;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::check_rotation(r, "R"); }),
                       "R is not a rotation"));
}

TEST(PoseValidation, RotationOfAnotherShapeOrNotFiniteIsNamed) {
  EXPECT_EQ(error_message<std::invalid_argument>([] { marl_ik::check_rotation(Eigen::MatrixXd::Identity(4, 4), "R"); }),
            "R must be a 3 x 3 rotation matrix, got shape (4, 4)");
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r(2, 0) = INFINITY;
  EXPECT_EQ(error_message<std::invalid_argument>([&] { marl_ik::check_rotation(r, "R"); }),
            "R[2, 0] must be finite, got inf");
}

TEST(PoseValidation, DirectionIsNormalisedAndLengthZeroIsNamed) {
  EXPECT_EQ(marl_ik::check_direction(Eigen::Vector3d(0, 3, 4), "direction"), Eigen::Vector3d(0, 0.6, 0.8));
  EXPECT_EQ(direction_message(Eigen::Vector3d::Zero()), "direction must be a direction, got a vector of length 0");
  EXPECT_EQ(direction_message(Eigen::Vector2d(1, 0)), "direction must have size 3, got 2");
  EXPECT_EQ(direction_message(Eigen::Vector3d(1, NAN, 0)), "direction[1] must be finite, got nan");
  // Tiny vectors still have a direction (stableNorm does not underflow).
  EXPECT_TRUE(marl_ik::check_direction(Eigen::Vector3d(0, 0, 1e-310), "d").isApprox(Eigen::Vector3d::UnitZ()));
}

// --- quaternions -----------------------------------------------------------------------

TEST(Quaternion, QuarterTurnAboutZ) {
  const double h = std::sqrt(0.5);
  const Eigen::Matrix3d r = marl_ik::rotation_from_quaternion(Eigen::Vector4d(h, 0, 0, h));
  EXPECT_LT((r - axis_angle(M_PI / 2, Eigen::Vector3d::UnitZ())).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Quaternion, RoundTripsThroughTheRotationWithWNonNegative) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Eigen::Vector4d q = marl_ik::quaternion_from_rotation(r);
    EXPECT_GE(q[0], 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((marl_ik::rotation_from_quaternion(q) - r).cwiseAbs().maxCoeff(), 1e-14) << "trial " << trial;
  }
  // A half turn (w = 0) and the identity.
  EXPECT_EQ(marl_ik::quaternion_from_rotation(Eigen::Matrix3d::Identity()), Eigen::Vector4d(1, 0, 0, 0));
  const Eigen::Vector4d half = marl_ik::quaternion_from_rotation(axis_angle(M_PI, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(std::abs(half[1]), 1.0, 1e-15);
}

TEST(Quaternion, NormFarFromOneIsRefusedAndPrintedValuesAreNormalised) {
  EXPECT_EQ(quaternion_message(Eigen::Vector4d(1, 1, 0, 0)),
            "quaternion (w, x, y, z) must be a unit quaternion: its norm is 1.4142135623730951, more than "
            "kQuaternionNormTolerance = 0.001 from 1");
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { marl_ik::rotation_from_quaternion(Eigen::Vector4d::Zero(), "orientation"); }),
                       "orientation (w, x, y, z) must be a unit quaternion: its norm is 0"));
  EXPECT_EQ(quaternion_message(Eigen::Vector3d(1, 0, 0)), "quaternion must have size 4, got 3");
  EXPECT_EQ(quaternion_message(Eigen::Vector4d(NAN, 0, 0, 0)), "quaternion[0] must be finite, got nan");
  const Eigen::Matrix3d r = marl_ik::rotation_from_quaternion(Eigen::Vector4d(0.7071, 0, 0, 0.7071));
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Quaternion, RotationOfAQuaternionIsCheckedAsARotation) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { marl_ik::quaternion_from_rotation(-Eigen::Matrix3d::Identity()); }),
                       "rotation is a reflection"));
}

TEST(Quaternion, PoseFromQuaternionPlacesRotationAndPosition) {
  const double h = std::sqrt(0.5);
  const Eigen::Matrix4d m = marl_ik::pose_from_quaternion(Eigen::Vector3d(1, 2, 3), Eigen::Vector4d(h, h, 0, 0));
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  EXPECT_EQ(Eigen::Vector3d(m.topRightCorner<3, 1>()), Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((m.topLeftCorner<3, 3>() - axis_angle(M_PI / 2, Eigen::Vector3d::UnitX())).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(error_message<std::invalid_argument>(
                [] { marl_ik::pose_from_quaternion(Eigen::Vector2d(1, 2), Eigen::Vector4d(1, 0, 0, 0)); }),
            "position must have size 3, got 2");
  const auto twice = [] { marl_ik::pose_from_quaternion(Eigen::Vector3d(1, 2, 3), Eigen::Vector4d(2, 0, 0, 0)); };
  EXPECT_TRUE(
      contains(error_message<std::invalid_argument>(twice), "quaternion (w, x, y, z) must be a unit quaternion"));
}

// --- orientation errors ------------------------------------------------------------------

TEST(RotationError, IsTheAxisTimesTheAngleInTheBaseFrame) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(0.0, M_PI);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d current = random_rotation(rng);
    const Eigen::Vector3d axis = random_rotation(rng).col(0);
    const double a = angle(rng);
    const Eigen::Matrix3d target = axis_angle(a, axis) * current;
    const Eigen::Vector3d w = marl_ik::rotation_error(current, target);
    EXPECT_LT((w - a * axis).norm(), 1e-12) << "trial " << trial << " angle " << a;
  }
}

TEST(RotationError, IsExactForTinyAngles) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 2) / 3.0;
  for (double a : {1e-3, 1e-6, 1e-9, 1e-12, 1e-15}) {
    const Eigen::Vector3d w = marl_ik::rotation_error(Eigen::Matrix3d::Identity(), axis_angle(a, axis));
    EXPECT_LT((w - a * axis).norm(), 1e-15 * a + 1e-30) << "angle " << a;
  }
  EXPECT_EQ(marl_ik::rotation_error(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
}

TEST(RotationError, KeepsItsPrecisionNearAHalfTurn) {
  const Eigen::Vector3d axis = Eigen::Vector3d(2, 3, 6) / 7.0;
  for (double gap : {1e-2, 1e-5, 1e-8, 0.0}) {
    const double a = M_PI - gap;
    const Eigen::Vector3d w = marl_ik::rotation_error(Eigen::Matrix3d::Identity(), axis_angle(a, axis));
    EXPECT_NEAR(w.norm(), a, 1e-12) << "gap " << gap;
    // The axis up to its sign, which is arbitrary at exactly pi.
    EXPECT_LT(std::min((w / w.norm() - axis).norm(), (w / w.norm() + axis).norm()), 1e-12) << "gap " << gap;
  }
}

TEST(AngleBetween, IsExactNearZeroAndNearPi) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  for (double a : {1e-12, 1e-6, 0.5, 2.0, M_PI - 1e-6, M_PI - 1e-12}) {
    const Eigen::Vector3d d(std::sin(a), 0.0, std::cos(a));
    EXPECT_NEAR(marl_ik::angle_between(z, d), a, 1e-15 * std::max(1.0, a)) << "angle " << a;
    EXPECT_NEAR(marl_ik::angle_between(3.0 * z, 0.5 * d), a, 1e-15 * std::max(1.0, a)) << "scaled, angle " << a;
  }
  EXPECT_EQ(marl_ik::angle_between(z, z), 0.0);
  EXPECT_EQ(marl_ik::angle_between(z, -z), M_PI);
}

TEST(DirectionError, TurnsTheCurrentDirectionOntoTheTarget) {
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d a = random_rotation(rng).col(0), b = random_rotation(rng).col(1);
    const Eigen::Vector3d w = marl_ik::direction_error(a, 2.0 * b);
    EXPECT_NEAR(w.norm(), marl_ik::angle_between(a, b), 1e-14);
    EXPECT_NEAR(w.dot(a), 0.0, 1e-14);  // the shortest rotation: about an axis normal to both
    const Eigen::Vector3d turned = Eigen::AngleAxisd(w.norm(), w.normalized()) * a;
    EXPECT_LT((turned - b).norm(), 1e-12) << "trial " << trial;
  }
}

TEST(DirectionError, IsZeroWhenAlignedAndAHalfTurnWhenOpposite) {
  const Eigen::Vector3d a = Eigen::Vector3d(1, 2, 2) / 3.0;
  EXPECT_EQ(marl_ik::direction_error(a, a), Eigen::Vector3d::Zero());
  const Eigen::Vector3d w = marl_ik::direction_error(a, -a);
  EXPECT_NEAR(w.norm(), M_PI, 1e-15);
  EXPECT_NEAR(w.dot(a), 0.0, 1e-15);
  const Eigen::Vector3d tiny = marl_ik::direction_error(Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1e-9, 0, 1));
  EXPECT_LT((tiny - Eigen::Vector3d(0, 1e-9, 0)).norm(), 1e-24);
}

}  // namespace
