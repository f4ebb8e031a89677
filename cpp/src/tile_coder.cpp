#include "marl_ik/tile_coder.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "marl_ik/robot.hpp"
#include "validation.hpp"

namespace marl_ik {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
}

SphericalRanges SphericalRanges::estimate(const Robot& robot, const Eigen::Vector3d& origin,
                                          int samples, double margin) {
  if (samples < 1) detail::fail("samples must be >= 1, got ", samples);
  std::mt19937_64 rng(0x5eedULL);
  ForwardKinematics fk(robot);
  Eigen::VectorXd q = robot.rest();
  double r_lo = INFINITY, r_hi = 0.0, t_lo = M_PI, t_hi = 0.0;
  for (int s = 0; s <= samples; ++s) {
    if (s > 0) {  // sample 0 is the rest pose
      for (int j : robot.active_joints()) {
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
        q[j] = robot.lower()[j] + u * (robot.upper()[j] - robot.lower()[j]);
      }
    }
    const Eigen::Vector3d d = fk.position(q) - origin;
    const double r = d.norm();
    const double t = r > 0.0 ? std::acos(std::clamp(d.z() / r, -1.0, 1.0)) : 0.0;
    r_lo = std::min(r_lo, r);
    r_hi = std::max(r_hi, r);
    t_lo = std::min(t_lo, t);
    t_hi = std::max(t_hi, t);
  }
  const double r_pad = margin * std::max(r_hi - r_lo, 1e-6);
  const double t_pad = margin * std::max(t_hi - t_lo, 1e-6);
  SphericalRanges out;
  out.r_min = std::max(0.0, r_lo - r_pad);
  out.r_max = r_hi + r_pad;
  out.theta_min = std::max(0.0, t_lo - t_pad);
  out.theta_max = std::min(M_PI, t_hi + t_pad);
  return out;
}

TileCoder::TileCoder(int tilings, const std::array<int, 3>& tiles, const SphericalRanges& ranges,
                     const Eigen::Vector3d& origin, bool planar, OffsetMode offsets)
    : tilings_(tilings), dims_(planar ? 2 : 3), tiles_(tiles), ranges_(ranges), origin_(origin) {
  if (tilings < 1) detail::fail("tilings must be >= 1, got ", tilings);
  const char* names[3] = {"tiles[0] (n_r)", "tiles[1] (n_phi)", "tiles[2] (n_theta)"};
  for (int d = 0; d < dims_; ++d) {
    if (tiles[d] < 1) detail::fail(names[d], " must be >= 1, got ", tiles[d]);
  }
  detail::require_finite("origin", origin);
  if (!(ranges.r_max > ranges.r_min) || !std::isfinite(ranges.r_max) || ranges.r_min < 0.0)
    detail::fail("ranges: need 0 <= r_min < r_max, got [", ranges.r_min, ", ", ranges.r_max, "]");
  if (!planar && !(ranges.theta_max > ranges.theta_min && ranges.theta_min >= 0.0 &&
                   ranges.theta_max <= M_PI + 1e-12))
    detail::fail("ranges: need 0 <= theta_min < theta_max <= pi, got [", ranges.theta_min, ", ",
                 ranges.theta_max, "]");

  lows_.resize(dims_);
  widths_.resize(dims_);
  lows_[0] = ranges.r_min;
  widths_[0] = (ranges.r_max - ranges.r_min) / tiles[0];
  lows_[1] = 0.0;
  widths_[1] = kTwoPi / tiles[1];
  if (dims_ == 3) {
    lows_[2] = ranges.theta_min;
    widths_[2] = (ranges.theta_max - ranges.theta_min) / tiles[2];
  }
  // Counted in 64 bits: the feature indices are int32, so their number must fit.
  int64_t per_tiling = 1;
  for (int d = 0; d < dims_; ++d) {
    const bool periodic = d == 1;
    const int64_t positions = (periodic || tiles[d] == 1) ? int64_t{tiles[d]} : int64_t{tiles[d]} + 1;
    if (positions > kMaxFeatures || per_tiling * positions > kMaxFeatures) {
      detail::fail("tiles (", tiles[0], ", ", tiles[1], ", ", tiles[2], ") give more than ", kMaxFeatures,
                   " tiles per tiling");
    }
    positions_[d] = static_cast<int>(positions);
    stride_[d] = static_cast<int>(per_tiling);
    per_tiling *= positions;
  }
  if (per_tiling * tilings > kMaxFeatures) {
    detail::fail("tilings (", tilings, ") x ", per_tiling, " tiles per tiling = ", per_tiling * tilings,
                 " features, more than the ", kMaxFeatures, " allowed");
  }
  tiles_per_tiling_ = static_cast<int>(per_tiling);
  offsets_.resize(tilings_, dims_);
  for (int k = 0; k < tilings_; ++k) {
    for (int d = 0; d < dims_; ++d) {
      const double displacement = offsets == OffsetMode::Uniform ? 1.0 : 2.0 * d + 1.0;
      const double o = std::fmod(k * displacement / tilings_, 1.0);
      offsets_(k, d) = tiles[d] == 1 ? 0.0 : o;
    }
  }
}

Eigen::Vector3d TileCoder::spherical(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - origin_;
  const double r = d.norm();
  double phi = std::atan2(d.y(), d.x());
  if (phi < 0.0) phi += kTwoPi;
  if (phi >= kTwoPi) phi -= kTwoPi;
  const double theta = r > 0.0 ? std::acos(std::clamp(d.z() / r, -1.0, 1.0)) : 0.0;
  return {r, phi, theta};
}

void TileCoder::active_features(const Eigen::Vector3d& p, int32_t* features) const {
  const Eigen::Vector3d s = spherical(p);
  double u[3];
  for (int d = 0; d < dims_; ++d) u[d] = (s[d] - lows_[d]) / widths_[d];
  for (int k = 0; k < tilings_; ++k) {
    int tile = 0;
    for (int d = 0; d < dims_; ++d) {
      // A tiling shifted by +o tiles covers [low - o w, ...]: its index is floor(u + o).
      int i = static_cast<int>(std::floor(u[d] + offsets_(k, d)));
      if (d == 1) {
        i %= positions_[d];
        if (i < 0) i += positions_[d];
      } else {
        i = std::clamp(i, 0, positions_[d] - 1);
      }
      tile += i * stride_[d];
    }
    features[k] = k * tiles_per_tiling_ + tile;
  }
}

std::vector<int32_t> TileCoder::active_features(const Eigen::Vector3d& p) const {
  std::vector<int32_t> out(tilings_);
  active_features(p, out.data());
  return out;
}

}  // namespace marl_ik
