// Tests of marl_ik::TileCoder and SphericalRanges: one feature per tiling,
// locality, the periodic azimuth, clamping, offsets and range estimation.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/robot.hpp"
#include "marl_ik/tile_coder.hpp"

namespace {

using marl_ik::OffsetMode;
using marl_ik::Robot;
using marl_ik::SphericalRanges;
using marl_ik::TileCoder;

using marl_ik::testing::contains;
using marl_ik::testing::error_message;

/// Table 1 tiling of the planar arm: R in [0, 1] m with 40 tiles, 24 azimuth tiles.
TileCoder planar_coder(int tilings = 4, OffsetMode mode = OffsetMode::Uniform) {
  return TileCoder(tilings, {40, 24, 1}, SphericalRanges{0.0, 1.0, 0.0, M_PI}, Eigen::Vector3d::Zero(),
                   true, mode);
}

/// A 3-D coder about a shifted origin, every dimension split.
TileCoder spatial_coder(int tilings = 8, OffsetMode mode = OffsetMode::Uniform) {
  return TileCoder(tilings, {10, 12, 8}, SphericalRanges{0.1, 1.3, 0.2, 2.8},
                   Eigen::Vector3d(0.1, 0.2, 0.3), false, mode);
}

/// The point at spherical (r, phi, theta) about `origin`.
Eigen::Vector3d from_spherical(double r, double phi, double theta,
                               const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  return origin + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                      std::sin(theta) * std::sin(phi), std::cos(theta));
}

/// Number of active features the two positions have in common.
int shared_features(const TileCoder& coder, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const auto fa = coder.active_features(a);
  const auto fb = coder.active_features(b);
  int shared = 0;
  for (int32_t f : fa) shared += static_cast<int>(std::count(fb.begin(), fb.end(), f));
  return shared;
}

void expect_one_feature_per_tiling(const TileCoder& coder, const Eigen::Vector3d& p) {
  const auto features = coder.active_features(p);
  ASSERT_EQ(static_cast<int>(features.size()), coder.tilings());
  for (int k = 0; k < coder.tilings(); ++k) {
    EXPECT_GE(features[k], k * coder.tiles_per_tiling()) << "tiling " << k;
    EXPECT_LT(features[k], (k + 1) * coder.tiles_per_tiling()) << "tiling " << k;
  }
}

// --- shape ----------------------------------------------------------------------

TEST(TileCoder, PlanarCoderHasTwoDimensionsAndIgnoresThetaTiles) {
  const TileCoder coder(4, {40, 24, 7}, SphericalRanges{}, Eigen::Vector3d::Zero(), true,
                        OffsetMode::Uniform);
  EXPECT_EQ(coder.dims(), 2);
  EXPECT_EQ(coder.tilings(), 4);
  // R is not periodic: 40 + 1 positions; phi wraps: 24 positions.
  EXPECT_EQ(coder.tiles_per_tiling(), 41 * 24);
  EXPECT_EQ(coder.n_features(), 4 * 41 * 24);
  ASSERT_EQ(coder.widths().size(), 2);
  EXPECT_DOUBLE_EQ(coder.widths()[0], 1.0 / 40);
  EXPECT_DOUBLE_EQ(coder.widths()[1], 2 * M_PI / 24);
}

TEST(TileCoder, SpatialCoderHasThreeDimensions) {
  const TileCoder coder = spatial_coder();
  EXPECT_EQ(coder.dims(), 3);
  EXPECT_EQ(coder.tiles_per_tiling(), 11 * 12 * 9);
  EXPECT_EQ(coder.n_features(), 8 * 11 * 12 * 9);
  ASSERT_EQ(coder.widths().size(), 3);
  EXPECT_DOUBLE_EQ(coder.widths()[0], 1.2 / 10);
  EXPECT_DOUBLE_EQ(coder.widths()[1], 2 * M_PI / 12);
  EXPECT_DOUBLE_EQ(coder.widths()[2], 2.6 / 8);
  EXPECT_EQ(coder.origin(), Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_DOUBLE_EQ(coder.ranges().r_max, 1.3);
}

TEST(TileCoder, SingleTileDimensionHasOnePosition) {
  const TileCoder coder(4, {10, 12, 1}, SphericalRanges{}, Eigen::Vector3d::Zero(), false,
                        OffsetMode::Uniform);
  EXPECT_EQ(coder.tiles_per_tiling(), 11 * 12 * 1);
}

// --- offsets --------------------------------------------------------------------

TEST(TileCoder, UniformOffsetsAreKOverT) {
  const TileCoder coder = spatial_coder(8, OffsetMode::Uniform);
  const Eigen::MatrixXd& o = coder.offsets();
  ASSERT_EQ(o.rows(), 8);
  ASSERT_EQ(o.cols(), 3);
  for (int k = 0; k < 8; ++k) {
    for (int d = 0; d < 3; ++d) EXPECT_DOUBLE_EQ(o(k, d), k / 8.0) << k << ", " << d;
  }
}

TEST(TileCoder, AsymmetricOffsetsAreOddMultiplesModuloOne) {
  const TileCoder coder = spatial_coder(8, OffsetMode::Asymmetric);
  const Eigen::MatrixXd& o = coder.offsets();
  ASSERT_EQ(o.rows(), 8);
  ASSERT_EQ(o.cols(), 3);
  for (int k = 0; k < 8; ++k) {
    for (int d = 0; d < 3; ++d) {
      EXPECT_DOUBLE_EQ(o(k, d), std::fmod(k * (2.0 * d + 1.0) / 8.0, 1.0)) << k << ", " << d;
    }
  }
  // By hand: tiling 3 of 8 is shifted by (3/8, 9/8 mod 1, 15/8 mod 1) = (0.375, 0.125, 0.875).
  EXPECT_DOUBLE_EQ(o(3, 0), 0.375);
  EXPECT_DOUBLE_EQ(o(3, 1), 0.125);
  EXPECT_DOUBLE_EQ(o(3, 2), 0.875);
}

TEST(TileCoder, PlanarOffsetsHaveTwoColumns) {
  const TileCoder coder = planar_coder(4, OffsetMode::Asymmetric);
  ASSERT_EQ(coder.offsets().rows(), 4);
  ASSERT_EQ(coder.offsets().cols(), 2);
  EXPECT_DOUBLE_EQ(coder.offsets()(1, 0), 0.25);
  EXPECT_DOUBLE_EQ(coder.offsets()(1, 1), 0.75);
}

TEST(TileCoder, SingleTileDimensionIsNotShifted) {
  const TileCoder coder(4, {10, 12, 1}, SphericalRanges{}, Eigen::Vector3d::Zero(), false,
                        OffsetMode::Uniform);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(coder.offsets()(k, 2), 0.0);
    EXPECT_DOUBLE_EQ(coder.offsets()(k, 0), k / 4.0);
  }
}

// --- active features ------------------------------------------------------------

TEST(TileCoder, ExactlyOneActiveFeaturePerTiling) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (const TileCoder& coder : {planar_coder(), planar_coder(5, OffsetMode::Asymmetric),
                                 spatial_coder(), spatial_coder(8, OffsetMode::Asymmetric)}) {
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::Vector3d p(u(rng), u(rng), coder.dims() == 2 ? 0.0 : u(rng));
      expect_one_feature_per_tiling(coder, p);
    }
  }
}

TEST(TileCoder, FeaturesMatchHandComputedIndices) {
  // Planar, 4 uniform tilings: R width 0.025 m (41 positions), phi width 15 deg (24 positions);
  // tile = i_r + 41 * i_phi, feature = k * 984 + tile. Point R = 0.51, phi = 0:
  //   u_r = 20.4 -> tilings k = 0..3 add k/4: 20.4, 20.65, 20.9, 21.15 -> i_r = 20, 20, 20, 21
  //   u_phi = 0 -> 0, 0.25, 0.5, 0.75 -> i_phi = 0
  const TileCoder coder = planar_coder();
  EXPECT_EQ(coder.active_features(Eigen::Vector3d(0.51, 0.0, 0.0)),
            (std::vector<int32_t>{20, 984 + 20, 2 * 984 + 20, 3 * 984 + 21}));
  // Point R = 0.51 at phi = 100 deg: u_phi = 6.667 -> 6.667, 6.917, 7.167, 7.417 -> i_phi = 6, 6, 7, 7.
  const double phi = 100.0 * M_PI / 180.0;
  EXPECT_EQ(coder.active_features(0.51 * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0)),
            (std::vector<int32_t>{20 + 41 * 6, 984 + 20 + 41 * 6, 2 * 984 + 20 + 41 * 7,
                                  3 * 984 + 21 + 41 * 7}));
}

TEST(TileCoder, NearbyPointsShareMostTiles) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> r(0.2, 1.1), phi(0.0, 2 * M_PI), theta(0.3, 2.7);
  const TileCoder coder = spatial_coder();
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d p = from_spherical(r(rng), phi(rng), theta(rng), coder.origin());
    const Eigen::Vector3d q = p + Eigen::Vector3d(1e-6, -1e-6, 1e-6);
    EXPECT_GE(shared_features(coder, p, q), coder.tilings() - 1) << "trial " << trial;
  }
  const TileCoder flat = planar_coder();
  EXPECT_EQ(shared_features(flat, Eigen::Vector3d(0.51, 0.2, 0.0), Eigen::Vector3d(0.5101, 0.2001, 0.0)),
            4);
}

TEST(TileCoder, FarPointsShareNoTile) {
  const TileCoder flat = planar_coder();
  EXPECT_EQ(shared_features(flat, Eigen::Vector3d(0.9, 0.0, 0.0), Eigen::Vector3d(-0.2, 0.3, 0.0)), 0);
  EXPECT_EQ(shared_features(flat, Eigen::Vector3d(0.9, 0.0, 0.0), Eigen::Vector3d(0.3, 0.0, 0.0)), 0);
  const TileCoder coder = spatial_coder();
  EXPECT_EQ(shared_features(coder, from_spherical(1.0, 0.5, 0.5, coder.origin()),
                            from_spherical(0.4, 3.5, 2.5, coder.origin())),
            0);
}

TEST(TileCoder, PhiWrapsAroundTwoPi) {
  for (const TileCoder& coder : {planar_coder(), spatial_coder()}) {
    const double theta = M_PI / 2;
    const Eigen::Vector3d a = from_spherical(0.5, 0.001, theta, coder.origin());
    const Eigen::Vector3d b = from_spherical(0.5, 2 * M_PI - 0.001, theta, coder.origin());
    // The two points sit at the two ends of the azimuth range ...
    EXPECT_NEAR(coder.spherical(a)[1], 0.001, 1e-9);
    EXPECT_NEAR(coder.spherical(b)[1], 2 * M_PI - 0.001, 1e-9);
    // ... yet, 0.002 rad apart, they share tiles in the periodic dimension.
    EXPECT_GE(shared_features(coder, a, b), 1) << "dims " << coder.dims();
  }
}

TEST(TileCoder, OutOfRangeRadiusIsClamped) {
  const TileCoder coder(4, {10, 12, 8}, SphericalRanges{0.3, 1.0, 0.5, 2.5}, Eigen::Vector3d::Zero(),
                        false, OffsetMode::Uniform);
  for (double r : {0.0, 0.05, 0.29, 1.01, 5.0, 1e6}) {
    for (double theta : {0.0, 0.1, M_PI / 2, 3.0, M_PI}) {
      expect_one_feature_per_tiling(coder, from_spherical(r, 1.0, theta));
    }
  }
  // Beyond the clamp every radius lands in the same tiles.
  EXPECT_EQ(coder.active_features(from_spherical(5.0, 1.0, 1.0)),
            coder.active_features(from_spherical(50.0, 1.0, 1.0)));
  EXPECT_EQ(coder.active_features(from_spherical(0.01, 1.0, 1.0)),
            coder.active_features(from_spherical(0.1, 1.0, 1.0)));
}

TEST(TileCoder, PointerAndVectorOverloadsAgree) {
  const TileCoder coder = spatial_coder();
  const Eigen::Vector3d p(0.4, -0.3, 0.9);
  std::vector<int32_t> out(coder.tilings(), -1);
  coder.active_features(p, out.data());
  EXPECT_EQ(out, coder.active_features(p));
}

// --- spherical coordinates -----------------------------------------------------

TEST(TileCoder, SphericalOfKnownPoints) {
  const TileCoder coder = spatial_coder();
  const Eigen::Vector3d o = coder.origin();
  const auto expect_spherical = [&](const Eigen::Vector3d& offset, double r, double phi, double theta) {
    const Eigen::Vector3d s = coder.spherical(o + offset);
    EXPECT_NEAR(s[0], r, 1e-12) << offset.transpose();
    EXPECT_NEAR(s[1], phi, 1e-12) << offset.transpose();
    EXPECT_NEAR(s[2], theta, 1e-12) << offset.transpose();
  };
  expect_spherical({0.0, 0.0, 2.0}, 2.0, 0.0, 0.0);
  expect_spherical({0.0, 0.0, -1.0}, 1.0, 0.0, M_PI);
  expect_spherical({1.0, 0.0, 0.0}, 1.0, 0.0, M_PI / 2);
  expect_spherical({0.0, 1.0, 0.0}, 1.0, M_PI / 2, M_PI / 2);
  expect_spherical({0.0, -1.0, 0.0}, 1.0, 3 * M_PI / 2, M_PI / 2);  // phi in [0, 2 pi)
  expect_spherical({-1.0, 0.0, -1.0}, std::sqrt(2.0), M_PI, 3 * M_PI / 4);
  expect_spherical({1.0, 1.0, std::sqrt(2.0)}, 2.0, M_PI / 4, M_PI / 4);
  expect_spherical({0.0, 0.0, 0.0}, 0.0, 0.0, 0.0);  // the origin itself
}

TEST(TileCoder, SphericalAzimuthStaysBelowTwoPi) {
  const TileCoder coder = planar_coder();
  const double phi = coder.spherical(Eigen::Vector3d(1.0, -1e-300, 0.0))[1];
  EXPECT_GE(phi, 0.0);
  EXPECT_LT(phi, 2 * M_PI);
}

// --- validation ------------------------------------------------------------------

TEST(TileCoder, RejectsBadArgumentsByName) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(0, {4, 4, 4}, SphericalRanges{}, o, false, OffsetMode::Uniform);
                       }),
                       "tilings"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(4, {4, 0, 4}, SphericalRanges{}, o, false, OffsetMode::Uniform);
                       }),
                       "tiles[1]"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(4, {4, 4, 4}, SphericalRanges{1.0, 0.5, 0.0, M_PI}, o, false,
                                   OffsetMode::Uniform);
                       }),
                       "r_min"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(4, {4, 4, 4}, SphericalRanges{0.0, 1.0, 2.0, 1.0}, o, false,
                                   OffsetMode::Uniform);
                       }),
                       "theta_min"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(4, {4, 4, 4}, SphericalRanges{}, Eigen::Vector3d(0.0, NAN, 0.0),
                                   false, OffsetMode::Uniform);
                       }),
                       "origin[1]"));
}

// --- range estimation ------------------------------------------------------------

TEST(SphericalRanges, EstimateForPlanarArmReachesUnitRadius) {
  const Robot arm = Robot::planar();
  const SphericalRanges ranges = SphericalRanges::estimate(arm, arm.origin());
  // The rest pose, the first sample, is the straight arm at r = 1; the estimate adds a
  // margin of 2 % of the sampled span, at most 0.02. Measured r_max = 1.01978 (was 0.98 .. 1.05).
  EXPECT_GE(ranges.r_max, 1.0);
  EXPECT_LE(ranges.r_max, 1.02);
  EXPECT_GE(ranges.r_min, 0.0);
  EXPECT_LT(ranges.r_min, ranges.r_max);
  // The planar tip stays at theta = pi/2: the span is 0, widened by 2 % of 1e-6 on each side.
  EXPECT_NEAR(ranges.theta_min, M_PI / 2, 2e-8 + 1e-15);
  EXPECT_NEAR(ranges.theta_max, M_PI / 2, 2e-8 + 1e-15);
}

TEST(SphericalRanges, EstimateIsDeterministic) {
  const Robot arm = Robot::planar();
  const SphericalRanges a = SphericalRanges::estimate(arm, arm.origin());
  const SphericalRanges b = SphericalRanges::estimate(arm, arm.origin());
  EXPECT_EQ(a.r_min, b.r_min);
  EXPECT_EQ(a.r_max, b.r_max);
  EXPECT_EQ(a.theta_min, b.theta_min);
  EXPECT_EQ(a.theta_max, b.theta_max);
}

TEST(SphericalRanges, EstimateForBaxterCoversItsReach) {
  const Robot baxter = Robot::baxter_left_arm();
  const SphericalRanges ranges = SphericalRanges::estimate(baxter, baxter.origin(), 2000);
  // The reference reach from the shoulder (20000 samples) is 0.031 .. 1.278 m; the proven
  // bound is 1.2814 m. Measured: 0.0067 .. 1.3019 m (was 1.1 < r_max < 1.35): the margin
  // of 2 % of the span takes r_max past the bound, and at most 2 % of it beyond.
  EXPECT_LE(ranges.r_min, 0.031);
  EXPECT_GE(ranges.r_max, baxter.reach());
  EXPECT_LE(ranges.r_max, 1.02 * baxter.reach());
  EXPECT_GE(ranges.theta_min, 0.0);
  EXPECT_LE(ranges.theta_max, M_PI);
  EXPECT_LT(ranges.theta_min, ranges.theta_max);
}

TEST(SphericalRanges, EstimateRejectsZeroSamples) {
  const Robot arm = Robot::planar();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [&] { SphericalRanges::estimate(arm, Eigen::Vector3d::Zero(), 0); }),
                       "samples"));
}

TEST(TileCoder, FeatureCountsThatOverflowAreRejectedByName) {
  const SphericalRanges ranges;
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(2182403, {40, 24, 1}, ranges, origin, true, OffsetMode::Uniform);
                       }),
                       "tilings (2182403) x 984 tiles per tiling"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(1, {50000, 50000, 1}, ranges, origin, false, OffsetMode::Uniform);
                       }),
                       "tiles (50000, 50000, 1) give more than"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         TileCoder(1, {2147483647, 1, 1}, ranges, origin, false, OffsetMode::Uniform);
                       }),
                       "tiles (2147483647, 1, 1)"));
}

}  // namespace
