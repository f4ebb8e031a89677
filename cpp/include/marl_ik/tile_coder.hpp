#pragma once
/// \file tile_coder.hpp
/// Tile coding of the tip position in spherical coordinates (R, phi, theta).

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace marl_ik {

class Robot;

/// How the tilings are shifted against each other (Sutton & Barto 2nd ed., 9.5.4).
enum class OffsetMode {
  Uniform,     ///< tiling k is shifted by k/T of a tile in every dimension
  Asymmetric,  ///< tiling k is shifted by k*(1, 3, 5)/T of a tile, modulo one tile
};

/// The box in spherical coordinates that the tilings cover. R [m] is the
/// distance from the origin, phi [rad] the azimuth in [0, 2 pi) (periodic) and
/// theta [rad] the zenith angle from the +z axis, in [0, pi].
struct SphericalRanges {
  double r_min = 0.0;         ///< [m]
  double r_max = 1.0;         ///< [m]
  double theta_min = 0.0;     ///< [rad]
  double theta_max = M_PI;    ///< [rad]

  /// Ranges that hold every tip position of `samples` random in-limit joint
  /// vectors (fixed seed, so the same robot always gives the same ranges),
  /// widened by `margin` of the span on each side and clamped to valid values.
  static SphericalRanges estimate(const Robot& robot, const Eigen::Vector3d& origin,
                                  int samples = 4096, double margin = 0.02);
};

/// Maps a tip position to one active tile per tiling. Dimensions are
/// (R, phi) for planar arms and (R, phi, theta) otherwise. A non-periodic
/// dimension with n > 1 tiles has n + 1 tile positions per tiling, so that a
/// shifted tiling still covers the whole range; phi wraps around; a dimension
/// with a single tile is not shifted. Immutable and thread-safe.
class TileCoder {
 public:
  /// The most features (tilings x tiles per tiling) a coder may have: feature and
  /// weight indices are 32-bit, and each feature costs every agent one weight per action.
  static constexpr int64_t kMaxFeatures = int64_t{1} << 24;

  /// tiles: (n_r, n_phi, n_theta), each >= 1; n_theta is ignored when planar.
  /// Throws std::invalid_argument naming `tilings` or `tiles` if they give more
  /// than kMaxFeatures features.
  TileCoder(int tilings, const std::array<int, 3>& tiles, const SphericalRanges& ranges,
            const Eigen::Vector3d& origin, bool planar, OffsetMode offsets);

  /// Number of tilings T.
  int tilings() const { return tilings_; }
  /// Number of state dimensions: 2 (planar) or 3.
  int dims() const { return dims_; }
  /// Tiles in one tiling (the product of the tile positions per dimension).
  int tiles_per_tiling() const { return tiles_per_tiling_; }
  /// Total number of features: tilings() * tiles_per_tiling().
  int n_features() const { return tilings_ * tiles_per_tiling_; }
  /// Tile offsets in fractions of a tile width, shape (T, dims).
  const Eigen::MatrixXd& offsets() const { return offsets_; }
  /// Tile widths per dimension [m, rad, rad], size dims.
  const Eigen::VectorXd& widths() const { return widths_; }
  const SphericalRanges& ranges() const { return ranges_; }
  const Eigen::Vector3d& origin() const { return origin_; }

  /// (R [m], phi [rad] in [0, 2 pi), theta [rad] in [0, pi]) of p [m] about the origin.
  Eigen::Vector3d spherical(const Eigen::Vector3d& p) const;
  /// Writes the T active feature indices of position p [m] into `features`
  /// (size tilings()); feature = tiling * tiles_per_tiling() + tile.
  void active_features(const Eigen::Vector3d& p, int32_t* features) const;
  /// Convenience: the active features as a vector of size tilings().
  std::vector<int32_t> active_features(const Eigen::Vector3d& p) const;

 private:
  int tilings_;
  int dims_;
  std::array<int, 3> tiles_;      // tiles per dimension as configured
  std::array<int, 3> positions_;  // tile positions per dimension in one tiling
  std::array<int, 3> stride_;     // index stride per dimension
  int tiles_per_tiling_;
  SphericalRanges ranges_;
  Eigen::Vector3d origin_;
  Eigen::VectorXd lows_, widths_;  // per dimension
  Eigen::MatrixXd offsets_;        // T x dims, in tile widths
};

}  // namespace marl_ik
