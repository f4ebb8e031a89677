#pragma once
/// \file noise_estimate.hpp
/// Measuring a tip sensor's noise from repeated observations of one pose (issue 18): what a
/// user who does not know SolverConfig::sensor_noise can set it to (docs/sensing.md,
/// "Measuring the noise").

#include <Eigen/Core>

#include "marl_ik/robot.hpp"

namespace marl_ik {

/// The noise of a tip sensor, measured at one pose.
struct NoiseEstimate {
  double sigma = 0.0;        ///< [m] pooled per-coordinate standard deviation of the kept observations
  double sigma_low = 0.0;    ///< [m] lower end of its confidence interval (chi-square, two-sided)
  double sigma_high = 0.0;   ///< [m] upper end of it
  double confidence = 0.95;  ///< of [sigma_low, sigma_high]
  int observations = 0;      ///< observations kept: finite and not outliers
  int lost = 0;              ///< observations lost: fk gave a non-finite tip (LostMeasurement)
  int outliers = 0;          ///< finite observations dropped: beyond 5 robust sigmas of the median
  int dims = 3;              ///< coordinates measured: 2 for a planar arm, else 3
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< [m] mean tip of the kept observations
};

/// Observes the tip of `robot` at `q` (size n_joints, finite, within the limits) `n` >= 2
/// times without moving (n fk calls) and estimates the noise: the componentwise median m and
/// the robust scale s = 1.4826 x the median of |x_j - m_j| over every observation and
/// measured coordinate; an observation farther than 5 s from m in any coordinate is an
/// outlier (a glitch) and is dropped (s = 0: any that differs from m). sigma^2 is the pooled
/// per-coordinate variance of the rest, with df = dims x (kept - 1) degrees of freedom; the
/// interval at `confidence` in (0, 1) is sigma x sqrt(df / chi2_df(1 - a/2)) ..
/// sigma x sqrt(df / chi2_df(a/2)), a = 1 - confidence (exact for Gaussian noise).
/// Throws std::invalid_argument naming the argument: n < 2, q of the wrong size, not finite
/// or outside the limits, a confidence outside (0, 1), or `robot` when fewer than 2
/// observations are left (fk lost nearly every measurement). fk's other exceptions pass through.
NoiseEstimate estimate_sensor_noise(const Robot& robot, const Eigen::VectorXd& q, int n = 30,
                                    double confidence = 0.95);
/// As above, at the robot's rest pose.
NoiseEstimate estimate_sensor_noise(const Robot& robot, int n = 30, double confidence = 0.95);

/// The quantile at p in (0, 1) of the chi-square distribution with df >= 1 degrees of
/// freedom (sensing.hpp's noncentral_chi2_quantile at noncentrality 0, to a relative 1e-12).
double chi_square_quantile(int df, double p);

}  // namespace marl_ik
