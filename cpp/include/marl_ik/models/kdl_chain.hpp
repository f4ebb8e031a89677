#pragma once
/// \file models/kdl_chain.hpp
/// Forward model of a serial chain in Orocos KDL: URDF arms (the Baxter, any
/// other) and the planar arm. Robot::from_urdf, Robot::from_urdf_string,
/// Robot::planar and Robot::baxter_left_arm build robots around it.

#include <kdl/chain.hpp>

#include <memory>
#include <string>
#include <vector>

#include "marl_ik/forward_model.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik {

/// How one joint of a KdlChainModel's chain follows the actuator values q (URDF
/// <mimic>): its value is multiplier * q[actuator] + offset.
struct JointCoupling {
  int actuator = 0;         ///< index into q, in [0, n_joints)
  double multiplier = 1.0;  ///< finite
  double offset = 0.0;      ///< [rad or m], finite
};

/// A KDL chain with one segment per movable joint (fixed URDF joints folded into
/// their neighbours, so FK does no work for fixed frames). Immutable: every
/// workspace evaluates its own copy of the chain, because KDL joints cache their
/// last pose in mutable members and two threads must never share one.
class KdlChainModel : public ForwardModel {
 public:
  /// chain: the compact chain; content: text that identifies it (the URDF and the
  /// link names, or the planar arm's parameters), hashed by Robot::fingerprint.
  /// coupling: empty when every chain joint is an actuator, else one entry per chain
  /// joint (mimic joints follow an actuator); every actuator index in [0, n) must be
  /// used. Throws std::invalid_argument naming `coupling[k]`.
  KdlChainModel(KDL::Chain chain, std::string content, std::vector<JointCoupling> coupling = {});

  /// Actuators: the chain's joints, or the distinct actuators of the coupling.
  int n_joints() const override { return n_actuators_; }
  std::unique_ptr<ForwardModelWorkspace> workspace() const override;
  std::string kind() const override { return "kdl_chain"; }
  /// True: the tip frame is the frame of the tip link (URDF) or of the last link (planar).
  bool has_orientation() const override { return true; }
  /// Origin: the first joint's origin; reach: the sum of the distances between
  /// consecutive joint origins and the tip (unchanged by revolute motion), plus
  /// the stroke of prismatic joints. Exact for the planar arm.
  std::optional<ReachBound> reach_bound(const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper) const override;
  std::string content() const override { return content_; }

  /// The compact chain. With mimic joints it has more joints than n_joints(); see coupling().
  const KDL::Chain& chain() const { return chain_; }
  /// Empty, or per chain joint the actuator it follows.
  const std::vector<JointCoupling>& coupling() const { return coupling_; }

 private:
  KDL::Chain chain_;
  std::string content_;
  std::vector<JointCoupling> coupling_;
  int n_actuators_ = 0;
};

/// The KDL chain of a robot built on a KdlChainModel, or nullptr for any other model.
/// Its joints are the robot's joints unless the model has a coupling (mimic joints).
const KDL::Chain* kdl_chain(const Robot& robot);

}  // namespace marl_ik
