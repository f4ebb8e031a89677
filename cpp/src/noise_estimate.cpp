// Measuring a tip sensor's noise (noise_estimate.hpp): repeated observations of one pose,
// robust outlier rejection, the pooled standard deviation and its chi-square interval.
#include "marl_ik/noise_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "marl_ik/errors.hpp"
#include "marl_ik/sensing.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

}  // namespace

double chi_square_quantile(int df, double p) {
  if (df < 1) detail::fail("df must be >= 1, got ", df);
  if (!(p > 0.0 && p < 1.0)) detail::fail("p must be in (0, 1), got ", p);
  return noncentral_chi2_quantile(df, 0.0, p);  // noncentrality 0: the central law (sensing.hpp)
}

NoiseEstimate estimate_sensor_noise(const Robot& robot, const Eigen::VectorXd& q, int n, double confidence) {
  if (n < 2) detail::fail("n must be >= 2 (observations of one pose), got ", n);
  if (!(confidence > 0.0 && confidence < 1.0)) detail::fail("confidence must be in (0, 1), got ", confidence);
  detail::require_size("q", q.size(), robot.n_joints());
  detail::require_finite("q", q);
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    if (q(j) < robot.lower()(j) || q(j) > robot.upper()(j)) {
      detail::fail("q[", j, "] must be within the limits [", robot.lower()(j), ", ", robot.upper()(j), "], got ",
                   q(j));
    }
  }
  NoiseEstimate out;
  out.confidence = confidence;
  out.dims = robot.dims();
  const int k = out.dims;
  ForwardKinematics fk(robot);
  std::vector<Eigen::Vector3d> seen;
  seen.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    try {
      seen.push_back(fk.position(q));
    } catch (const LostMeasurement&) {
      ++out.lost;
    }
  }
  if (seen.size() < 2) {
    detail::fail("robot '", robot.name(), "': its fk gave ", seen.size(), " finite tip(s) in ", n,
                 " observations of q (", out.lost, " lost): at least 2 are needed to estimate the noise");
  }
  Eigen::Vector3d med = Eigen::Vector3d::Zero();
  std::vector<double> column(seen.size()), deviations;
  for (int j = 0; j < k; ++j) {
    for (std::size_t i = 0; i < seen.size(); ++i) column[i] = seen[i](j);
    med(j) = median(column);
  }
  for (const auto& x : seen) {
    for (int j = 0; j < k; ++j) deviations.push_back(std::abs(x(j) - med(j)));
  }
  const double limit = 5.0 * 1.4826 * median(deviations);
  std::vector<Eigen::Vector3d> kept;
  for (const auto& x : seen) {
    double worst = 0.0;
    for (int j = 0; j < k; ++j) worst = std::max(worst, std::abs(x(j) - med(j)));
    if (worst > limit) {
      ++out.outliers;
    } else {
      kept.push_back(x);
    }
  }
  if (kept.size() < 2) {  // cannot happen: at least half the deviations are within the median's
    detail::fail("robot '", robot.name(), "': only ", kept.size(), " of ", seen.size(),
                 " finite observations are not outliers: at least 2 are needed to estimate the noise");
  }
  out.observations = static_cast<int>(kept.size());
  for (const auto& x : kept) out.mean += x;
  out.mean /= static_cast<double>(kept.size());
  double squares = 0.0;
  for (const auto& x : kept) {
    for (int j = 0; j < k; ++j) squares += (x(j) - out.mean(j)) * (x(j) - out.mean(j));
  }
  const int df = k * (out.observations - 1);
  out.sigma = std::sqrt(squares / df);
  const double alpha = 1.0 - confidence;
  out.sigma_low = out.sigma * std::sqrt(df / chi_square_quantile(df, 1.0 - 0.5 * alpha));
  out.sigma_high = out.sigma * std::sqrt(df / chi_square_quantile(df, 0.5 * alpha));
  return out;
}

NoiseEstimate estimate_sensor_noise(const Robot& robot, int n, double confidence) {
  return estimate_sensor_noise(robot, robot.rest(), n, confidence);
}

}  // namespace marl_ik
