#pragma once
/// \file surrogate.hpp
/// A forward model learnt from the arm's own observations, for solve_sequence: fitted by
/// least squares to every (pose, tip) pair the arm has shown, it lets the solver find a
/// pose on the model (no motion, no observation) and use the arm only to confirm and
/// correct. It needs no geometry, only the class of the arm:
///
/// - a serial chain of revolute and prismatic joints (a KDL chain without mimic joints):
///   each tip coordinate is multilinear in (1, cos q_j, sin q_j) of every revolute joint
///   and (1, q_j) of every prismatic one, so a linear fit of prod_j (3 or 2) coefficients
///   per coordinate identifies the forward kinematics exactly (docs/algorithm.md);
/// - a planar chain of revolute joints (Robot::planar): the tip is
///   base + sum_k c_k exp(i (q_1 + ... + q_k)) with complex c_k, 2 n + 1 coefficients per
///   coordinate;
/// - a chain of constant-curvature sections bent by (theta, phi) (Robot::continuum with
///   bend actuation): the tip t_1 + R_1 t_2 + R_1 R_2 t_3 + ... is multilinear in each
///   section's 8 rotation functions (1, cos theta, cos 2 phi, ...) and 3 translation
///   functions ((1 - cos theta) / theta cos phi, ...), sum_k 3 x 8^k coefficients (219
///   for three sections); the section lengths and bending-plane offsets are learnt.
///
/// Other arms (tendon-driven continuum arms, a Python function, chains with mimic
/// joints) have no surrogate: SurrogateModel::make returns nothing and solve_sequence
/// uses its memory of observations alone.

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>

#include "marl_ik/robot.hpp"

namespace marl_ik {

/// The function class of a surrogate.
enum class SurrogateBasis {
  Trigonometric,  ///< multilinear in (1, cos q, sin q) / (1, q) per active joint
  PlanarChain,    ///< sum of the unit phasors of the partial joint sums (planar revolute chains)
  ConstantCurvature,  ///< products of the sections' rotation and translation functions (bend actuation)
};

/// A least-squares forward model p(q) ~ W^T phi(q) of the active joints.
class SurrogateModel {
 public:
  /// The most coefficients per coordinate a trigonometric surrogate may have (3^7: seven
  /// revolute joints); longer chains get none (the fit costs O(features^3)).
  static constexpr int kMaxFeatures = 2187;

  /// The surrogate for `robot`, or nothing if its class has none (see the file brief).
  static std::optional<SurrogateModel> make(const Robot& robot);

  SurrogateBasis basis() const { return basis_; }
  /// Coefficients per coordinate.
  int features() const { return static_cast<int>(gram_.rows()); }
  /// Observations added so far.
  long long observations() const { return observations_; }
  /// Observations needed before the fit is determined: features / dims, times a margin.
  long long needed() const;
  /// True once the model has been fitted to at least needed() observations.
  bool ready() const { return fitted_ > 0 && fitted_ >= needed(); }

  /// Adds one observation: q [rad or m], size n_joints (all joints), tip p [m].
  void add(const Eigen::VectorXd& q, const Eigen::Vector3d& p);
  /// Refits to every observation added (a regularised solve of the normal equations).
  void fit();
  /// Observations since the last fit().
  long long unfitted() const { return observations_ - fitted_; }

  /// The model's tip [m] at q (size n_joints); needs a fit.
  Eigen::Vector3d predict(const Eigen::VectorXd& q) const;
  /// The model's tip [m] at q and its Jacobian d tip / d q over the active joints, dims x n_active.
  Eigen::Vector3d predict(const Eigen::VectorXd& q, Eigen::MatrixXd& jacobian) const;

  /// Forgets every observation.
  void clear();

  /// What the fit holds (save/load): sum phi phi^T (features x features, its lower
  /// triangle used), sum phi p^T and the weights (features x dims), and the counts.
  struct State {
    Eigen::MatrixXd gram, moment, weights;
    long long observations = 0, fitted = 0;
  };
  State state() const { return {gram_, moment_, weights_, observations_, fitted_}; }
  /// Restores a state() of the surrogate of the same robot. Throws std::invalid_argument
  /// naming `what` for wrong sizes, non-finite entries or counts out of order.
  void restore(const State& state, const std::string& what);

 private:
  SurrogateModel(const Robot& robot, SurrogateBasis basis, int features);
  /// phi(q), size features; with `d` (features x n_active) also d phi / d q.
  void features_at(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const;
  /// features_at of each basis.
  void planar_features(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const;
  void section_features(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const;
  void joint_features(const Eigen::VectorXd& q, Eigen::VectorXd& phi, Eigen::MatrixXd* d) const;

  SurrogateBasis basis_;
  std::vector<int> active_;      // active joint indices
  std::vector<bool> prismatic_;  // per active joint (trigonometric basis)
  int sections_ = 0;             // constant-curvature basis
  std::vector<int> column_;      // per joint, its column among the active joints, or -1 if locked
  int dims_ = 3;
  Eigen::MatrixXd gram_;   // sum phi phi^T, features x features
  Eigen::MatrixXd moment_; // sum phi p^T, features x dims
  Eigen::MatrixXd weights_;  // features x dims
  long long observations_ = 0;
  long long fitted_ = 0;
};

}  // namespace marl_ik
