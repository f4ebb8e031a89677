#pragma once
/// \file perturbation.hpp
/// "True" arms that differ from the nominal model a user has: a robot's geometry
/// perturbed by a relative error e, drawn from a seed. The miscalibration experiment
/// (docs/experiments.md) learns on such an arm and gives its nominal model to the
/// model-based solvers (model_ik.hpp). The robot spec kind "perturbed" names one
/// (robot_spec.hpp), so that experiment rows rebuild it.

#include <cstdint>

#include "marl_ik/robot.hpp"

namespace marl_ik {

/// The largest relative error perturbed_robot takes (a length may shrink by half).
constexpr double kMaxPerturbation = 0.5;

/// A copy of `nominal` whose geometry is off by a relative error `perturbation` (e):
/// the same joint names, limits, rest pose, locks and tool axis, another forward model. Every
/// error is e times an independent draw u, uniform in [-1, 1) (53 bits of one
/// std::mt19937_64 output each, so the draws are the same on every platform); the
/// same seed gives the same u at every e, so that the errors grow linearly with e.
///
/// - KDL chains (URDF arms, the planar arm), per movable joint in chain order, six
///   draws: its origin and the translation to the next joint (its URDF origin, with
///   the fixed joints folded in), each component scaled by 1 + e u (three draws: link
///   lengths and offsets); its axis tilted by e u [rad] about a direction perpendicular
///   to it (two draws: angle, direction; planar arms keep their z axes and stay
///   planar); a zero offset of e u [rad] for revolute joints (the joint turns q + e u
///   when commanded q; the draw is made for prismatic joints too).
/// - Continuum arms (models/continuum.hpp), per section two draws: length_scale
///   multiplied by 1 + e u, phi_offset increased by e u [rad]; then tendon_radius
///   multiplied by 1 + e u (drawn for bend-actuated arms too, which do not use it).
///
/// Throws std::invalid_argument naming `perturbation` (finite, in [0, kMaxPerturbation])
/// and `robot` for a model it cannot perturb (a function).
Robot perturbed_robot(const Robot& nominal, double perturbation, std::uint64_t seed);

}  // namespace marl_ik
