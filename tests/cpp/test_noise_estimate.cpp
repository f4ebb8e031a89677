// Measuring the sensor noise (noise_estimate.hpp, issue 18): a function arm with known
// Gaussian noise, glitches and lost measurements; the interval covers the true sigma; bad
// input is refused naming the argument.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "marl_ik/models/function.hpp"
#include "marl_ik/noise_estimate.hpp"
#include "marl_ik/robot.hpp"
#include "test_helpers.hpp"

using marl_ik::Robot;

namespace {

/// The planar 3-joint arm (dims 2) or the Baxter (dims 3) with seeded Gaussian noise `sigma` [m] per
/// measured coordinate; every `glitch_every`-th call is off by +20 mm in x, every `nan_every`-th NaN (0: never).
Robot noisy(const Robot& real, double sigma, unsigned seed, int glitch_every = 0, int nan_every = 0,
            bool all_nan = false) {
  auto rng = std::make_shared<std::mt19937_64>(seed);
  auto calls = std::make_shared<long long>(0);
  const int dims = real.dims();
  auto fk = [real, rng, calls, sigma, dims, glitch_every, nan_every, all_nan](const Eigen::VectorXd& q) {
    std::normal_distribution<double> noise(0.0, sigma);
    const Eigen::Vector3d tip = real.fk(q);
    Eigen::VectorXd p = tip.head(dims);
    for (int i = 0; i < dims; ++i) p[i] += noise(*rng);
    ++*calls;
    if (glitch_every > 0 && *calls % glitch_every == 0) p[0] += 0.02;
    if (all_nan || (nan_every > 0 && *calls % nan_every == 0)) p[0] = NAN;
    return p;
  };
  return Robot::from_model(std::make_shared<marl_ik::FunctionModel>(real.n_joints(), fk, dims, "noisy_fk"),
                           marl_ik::testing::description_of(real));
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(NoiseEstimate, ChiSquareQuantilesMatchTheirTables) {  // scipy.stats.chi2.ppf
  EXPECT_NEAR(marl_ik::chi_square_quantile(3, 0.95), 7.814727903251179, 1e-9);
  EXPECT_NEAR(marl_ik::chi_square_quantile(58, 0.025), 38.84351027509587, 1e-8);
  EXPECT_NEAR(marl_ik::chi_square_quantile(58, 0.975), 80.93559188653639, 1e-8);
  EXPECT_NEAR(marl_ik::chi_square_quantile(1, 0.5), 0.454936423119572, 1e-9);
  EXPECT_NEAR(marl_ik::chi_square_quantile(200, 0.001), 143.8427949900008, 1e-7);
}

TEST(NoiseEstimate, TheIntervalCoversTheTrueSigmaOnTheBaxterAndThePlanarArm) {
  for (const Robot& real : {Robot::baxter_left_arm(), Robot::planar(3, 1.0)}) {
    int covered = 0;
    for (unsigned seed = 1; seed <= 40; ++seed) {
      const auto e = marl_ik::estimate_sensor_noise(noisy(real, 5e-4, seed), 30);
      EXPECT_EQ(e.observations + e.outliers, 30);
      EXPECT_EQ(e.lost, 0);
      EXPECT_EQ(e.dims, real.dims());
      EXPECT_LT(e.sigma_low, e.sigma);
      EXPECT_GT(e.sigma_high, e.sigma);
      EXPECT_NEAR(e.sigma, 5e-4, 2e-4);
      covered += e.sigma_low <= 5e-4 && 5e-4 <= e.sigma_high;
    }
    // a 95 % interval: 40 draws cover the truth 38 times on average; 34 or fewer has probability < 1 %
    EXPECT_GE(covered, 35) << real.name();
  }
}

TEST(NoiseEstimate, GlitchesAreDroppedAndLostMeasurementsCounted) {
  const Robot real = Robot::baxter_left_arm();
  const auto e = marl_ik::estimate_sensor_noise(noisy(real, 1e-4, 7, /*glitch_every=*/10, /*nan_every=*/7), 60);
  EXPECT_EQ(e.lost, 8);  // calls 7, 14, ..., 56
  EXPECT_GE(e.outliers, 5);  // calls 10, 20, ..., 60, those not also NaN (none: 70 > 60)
  EXPECT_EQ(e.observations + e.outliers + e.lost, 60);
  EXPECT_LE(e.sigma_low, 1e-4);
  EXPECT_GE(e.sigma_high, 1e-4);
  EXPECT_LT((e.mean - real.fk(real.rest())).norm(), 1e-4);
}

TEST(NoiseEstimate, AnExactArmMeasuresNoNoise) {
  const Robot real = Robot::baxter_left_arm();
  const auto e = marl_ik::estimate_sensor_noise(real, real.rest(), 5);
  EXPECT_EQ(e.sigma, 0.0);
  EXPECT_EQ(e.sigma_high, 0.0);
  EXPECT_EQ(e.observations, 5);
}

TEST(NoiseEstimate, BadInputIsRefusedNamingTheArgument) {
  const Robot real = Robot::baxter_left_arm();
  EXPECT_NE(error_of([&] { marl_ik::estimate_sensor_noise(real, 1); }).find("n must be >= 2"), std::string::npos);
  EXPECT_NE(error_of([&] { marl_ik::estimate_sensor_noise(real, Eigen::VectorXd::Zero(3), 10); }).find("q must have size 7"),
            std::string::npos);
  Eigen::VectorXd far = real.rest();
  far[0] = 10.0;
  EXPECT_NE(error_of([&] { marl_ik::estimate_sensor_noise(real, far, 10); }).find("q[0] must be within the limits"),
            std::string::npos);
  EXPECT_NE(error_of([&] { marl_ik::estimate_sensor_noise(real, 10, 1.0); }).find("confidence must be in (0, 1)"),
            std::string::npos);
  const std::string lost = error_of([&] { marl_ik::estimate_sensor_noise(noisy(real, 1e-4, 1, 0, 0, true), 10); });
  EXPECT_NE(lost.find("its fk gave 0 finite tip(s) in 10 observations"), std::string::npos) << lost;
}
