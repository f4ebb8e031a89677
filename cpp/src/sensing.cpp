#include "marl_ik/sensing.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace marl_ik {

namespace {
/// An observation farther than this many sigma from the median (in any coordinate) is a glitch.
constexpr double kOutlierSigmas = 5.0;
/// A single observation within radius + kTriggerSigmas x sigma starts a confirmation.
constexpr double kTriggerSigmas = 2.0;
/// The first confirmation of a solve spends 1 - confidence; the j-th min(1, (kFullAttempts / j)^2) of it.
constexpr double kFullAttempts = 1.5;
/// The first look of a confirmation.
constexpr int kFirstLook = 3;
/// Above this noncentrality the test is the projection bound D + z sigma / sqrt(n) <= radius
/// (valid for every d, slightly conservative; the Poisson mixture would need many terms).
constexpr double kExactBelow = 2000.0;

/// The regularized lower incomplete gamma function P(a, x), a > 0 (series below a + 1, else
/// Lentz's continued fraction for its complement).
double gamma_p(double a, double x) {
  if (!(x > 0.0)) return 0.0;
  const double front = std::exp(-x + a * std::log(x) - std::lgamma(a));
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int i = 1; i < 10000 && term > sum * 1e-17; ++i) {
      term *= x / (a + i);
      sum += term;
    }
    return std::min(1.0, sum * front);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, cf = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    cf = b + an / cf;
    if (std::abs(cf) < tiny) cf = tiny;
    d = 1.0 / d;
    const double del = d * cf;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return std::max(0.0, 1.0 - front * h);
}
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

double noncentral_chi2_cdf(int k, double lambda, double x) {
  if (!(x > 0.0)) return 0.0;
  const double half = 0.5 * std::max(lambda, 0.0);
  if (half == 0.0) return gamma_p(0.5 * k, 0.5 * x);
  // Poisson(half) weights over j, each times P(k / 2 + j, x / 2); the terms beyond
  // half + 12 sqrt(half) + 30 weigh less than 1e-30.
  const int last = static_cast<int>(half + 12.0 * std::sqrt(half) + 30.0);
  double sum = 0.0;
  for (int j = 0; j <= last; ++j) {
    const double w = std::exp(-half + j * std::log(half) - std::lgamma(j + 1.0));
    sum += w * gamma_p(0.5 * k + j, 0.5 * x);
  }
  return std::min(1.0, sum);
}

double noncentral_chi2_quantile(int k, double lambda, double p) {
  double lo = 0.0, hi = k + lambda + 20.0 * std::sqrt(2.0 * (k + 2.0 * lambda)) + 20.0;
  while (noncentral_chi2_cdf(k, lambda, hi) < p) hi *= 2.0;
  while (hi - lo > 1e-12 * hi) {
    const double mid = 0.5 * (lo + hi);
    (noncentral_chi2_cdf(k, lambda, mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Sensing::Sensing(const SolverConfig& config, int dims_) : sigma(config.sensor_noise), dims(dims_),
                                                          max_n(config.max_confirmations) {
  if (!noisy()) return;
  int looks = 0;
  for (int n = 0; n < max_n; n = next_look(n)) ++looks;
  looks = std::max(looks, 1);
  const double spend = 1.0 - config.confidence;
  c = chi_quantile(dims, 1.0 - spend / looks);
  alpha.assign(static_cast<std::size_t>(looks), spend / looks);
  trigger = kTriggerSigmas * sigma;
}

int Sensing::next_look(int n) const { return std::min(max_n, n < kFirstLook ? kFirstLook : 2 * n); }

double Sensing::accept_below(int look, int n, double radius) const {
  if (n <= 0 || alpha.empty()) return -1.0;
  const double share = std::min(1.0, std::pow(kFullAttempts / std::max(attempt, 1), 2.0));
  const double a = share * alpha[static_cast<std::size_t>(std::clamp(look, 0, static_cast<int>(alpha.size()) - 1))];
  const double sd = sigma / std::sqrt(static_cast<double>(n));
  const double lambda = n * radius * radius / (sigma * sigma);
  if (lambda > kExactBelow) return radius - normal_quantile(1.0 - a) * sd;
  // The quantiles of a solve repeat (the same looks and radius): remembered per thread.
  thread_local std::map<std::tuple<int, double, double>, double> cache;
  const auto key = std::make_tuple(dims, lambda, a);
  auto it = cache.find(key);
  if (it == cache.end()) {
    if (cache.size() > 4096) cache.clear();
    it = cache.emplace(key, noncentral_chi2_quantile(dims, lambda, a)).first;
  }
  return sd * std::sqrt(it->second);
}

int Sensing::looks_to_confirm(double d, double radius) const {
  int look = 0;
  for (int n = next_look(0);; n = next_look(n), ++look) {
    const double below = accept_below(look, n, radius);
    if (below > 0.0 && d * d + dims * sigma * sigma / n <= below * below) return n;
    if (n >= max_n) return 2 * max_n;
  }
}

bool Sensing::can_confirm(double radius) const {
  Sensing first = *this;
  first.attempt = 1;
  return first.looks_to_confirm(0.0, radius) <= max_n;
}

double Sensing::best_bound() const {
  double lo = 0.0, hi = sigma;
  while (!can_confirm(hi)) hi *= 2.0;
  while (hi - lo > 1e-2 * hi) {
    const double mid = 0.5 * (lo + hi);
    (can_confirm(mid) ? hi : lo) = mid;
  }
  return hi;
}

bool Sensing::step_on(double distance, int n, double radius) const {
  const double stay = looks_to_confirm(distance, radius) - n;
  const double lands = sigma * std::sqrt(static_cast<double>(dims) / std::max(n, 1));
  const double move = 1 + looks_to_confirm(lands, radius);
  return stay > move;
}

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
  e.lower = e.raw - s.c * e.sd;
  return e;
}

}  // namespace marl_ik
