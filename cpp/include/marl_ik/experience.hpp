#pragma once
/// \file experience.hpp
/// What a Solver learns from the targets it solves in sequence (Solver::solve_sequence)
/// and carries to the next: where the arm is, a memory of the targets reached with
/// the pose and the Jacobian estimate found there, and the learners' weights.

#include <Eigen/Core>

#include <vector>

namespace marl_ik {

/// A target reached in a sequence, and what was learnt there.
struct SolvedTarget {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::VectorXd q;                                 ///< the pose that reached it [rad or m], size n_joints
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();     ///< the tip at q [m]
  Eigen::Matrix3Xd jacobian;  ///< the finish's estimate of d tip / d q there, 3 x n_active (0 columns: none)
};

/// The state solve_sequence carries between targets (and save/load persist).
struct Experience {
  std::vector<SolvedTarget> solved;  ///< every target reached so far, in order
  bool arm_known = false;            ///< q and tip below are where the arm is now
  Eigen::VectorXd q;                 ///< the arm's pose [rad or m], size n_joints
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();       ///< its tip [m]
  bool rest_tip_known = false;       ///< rest_tip holds the observed tip at the rest pose
  Eigen::Vector3d rest_tip = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Matrix3Xd jacobian;         ///< the finish's estimate at the arm's pose (0 columns: none)

  /// The solved target whose tip is closest to `target` [m], or nullptr if none.
  const SolvedTarget* nearest(const Eigen::Vector3d& target) const {
    const SolvedTarget* best = nullptr;
    double best_d = 0.0;
    for (const SolvedTarget& s : solved) {
      const double d = (s.tip - target).squaredNorm();
      if (!best || d < best_d) {
        best = &s;
        best_d = d;
      }
    }
    return best;
  }
};

}  // namespace marl_ik
