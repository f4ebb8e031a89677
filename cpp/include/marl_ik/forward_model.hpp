#pragma once
/// \file forward_model.hpp
/// The one thing the solver asks of an arm: where its tip is for actuator values q,
/// and, if the model knows it, how the tip is turned (its frame; has_orientation()).
/// A ForwardModel is immutable and shared; each thread evaluates it through its
/// own Workspace (the Model/Data split of pinocchio), so evaluation allocates nothing.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <optional>
#include <string>

namespace marl_ik {

/// A bound on the reach of an arm: no tip position is farther than `reach` [m]
/// from `origin` [m], whatever the actuator values within the limits.
struct ReachBound {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< [m] also the centre of the spherical tile coding
  double reach = 0.0;                                ///< [m]
};

/// Mutable scratch of one thread's evaluations of a ForwardModel. Not thread-safe.
class ForwardModelWorkspace {
 public:
  virtual ~ForwardModelWorkspace() = default;
  /// Tip position [m] in the base frame for actuator values q, size n_joints (unchecked).
  virtual Eigen::Vector3d tip(const Eigen::VectorXd& q) = 0;
  /// Tip frame in the base frame for q, size n_joints (unchecked): rotation (the tip's
  /// axes as columns) and translation [m], from one evaluation of the model (one
  /// observation); its translation is tip(q). Called only when the model's
  /// has_orientation() is true; the default throws std::logic_error.
  virtual Eigen::Isometry3d frame(const Eigen::VectorXd& q);
  /// The arm's shape at q [m], shape 3 x K: the base, every joint origin (or section
  /// end; `per_section` > 1 adds points along curved sections), and the tip last.
  virtual Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int per_section) = 0;
};

/// The forward model of an arm: a KDL chain, a constant-curvature continuum arm,
/// a Python function, ... Implementations live in cpp/src/models/.
class ForwardModel {
 public:
  virtual ~ForwardModel() = default;
  /// Number of actuator values q.
  virtual int n_joints() const = 0;
  /// A fresh workspace for one thread.
  virtual std::unique_ptr<ForwardModelWorkspace> workspace() const = 0;
  /// "kdl_chain", "continuum", "function", ...
  virtual std::string kind() const = 0;
  /// True if its workspaces give the tip frame (ForwardModelWorkspace::frame), not
  /// only the position: KDL chains, continuum arms, functions returning 4 x 4 frames.
  virtual bool has_orientation() const { return false; }
  /// False if two workspaces must never evaluate at the same time (one real arm,
  /// one interpreter): solve_many then runs one solve at a time.
  virtual bool concurrent() const { return true; }
  /// Throws std::invalid_argument (naming `lower` or `upper` and the index) for limits
  /// the model cannot evaluate, e.g. a tendon length <= 0. Robot checks sizes and order.
  virtual void check_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) const {
    (void)lower;
    (void)upper;
  }
  /// A proven reach bound for these limits, if the model knows one.
  virtual std::optional<ReachBound> reach_bound(const Eigen::VectorXd& lower,
                                                const Eigen::VectorXd& upper) const {
    (void)lower;
    (void)upper;
    return std::nullopt;
  }
  /// Bytes of text that identify the model's content (URDF text, parameters), or
  /// empty if it has none (a function); Robot::fingerprint() hashes it.
  virtual std::string content() const { return {}; }
};

}  // namespace marl_ik
