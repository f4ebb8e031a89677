#pragma once
/// \file task.hpp
/// What a solve reaches for, and how far an observed tip is from it: a position, a pose
/// (position and orientation: a 4 x 4 target) or a position with a tool direction (the
/// robot's tool axis must point along a unit vector, and may spin about it). Position
/// targets behave as they always have: their error is target - tip, their distance
/// |tip - target|. Pose and direction targets add an orientation part to the error,
/// scaled by SolverConfig::orientation_scale [m/rad] so that one radian counts as that
/// many metres, and reach their goal only within both tolerances.

#include <Eigen/Core>

#include <optional>
#include <string>

#include "marl_ik/robot.hpp"

namespace marl_ik {

/// A target: a position, and optionally an orientation or a direction (not both).
struct Target {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] in the base frame
  std::optional<Eigen::Matrix3d> rotation;   ///< pose target: the tip's axes as columns, base frame
  std::optional<Eigen::Vector3d> direction;  ///< direction target: unit vector for the tool axis, base frame
  /// True for pose and direction targets.
  bool oriented() const { return rotation.has_value() || direction.has_value(); }
};

/// One observation of the tip: its position [m] and, for oriented targets, its rotation
/// (the tip's axes as columns; the identity when only the position is observed).
struct TipObservation {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

/// The tolerances and scale of oriented targets (SolverConfig's fields).
struct OrientationSettings {
  double tolerance = 0.5 * 3.14159265358979323846 / 180.0;  ///< [rad] largest angle error reached
  double scale = 0.3;                                       ///< [m/rad] weight of a radian against a metre
};

/// A target as one solve sees it: its error, the motion between two observations in the
/// same coordinates (what the Jacobian estimate predicts), and the goal test.
class Task {
 public:
  /// A position target for `robot` (2 rows for a planar arm, else 3).
  Task(const Robot& robot, const Eigen::Vector3d& position, double radius);
  /// Any target. Throws std::invalid_argument naming the robot if an oriented target is
  /// asked of an arm without frames (Robot::has_orientation) or of a planar arm.
  Task(const Robot& robot, const Target& target, double radius, const OrientationSettings& orientation);

  /// Rows of the error and of the Jacobian: 2 or 3 for positions, 6 for poses and directions.
  int rows() const { return rows_; }
  /// True if observations need the tip frame (pose and direction targets).
  bool oriented() const { return target_.oriented(); }
  const Target& target() const { return target_; }
  double radius() const { return radius_; }

  /// Observes q through fk: the position (one evaluation), or the frame (one evaluation).
  TipObservation observe(ForwardKinematics& fk, const Eigen::VectorXd& q) const;
  /// target - observation, size rows(): the position difference, then (oriented targets)
  /// scale x the rotation vector from the tip's rotation to the target's, or scale x
  /// (direction - tool axis).
  Eigen::VectorXd error(const TipObservation& o) const;
  /// How the tip moved from `from` to `to` in the coordinates of error(), size rows():
  /// error(from) - error(to) to first order.
  Eigen::VectorXd motion(const TipObservation& from, const TipObservation& to) const;
  /// |p - target.position| [m].
  double distance(const TipObservation& o) const { return (o.p - target_.position).norm(); }
  /// The orientation error [rad]: the angle of the rotation to the target's, or between
  /// the tool axis and the direction; 0 for position targets.
  double angle(const TipObservation& o) const;
  /// The one number a solve improves: distance() for position targets, else |error()|.
  double score(const TipObservation& o) const;
  /// distance <= radius and angle <= the tolerance.
  bool reached(double distance, double angle) const { return distance <= radius_ && angle <= tolerance_; }
  bool reached(const TipObservation& o) const { return reached(distance(o), angle(o)); }

 private:
  Target target_;
  double radius_;
  double tolerance_ = 0.0;
  double scale_ = 0.0;
  int rows_;
  int dims_;                      // 2 (planar) or 3: the position rows
  Eigen::Vector3d tool_axis_ = Eigen::Vector3d::UnitZ();
};

}  // namespace marl_ik
