#pragma once
/// \file sensing.hpp
/// Noisy tip measurements (SolverConfig::sensor_noise > 0): the statistical test that a
/// pose is within the radius, from repeated observations of it (docs/sensing.md).
///
/// The estimator. n observations of one pose, each the true tip plus Gaussian noise of
/// standard deviation sigma per coordinate (k coordinates: 2 for planar arms, else 3),
/// outliers (glitches) removed against their componentwise median; m is their mean and
/// D = |m - target|. The true distance d satisfies d <= D + z sigma / sqrt(n) with
/// probability >= the confidence for every d: the projection of m - tip on the direction
/// tip - target is N(0, sigma^2 / n) and D is at least that projection plus d. That is the
/// test of "reached". D itself is biased upwards (E D^2 = d^2 + k sigma^2 / n), so the
/// reported estimate is sqrt(max(0, D^2 - k sigma^2 / n)), with standard error
/// sigma / sqrt(n). A pose is refuted (clearly outside) when D - c sigma / sqrt(n) > radius,
/// c the confidence quantile of the chi distribution with k degrees of freedom
/// (|m - tip| <= c sigma / sqrt(n)). The looks come at n = 3, 6, 12, ... up to
/// max_confirmations; z and c are taken at 1 - (1 - confidence) / looks (Bonferroni), so
/// that looking again does not spend the confidence.

#include <Eigen/Core>

#include <vector>

#include "marl_ik/config.hpp"

namespace marl_ik {

/// The standard normal quantile at p in (0, 1) (Acklam's rational approximation, refined).
double normal_quantile(double p);
/// The quantile at p of the chi distribution with k degrees of freedom (Wilson-Hilferty).
double chi_quantile(int k, double p);

/// The sensing settings of a solve, derived from the config once.
struct Sensing {
  double sigma = 0.0;   ///< [m] sensor_noise; 0: exact measurements (nothing here is used)
  int dims = 3;         ///< coordinates measured: 2 (planar) or 3
  int max_n = 64;       ///< max_confirmations
  double z = 0.0;       ///< one-sided normal quantile per look
  double c = 0.0;       ///< chi_dims quantile per look
  double trigger = 0.0; ///< [m] a single observation within radius + trigger starts a confirmation
  Sensing() = default;
  Sensing(const SolverConfig& config, int dims);
  bool noisy() const { return sigma > 0.0; }
  /// The smallest upper bound the budget of one confirmation can reach: z sigma / sqrt(max_n) [m].
  double best_bound() const;
  /// The next look after n observations (3, 6, 12, ..., max_n).
  int next_look(int n) const;
};

/// What repeated observations of one pose say.
struct PoseEstimate {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< [m] mean of the inliers
  int n = 0;                ///< inliers used
  int outliers = 0;         ///< observations rejected against the median
  double raw = 0.0;         ///< [m] D = |mean - target|
  double distance = 0.0;    ///< [m] bias-corrected estimate sqrt(max(0, D^2 - k sigma^2 / n))
  double sd = 0.0;          ///< [m] sigma / sqrt(n)
  double upper = 0.0;       ///< [m] D + z sd: the distance is below it at the confidence
  double lower = 0.0;       ///< [m] D - c sd
};

/// The estimate from observations `tips` of one pose (outliers beyond 5 sigma of the
/// componentwise median dropped when there are at least 3).
PoseEstimate estimate_pose(const Sensing& s, const std::vector<Eigen::Vector3d>& tips, const Eigen::Vector3d& target);

}  // namespace marl_ik
