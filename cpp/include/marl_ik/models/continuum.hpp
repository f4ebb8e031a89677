#pragma once
/// \file models/continuum.hpp
/// Forward model of a constant-curvature continuum arm (Webster & Jones, IJRR 2010):
/// N sections chained, each a circular arc of length l, bend angle theta = kappa l and
/// bending-plane angle phi, in the twist-free convention (see docs/arms.md).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "marl_ik/forward_model.hpp"
#include "marl_ik/robot.hpp"

namespace marl_ik {

/// How the actuator values q of a continuum arm set each section's arc.
enum class ContinuumActuation {
  Bend,     ///< two per section: q = (theta [rad], phi [rad]) of each section, in that order
  Tendons,  ///< three per section: tendon (or chamber) lengths l_1, l_2, l_3 [m]
};

/// "bend" / "tendons" and back; parse throws std::invalid_argument naming `actuation`.
std::string to_string(ContinuumActuation actuation);
ContinuumActuation parse_continuum_actuation(const std::string& text);

/// Parameters of Robot::continuum. Plain fields with defaults; validate() names the first bad one.
struct ContinuumParams {
  int sections = 3;                 ///< N, number of sections, in [1, kMaxSections]
  double section_length = 0.04;     ///< l [m] of each section (bend) or its rest length (tendons), > 0
  std::vector<double> lengths;      ///< [m] per-section lengths, size sections; empty: all section_length
  ContinuumActuation actuation = ContinuumActuation::Bend;
  double bend_max = M_PI / 2;       ///< [rad] bend: theta in [0, bend_max], bend_max in (0, 2 pi]
  double tendon_radius = 0.01;      ///< d [m] tendons: distance of the tendons from the backbone, in (0, the longest section]
  double stretch = 0.2;             ///< tendons: lengths in rest (1 -/+ stretch) [m / m], in (0, 1)
  /// Per-section scale of the arc the actuators set [m / m], size sections, each > 0;
  /// empty: none. Section i keeps its bend angle and plane and is length_scale[i] times
  /// as long (a length calibration error; perturbation.hpp). It scales the reach bound too.
  std::vector<double> length_scale;
  /// Per-section offset of the bending plane [rad], size sections, finite; empty: none.
  /// Section i bends in the plane at phi + phi_offset[i] (a twist of its mounting, or of
  /// its tendons' routing, that the actuators do not know of).
  std::vector<double> phi_offset;
  std::string name;                 ///< robot name; empty: "continuum-<N>x<l in mm>" plus "-tendons"

  /// The most sections continuum() builds.
  static constexpr int kMaxSections = 1024;

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
  /// The length [m] of section i (lengths[i], or section_length).
  double length(int i) const { return lengths.empty() ? section_length : lengths[static_cast<std::size_t>(i)]; }

  /// STIFF-FLOP-like arm: 3 modules of 50 mm driven by 3 chamber lengths each (9
  /// actuators), chambers 10 mm from the axis, lengths in 50 mm x [0.8, 1.2].
  static ContinuumParams stiff_flop();
  /// `sections` sections of 40 mm bent by (theta, phi), theta in [0, pi/2].
  static ContinuumParams bend_40mm(int sections);
  /// A named preset: "stiff_flop", "2x40" or "3x40" (bend_40mm(2), bend_40mm(3)).
  /// Throws std::invalid_argument naming `preset` and listing the names.
  static ContinuumParams preset(const std::string& name);
};

/// The arc of one constant-curvature section. The bend angle is stored rather than the
/// curvature so that a straight section (theta = 0) needs no division.
struct ArcParams {
  double theta = 0.0;   ///< bend angle kappa l [rad]; negative bends towards phi + pi
  double phi = 0.0;     ///< bending-plane angle [rad] from the section's x axis
  double length = 0.0;  ///< arc length l [m]
  /// Curvature kappa = theta / l [1/m] (0 for a section of zero length).
  double kappa() const { return length != 0.0 ? theta / length : 0.0; }
};

/// The transform from a section's base frame to its end frame, twist-free:
/// rotation Rz(phi) Ry(theta) Rz(-phi), translation
/// (l / theta) (cos phi (1 - cos theta), sin phi (1 - cos theta), sin theta), which is
/// (0, 0, l) at theta = 0. `s` in [0, 1] gives the frame at arc length s l. Smooth at
/// theta = 0: below |theta| = 1e-4 the ratios use their series.
Eigen::Isometry3d arc_transform(const ArcParams& arc, double s = 1.0);

/// Tendon lengths [m] -> arc: l = their mean, theta = kappa l and phi from
/// l_i = l (1 - kappa d cos(sigma_i - phi)), sigma_i = 2 pi (i - 1) / 3, d = tendon_radius [m].
/// Equal lengths give theta = 0, phi = 0.
ArcParams arc_from_tendons(double l1, double l2, double l3, double tendon_radius);
/// Arc -> the three tendon lengths [m] (the inverse of arc_from_tendons).
Eigen::Vector3d tendons_from_arc(const ArcParams& arc, double tendon_radius);

/// A constant-curvature continuum arm: the first section starts at the base
/// origin along +z, the tip is the end of the last one. Immutable; workspaces
/// hold no state of their own, so evaluation is thread-safe.
class ContinuumModel : public ForwardModel {
 public:
  /// Validates params (std::invalid_argument naming the field).
  explicit ContinuumModel(ContinuumParams params);

  /// Tendon lengths must stay > 0 (std::invalid_argument naming `lower` and the index).
  void check_limits(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) const override;
  int n_joints() const override;
  std::unique_ptr<ForwardModelWorkspace> workspace() const override;
  std::string kind() const override { return "continuum"; }
  /// True: the tip frame is the end frame of the last section (frame()).
  bool has_orientation() const override { return true; }
  /// Origin: the base; reach: the sum of the section lengths (an arc is never
  /// longer than its chord), for tendons the longest lengths the limits allow.
  std::optional<ReachBound> reach_bound(const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper) const override;
  std::string content() const override;

  const ContinuumParams& params() const { return params_; }
  /// Actuators per section: 2 (bend) or 3 (tendons).
  int per_section() const { return params_.actuation == ContinuumActuation::Bend ? 2 : 3; }
  /// The arc of section i for actuator values q, size n_joints (unchecked).
  ArcParams arc(const Eigen::VectorXd& q, int i) const;
  /// The frame at the end of each section for q: size sections.
  std::vector<Eigen::Isometry3d> section_frames(const Eigen::VectorXd& q) const;
  /// Tip position [m] for q, size n_joints (unchecked).
  Eigen::Vector3d tip(const Eigen::VectorXd& q) const;
  /// Tip frame for q, size n_joints (unchecked): the product of the sections' arc_transform,
  /// twist-free: its z axis is the backbone's tangent at the tip, and x, y are the base's
  /// x, y carried along each arc without turning about the backbone (so a straight arm's
  /// tip frame is the base frame moved by the arm's length along z). Its translation is tip(q),
  /// bit for bit; it equals section_frames(q).back() to rounding.
  Eigen::Isometry3d frame(const Eigen::VectorXd& q) const;
  /// Base, `per_section` points along each arc (its end last), shape 3 x (1 + sections * per_section).
  Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int per_section) const;

 private:
  ContinuumParams params_;
};

/// The parameters of a robot built by Robot::continuum, or nullptr for any other model.
const ContinuumParams* continuum_params(const Robot& robot);

}  // namespace marl_ik
