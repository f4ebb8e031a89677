#pragma once
/// \file models/kdl_chain.hpp
/// Forward model of a serial chain in Orocos KDL: URDF arms (the Baxter, any
/// other) and the planar arm. Robot::from_urdf, Robot::from_urdf_string,
/// Robot::planar and Robot::baxter_left_arm build robots around it.

#include <kdl/chain.hpp>

#include <memory>
#include <string>

#include "marl_ik/forward_model.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik {

/// A KDL chain with one segment per movable joint (fixed URDF joints folded into
/// their neighbours, so FK does no work for fixed frames). Immutable: every
/// workspace evaluates its own copy of the chain, because KDL joints cache their
/// last pose in mutable members and two threads must never share one.
class KdlChainModel : public ForwardModel {
 public:
  /// chain: the compact chain; content: text that identifies it (the URDF and the
  /// link names, or the planar arm's parameters), hashed by Robot::fingerprint.
  KdlChainModel(KDL::Chain chain, std::string content);

  int n_joints() const override { return static_cast<int>(chain_.getNrOfJoints()); }
  std::unique_ptr<ForwardModelWorkspace> workspace() const override;
  std::string kind() const override { return "kdl_chain"; }
  /// Origin: the first joint's origin; reach: the sum of the distances between
  /// consecutive joint origins and the tip (unchanged by revolute motion), plus
  /// the stroke of prismatic joints. Exact for the planar arm.
  std::optional<ReachBound> reach_bound(const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper) const override;
  std::string content() const override { return content_; }

  /// The compact chain.
  const KDL::Chain& chain() const { return chain_; }

 private:
  KDL::Chain chain_;
  std::string content_;
};

/// The KDL chain of a robot built on a KdlChainModel, or nullptr for any other model.
const KDL::Chain* kdl_chain(const Robot& robot);

}  // namespace marl_ik
