#pragma once
/// \file sensing.hpp
/// Noisy tip measurements (SolverConfig::sensor_noise > 0): the statistical test that a
/// pose is within the radius, from repeated observations of it (docs/sensing.md).
///
/// The estimator. n fresh observations of one pose (not the one that chose it: that one is
/// biased towards the target), each the true tip plus Gaussian noise of
/// standard deviation sigma per coordinate (k coordinates: 2 for planar arms, else 3),
/// outliers (glitches) removed against their componentwise median; m is their mean and
/// D = |m - target|. n D^2 / sigma^2 is noncentral chi-square with k degrees of freedom
/// and noncentrality n d^2 / sigma^2 (d the true distance), stochastically increasing in d.
/// The test of "reached" after n observations at look i: n D^2 / sigma^2 <= the alpha_i
/// quantile of that law at d = radius; for every d >= radius it accepts with probability
/// <= alpha_i. The looks come at n = 3, 6, 12, ... up to max_confirmations; the alpha_i sum
/// to 1 - confidence (the union bound over the looks), so that looking again does not spend
/// the confidence. D itself is biased upwards (E D^2 = d^2 + k sigma^2 / n), so the reported
/// estimate is sqrt(max(0, D^2 - k sigma^2 / n)), with standard error sigma / sqrt(n). A pose
/// is refuted (clearly outside) when D - c sigma / sqrt(n) > radius, c the Bonferroni
/// quantile of the chi distribution with k degrees of freedom (|m - tip| <= c sigma / sqrt(n)).

#include <Eigen/Core>

#include <vector>

#include "marl_ik/config.hpp"

namespace marl_ik {

/// The standard normal quantile at p in (0, 1) (Acklam's rational approximation, refined).
double normal_quantile(double p);
/// The quantile at p of the chi distribution with k degrees of freedom (Wilson-Hilferty).
double chi_quantile(int k, double p);
/// P(X <= x) for X noncentral chi-square with k >= 1 degrees of freedom and noncentrality
/// lambda >= 0 (the Poisson mixture of central chi-square laws).
double noncentral_chi2_cdf(int k, double lambda, double x);
/// The quantile at p in (0, 1) of that law (bisection on the cdf to a relative 1e-12).
double noncentral_chi2_quantile(int k, double lambda, double p);

/// The sensing settings of a solve, derived from the config once.
struct Sensing {
  double sigma = 0.0;   ///< [m] sensor_noise; 0: exact measurements (nothing here is used)
  int dims = 3;         ///< coordinates measured: 2 (planar) or 3
  int max_n = 64;       ///< max_confirmations
  double c = 0.0;       ///< chi_dims quantile per look (refutation)
  double trigger = 0.0; ///< [m] a single observation within radius + trigger starts a confirmation
  std::vector<double> alpha;  ///< the false-confirmation probability spent at each look (sums to 1 - confidence)
  int attempt = 1;            ///< the confirmation under way in the solve (1, 2, ...): it spends min(1, 2.25 / attempt^2) alpha
  Sensing() = default;
  Sensing(const SolverConfig& config, int dims);
  bool noisy() const { return sigma > 0.0; }
  /// The next look after n observations (3, 6, 12, ..., max_n).
  int next_look(int n) const;
  /// [m] the largest D = |mean - target| that confirms `radius` [m] after n inlier
  /// observations at look `look` (0-based): sigma sqrt(x / n), x the alpha[look] quantile
  /// of the noncentral chi-square law at d = radius. Negative when nothing confirms.
  double accept_below(int look, int n, double radius) const;
  /// The look size at which a pose at true distance d [m] is expected to be confirmed
  /// within `radius` [m] (E D^2 = d^2 + dims sigma^2 / n below accept_below^2); 2 max_n
  /// when no look can.
  int looks_to_confirm(double d, double radius) const;
  /// Whether the schedule of a first confirmation is expected to confirm `radius` [m] for a
  /// pose at the target (later confirmations spend less; they do not change this).
  bool can_confirm(double radius) const;
  /// [m] the smallest radius max_confirmations observations of a pose at the target are
  /// expected to confirm in a first confirmation.
  double best_bound() const;
  /// Whether a pose whose estimate after n observations is `distance` [m] is expected to
  /// cost more observations to confirm than a step from the mean (which lands about
  /// sigma sqrt(dims / n) from the target) and its own confirmation.
  bool step_on(double distance, int n, double radius) const;
};

/// What repeated observations of one pose say.
struct PoseEstimate {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< [m] mean of the inliers
  int n = 0;                ///< inliers used
  int outliers = 0;         ///< observations rejected against the median
  double raw = 0.0;         ///< [m] D = |mean - target|
  double distance = 0.0;    ///< [m] bias-corrected estimate sqrt(max(0, D^2 - k sigma^2 / n))
  double sd = 0.0;          ///< [m] sigma / sqrt(n)
  double lower = 0.0;       ///< [m] D - c sd
};

/// The estimate from observations `tips` of one pose (outliers beyond 5 sigma of the
/// componentwise median dropped when there are at least 3).
PoseEstimate estimate_pose(const Sensing& s, const std::vector<Eigen::Vector3d>& tips, const Eigen::Vector3d& target);

/// Whether estimate `e` confirms `radius` [m] at look `look` (0-based) of the schedule.
/// Never when no look is expected to confirm even a pose at the target (can_confirm): the
/// test is then valid but has no power, and a confirmation would be mostly luck.
inline bool confirms(const Sensing& s, const PoseEstimate& e, int look, double radius) {
  return e.n > 0 && s.can_confirm(radius) && e.raw <= s.accept_below(look, e.n, radius);
}

}  // namespace marl_ik
