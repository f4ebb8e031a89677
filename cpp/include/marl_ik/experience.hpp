#pragma once
/// \file experience.hpp
/// What a Solver learns from the targets it solves in sequence (Solver::solve_sequence)
/// and carries to the next: where the arm is, every observation the arm has made (with
/// the controller's Jacobian estimate there), a forward model fitted to them where the
/// arm's class has one (surrogate.hpp), the targets reached, and the learners' weights.

#include <Eigen/Core>

#include <deque>
#include <optional>
#include <vector>

#include "marl_ik/memory.hpp"
#include "marl_ik/surrogate.hpp"

namespace marl_ik {

/// A target reached in a sequence.
struct SolvedTarget {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::VectorXd q;                                 ///< the pose that reached it [rad or m], size n_joints
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();     ///< the tip observed at q [m]
};

/// The state solve_sequence carries between targets (and save/load persist).
struct Experience {
  std::deque<SolvedTarget> solved;   ///< the targets reached, in order: the last memory_capacity of them
  bool arm_known = false;            ///< q and tip below are where the arm is now
  Eigen::VectorXd q;                 ///< the arm's pose [rad or m], size n_joints
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();       ///< its tip, as last observed [m]
  bool rest_tip_known = false;       ///< rest_tip holds the observed tip at the rest pose
  Eigen::Vector3d rest_tip = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::MatrixXd jacobian;          ///< the controller's estimate at the arm's pose, dims x n_active (0 columns: none)
  ObservationMemory memory;          ///< every observation of the sequence (bounded)
  std::optional<SurrogateModel> surrogate;  ///< the learnt forward model, for arms of a class that has one
};

}  // namespace marl_ik
