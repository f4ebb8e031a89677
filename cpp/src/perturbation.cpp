#include "marl_ik/perturbation.hpp"

#include <kdl/chain.hpp>
#include <kdl/frames.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "marl_ik/models/continuum.hpp"
#include "marl_ik/models/kdl_chain.hpp"
#include "uniform_draws.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

using detail::fail;

std::vector<std::string> locked_names(const Robot& robot) {
  std::vector<std::string> out;
  for (int i = 0; i < robot.n_joints(); ++i) {
    if (robot.locked()[i]) out.push_back(robot.joint_names()[i]);
  }
  return out;
}

/// `v` with each component scaled by its own 1 + e u.
KDL::Vector scaled(const KDL::Vector& v, const double factor[3]) {
  return {v.x() * factor[0], v.y() * factor[1], v.z() * factor[2]};
}

/// A unit vector perpendicular to the unit vector a, at angle `around` [rad] about it.
KDL::Vector perpendicular(const KDL::Vector& a, double around) {
  // Start from the coordinate axis least aligned with a: never (nearly) parallel to it.
  const double ax = std::abs(a.x()), ay = std::abs(a.y()), az = std::abs(a.z());
  const KDL::Vector e = ax <= ay && ax <= az ? KDL::Vector(1, 0, 0) : ay <= az ? KDL::Vector(0, 1, 0)
                                                                                : KDL::Vector(0, 0, 1);
  KDL::Vector b1 = a * e;  // cross product
  b1.Normalize();
  const KDL::Vector b2 = a * b1;
  return std::cos(around) * b1 + std::sin(around) * b2;
}

bool is_rotation(KDL::Joint::JointType t) {
  return t == KDL::Joint::RotAxis || t == KDL::Joint::RotX || t == KDL::Joint::RotY || t == KDL::Joint::RotZ;
}

Robot perturbed_chain(const Robot& nominal, const KdlChainModel& model, double e, std::uint64_t seed) {
  detail::UniformDraws u(seed);
  const bool planar = nominal.is_planar();
  KDL::Chain chain;
  for (const KDL::Segment& seg : model.chain().segments) {
    const KDL::Joint& joint = seg.getJoint();
    double factor[3];
    for (double& f : factor) f = 1.0 + e * u.symmetric();
    const double tilt = e * u.symmetric();
    const double around = M_PI * u.symmetric();
    const double offset = e * u.symmetric();
    KDL::Frame tip = seg.getFrameToTip();  // in the segment's root frame, at q = 0
    tip.p = scaled(tip.p, factor);
    if (joint.getType() == KDL::Joint::None) {  // a compact chain has none; kept for any chain
      chain.addSegment(KDL::Segment(seg.getName(), joint, tip));
      continue;
    }
    const bool rotation = is_rotation(joint.getType());
    KDL::Joint moved = joint;
    if (!planar) {
      const KDL::Vector axis = joint.JointAxis() / joint.JointAxis().Norm();
      const KDL::Vector tilted = KDL::Rotation::Rot2(perpendicular(axis, around), tilt) * axis;
      moved = KDL::Joint(joint.getName(), scaled(joint.JointOrigin(), factor), tilted,
                         rotation ? KDL::Joint::RotAxis : KDL::Joint::TransAxis);
    } else if (joint.getType() == KDL::Joint::RotAxis || joint.getType() == KDL::Joint::TransAxis) {
      moved = KDL::Joint(joint.getName(), scaled(joint.JointOrigin(), factor), joint.JointAxis(), joint.getType());
    }
    // KDL's own Joint offset cancels in Segment (it stores the tip relative to pose(0)),
    // so the zero offset turns the tip frame about the joint's line instead: a joint frame
    // is at the joint's origin, so pose(offset) pose(0)^-1 is that rotation.
    if (rotation) tip = moved.pose(offset) * moved.pose(0.0).Inverse() * tip;
    chain.addSegment(KDL::Segment(seg.getName(), moved, tip));
  }
  std::ostringstream content;
  content.precision(17);
  content << "perturbed " << e << " " << seed << "\n" << model.content();
  ArmDescription arm;
  arm.joint_names = nominal.joint_names();
  arm.lower = nominal.lower();
  arm.upper = nominal.upper();
  arm.rest = nominal.rest();
  arm.dims = nominal.dims();
  arm.name = nominal.name() + "-perturbed";
  arm.base_link = nominal.base_link();
  arm.tip_link = nominal.tip_link();
  auto perturbed = std::make_shared<KdlChainModel>(std::move(chain), content.str(), model.coupling());
  return Robot::from_model(std::move(perturbed), std::move(arm))
      .with_locked(locked_names(nominal))
      .with_tool_axis(nominal.tool_axis());
}

Robot perturbed_continuum(const Robot& nominal, const ContinuumParams& nominal_params, double e,
                          std::uint64_t seed) {
  detail::UniformDraws u(seed);
  ContinuumParams p = nominal_params;
  const auto n = static_cast<std::size_t>(p.sections);
  if (p.length_scale.empty()) p.length_scale.assign(n, 1.0);
  if (p.phi_offset.empty()) p.phi_offset.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    p.length_scale[i] *= 1.0 + e * u.symmetric();
    p.phi_offset[i] += e * u.symmetric();
  }
  p.tendon_radius *= 1.0 + e * u.symmetric();
  p.name = nominal.name() + "-perturbed";
  Robot robot = Robot::continuum(p);
  if (robot.lower() != nominal.lower() || robot.upper() != nominal.upper()) {
    robot = robot.with_limits(nominal.lower(), nominal.upper());
  }
  return robot.with_rest(nominal.rest()).with_locked(locked_names(nominal)).with_tool_axis(nominal.tool_axis());
}

}  // namespace

Robot perturbed_robot(const Robot& nominal, double perturbation, std::uint64_t seed) {
  detail::require_finite("perturbation", perturbation);
  if (perturbation < 0.0 || perturbation > kMaxPerturbation) {
    fail("perturbation must be in [0, ", kMaxPerturbation, "] (a relative error), got ", perturbation);
  }
  if (const auto* chain = dynamic_cast<const KdlChainModel*>(&nominal.model())) {
    return perturbed_chain(nominal, *chain, perturbation, seed);
  }
  if (const ContinuumParams* params = continuum_params(nominal)) {
    return perturbed_continuum(nominal, *params, perturbation, seed);
  }
  fail("robot '", nominal.name(), "' has a '", nominal.model().kind(),
       "' model: perturbed_robot perturbs KDL chains (URDF arms, the planar arm) and continuum arms");
}

}  // namespace marl_ik
