#include "marl_ik/sensing.hpp"

#include <algorithm>
#include <cmath>

namespace marl_ik {

namespace {
/// An observation farther than this many sigma from the median (in any coordinate) is a glitch.
constexpr double kOutlierSigmas = 5.0;
/// A single observation within radius + kTriggerSigmas x sigma starts a confirmation.
constexpr double kTriggerSigmas = 3.0;
/// The first look of a confirmation.
constexpr int kFirstLook = 3;
}  // namespace

double normal_quantile(double p) {
  // Acklam's approximation, then one Halley step on erfc.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  double x;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - lo) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

double chi_quantile(int k, double p) {
  const double z = normal_quantile(p);
  const double h = 2.0 / (9.0 * k);
  const double w = 1.0 - h + z * std::sqrt(h);
  return std::sqrt(k * w * w * w);
}

Sensing::Sensing(const SolverConfig& config, int dims_) : sigma(config.sensor_noise), dims(dims_),
                                                          max_n(config.max_confirmations) {
  if (!noisy()) return;
  int looks = 0;
  for (int n = 0; n < max_n; n = next_look(n)) ++looks;
  const double p = 1.0 - (1.0 - config.confidence) / std::max(looks, 1);
  z = normal_quantile(p);
  c = chi_quantile(dims, p);
  trigger = kTriggerSigmas * sigma;
}

double Sensing::best_bound() const { return z * sigma / std::sqrt(static_cast<double>(max_n)); }

int Sensing::next_look(int n) const { return std::min(max_n, n < kFirstLook ? kFirstLook : 2 * n); }

PoseEstimate estimate_pose(const Sensing& s, const std::vector<Eigen::Vector3d>& tips, const Eigen::Vector3d& target) {
  PoseEstimate e;
  const std::size_t m = tips.size();
  std::vector<char> keep(m, 1);
  if (m >= 3) {
    Eigen::Vector3d median;
    std::vector<double> v(m);
    for (int i = 0; i < 3; ++i) {
      for (std::size_t j = 0; j < m; ++j) v[j] = tips[j][i];
      std::nth_element(v.begin(), v.begin() + static_cast<long>(m / 2), v.end());
      median[i] = v[m / 2];
    }
    for (std::size_t j = 0; j < m; ++j) {
      if (((tips[j] - median).cwiseAbs().array() > kOutlierSigmas * s.sigma).any()) keep[j] = 0;
    }
  }
  for (std::size_t j = 0; j < m; ++j) {
    if (keep[j]) {
      e.mean += tips[j];
      ++e.n;
    } else {
      ++e.outliers;
    }
  }
  if (e.n == 0) return e;
  e.mean /= e.n;
  const double n = e.n;
  e.raw = (e.mean - target).head(s.dims).norm();
  e.sd = s.sigma / std::sqrt(n);
  e.distance = std::sqrt(std::max(0.0, e.raw * e.raw - s.dims * s.sigma * s.sigma / n));
  e.upper = e.raw + s.z * e.sd;
  e.lower = e.raw - s.c * e.sd;
  return e;
}

}  // namespace marl_ik
