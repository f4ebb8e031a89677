#pragma once
/// \file motion.hpp
/// The arm's state during a solve: its pose, its tip, the joint travel of every
/// motion so far, and the closest pose seen. Shared by the learner loop and the finish.

#include <Eigen/Core>

namespace marl_ik {

/// The arm during a solve: where it is, where its tip is, and how far its joints
/// have moved so far (the cost of learning on real hardware).
struct ArmState {
  Eigen::VectorXd q;                                 ///< joint values [rad or m], size n_joints
  Eigen::Vector3d p = Eigen::Vector3d::Zero();       ///< tip at q [m]
  double travel = 0.0;                               ///< sum of |dq|_1 over every motion so far

  /// Moves the arm to q_new, whose tip is p_new, and adds the motion to `travel`.
  void move(const Eigen::VectorXd& q_new, const Eigen::Vector3d& p_new) {
    travel += (q_new - q).lpNorm<1>();
    q = q_new;
    p = p_new;
  }
};

/// The closest pose seen so far in a solve.
struct BestPose {
  Eigen::VectorXd q;                            ///< [rad or m]
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< [m]
  double distance = 0.0;                        ///< |p - target| [m]

  /// Keeps (q, p) if it is closer than the best so far; returns true if it was.
  bool offer(const Eigen::VectorXd& q_new, const Eigen::Vector3d& p_new, double d) {
    if (d >= distance) return false;
    q = q_new;
    p = p_new;
    distance = d;
    return true;
  }
};

}  // namespace marl_ik
