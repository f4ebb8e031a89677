#pragma once
/// \file motion.hpp
/// The arm's state during a solve: its pose, its tip, the joint travel of every
/// motion so far, and the closest pose seen. Shared by the learners and the controller.

#include <Eigen/Core>

#include <utility>

namespace marl_ik {

/// The arm during a solve: where it is, where its tip is (and how it is turned, for
/// oriented targets), and how far its joints have moved so far (the cost of learning
/// on real hardware).
struct ArmState {
  Eigen::VectorXd q;                                 ///< joint values [rad or m], size n_joints
  Eigen::Vector3d p = Eigen::Vector3d::Zero();       ///< tip at q [m]
  double travel = 0.0;                               ///< sum of |dq|_1 over every motion so far
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();   ///< tip rotation at q (oriented targets)

  /// Moves the arm to q_new, whose tip is p_new, and adds the motion to `travel`.
  void move(const Eigen::VectorXd& q_new, const Eigen::Vector3d& p_new) {
    travel += (q_new - q).lpNorm<1>();
    q = q_new;
    p = p_new;
  }
  /// Moves the arm to q_new, whose tip is p_new turned by R_new.
  void move(const Eigen::VectorXd& q_new, const Eigen::Vector3d& p_new, const Eigen::Matrix3d& R_new) {
    move(q_new, p_new);
    R = R_new;
  }
};

/// The best pose seen so far in a solve: the lowest `score` (the distance to the target
/// for position targets; Task::score for oriented ones).
struct BestPose {
  Eigen::VectorXd q;                                ///< [rad or m]
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< [m]
  double distance = 0.0;                            ///< |p - target| [m]
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< tip rotation at q (oriented targets)
  double angle = 0.0;                               ///< orientation error [rad] (0 for positions)
  double score = 0.0;                               ///< what offer() compares
  int observations = 1;     ///< observations of q behind p (sensor noise: their mean; SolverConfig::sensor_noise)
  bool confirmed = false;   ///< sensor noise: repeated observations confirmed q within the radius

  BestPose() = default;
  /// A position target's best pose: score = distance.
  BestPose(Eigen::VectorXd q_, const Eigen::Vector3d& p_, double distance_)
      : q(std::move(q_)), p(p_), distance(distance_), score(distance_) {}

  /// Keeps (q, p) if it is closer than the best so far (a position target); returns true if it was.
  bool offer(const Eigen::VectorXd& q_new, const Eigen::Vector3d& p_new, double d) {
    if (d >= score) return false;
    q = q_new;
    p = p_new;
    distance = d;
    angle = 0.0;
    score = d;
    observations = 1;
    confirmed = false;
    return true;
  }
  /// Keeps the pose if its score is lower than the best so far; returns true if it was.
  bool offer(const Eigen::VectorXd& q_new, const Eigen::Vector3d& p_new, const Eigen::Matrix3d& R_new, double d,
             double a, double s) {
    if (s >= score) return false;
    q = q_new;
    p = p_new;
    R = R_new;
    distance = d;
    angle = a;
    score = s;
    observations = 1;
    confirmed = false;
    return true;
  }
};

}  // namespace marl_ik
