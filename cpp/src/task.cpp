#include "marl_ik/task.hpp"

#include <cmath>

#include "marl_ik/pose.hpp"
#include "validation.hpp"

namespace marl_ik {

Task::Task(const Robot& robot, const Eigen::Vector3d& position, double radius)
    : radius_(radius), rows_(robot.is_planar() ? 2 : 3), dims_(rows_) {
  target_.position = position;
}

Task::Task(const Robot& robot, const Target& target, double radius, const OrientationSettings& orientation)
    : Task(robot, target.position, radius) {
  if (target.rotation && target.direction) detail::fail("a target has an orientation or a direction, not both");
  if (!target.oriented()) return;
  if (robot.is_planar()) {
    detail::fail("'", robot.name(), "' is a planar arm: it takes position targets only");
  }
  if (!robot.has_orientation()) {
    detail::fail("'", robot.name(), "' gives no tip frame (its forward model has no orientation; a function arm "
                 "needs returns=\"pose\"), so it takes position targets only");
  }
  target_ = target;
  tolerance_ = orientation.tolerance;
  scale_ = orientation.scale;
  tool_axis_ = robot.tool_axis();
  rows_ = 6;
}

TipObservation Task::observe(ForwardKinematics& fk, const Eigen::VectorXd& q) const {
  TipObservation o;
  if (!oriented()) {
    o.p = fk.position(q);
    return o;
  }
  const Eigen::Isometry3d frame = fk.pose(q);
  o.p = frame.translation();
  o.R = frame.linear();
  return o;
}

Eigen::VectorXd Task::error(const TipObservation& o) const {
  Eigen::VectorXd e(rows_);
  e.head(dims_) = (target_.position - o.p).head(dims_);
  if (target_.rotation) {
    e.tail<3>() = scale_ * rotation_error(o.R, *target_.rotation);
  } else if (target_.direction) {
    e.tail<3>() = scale_ * (*target_.direction - o.R * tool_axis_);
  }
  return e;
}

Eigen::VectorXd Task::motion(const TipObservation& from, const TipObservation& to) const {
  Eigen::VectorXd m(rows_);
  m.head(dims_) = (to.p - from.p).head(dims_);
  if (target_.rotation) {
    // The change of the error itself (not the tip's angular motion): far from the target
    // the rotation vector's change differs from the angular motion, and the step and its
    // predicted gain are taken in the error's coordinates.
    m.tail<3>() = scale_ * (rotation_error(from.R, *target_.rotation) - rotation_error(to.R, *target_.rotation));
  } else if (target_.direction) {
    m.tail<3>() = scale_ * (to.R * tool_axis_ - from.R * tool_axis_);
  }
  return m;
}

double Task::angle(const TipObservation& o) const {
  if (target_.rotation) return rotation_error(o.R, *target_.rotation).norm();
  if (target_.direction) return angle_between(o.R * tool_axis_, *target_.direction);
  return 0.0;
}

double Task::score(const TipObservation& o) const {
  if (!oriented()) return distance(o);
  return error(o).norm();
}

}  // namespace marl_ik
