// Sensor noise (sensing.hpp, issue 18): the quantiles, the estimator and its test (its
// false-confirmation rate at the radius, simulated), the step-on rule, and noisy solves of a
// wrapped Baxter whose noise is the arm's (a seeded function arm).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "marl_ik/robot.hpp"
#include "marl_ik/sensing.hpp"
#include "marl_ik/solver.hpp"
#include "test_helpers.hpp"

using marl_ik::Robot;
using marl_ik::SolverConfig;

namespace {

using marl_ik::testing::noisy_baxter;

/// The planar 6-DOF arm's fk with seeded noise `sigma` [m] per coordinate, its reach the
/// true one (1 m, the rest tip's distance); the first `glitches` calls are +20 mm in x.
Robot noisy_planar(double sigma, unsigned seed, int glitches = 0, double reach = 1.0) {
  const Robot planar = Robot::planar(6, 1.0);
  auto rng = std::make_shared<std::mt19937_64>(seed);
  auto calls = std::make_shared<int>(0);
  auto fk = [planar, rng, calls, sigma, glitches](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    std::normal_distribution<double> noise(0.0, sigma);
    Eigen::VectorXd p = planar.fk(q).head(2);
    for (int i = 0; i < 2; ++i) p[i] += noise(*rng);
    if (++*calls <= glitches) p[0] += 0.02;
    return p;
  };
  marl_ik::ArmDescription arm = marl_ik::testing::description_of(planar);
  arm.origin = Eigen::Vector3d::Zero();
  arm.reach = reach;
  return Robot::from_model(std::make_shared<marl_ik::FunctionModel>(6, fk, 2, "noisy_planar"), arm);
}

SolverConfig noisy_config(const Robot& robot, double sigma) {
  SolverConfig c = SolverConfig::for_robot(robot);
  c.target_radius = 1e-3;
  c.sensor_noise = sigma;
  return c;
}

}  // namespace

TEST(Sensing, NormalAndChiQuantilesMatchTheirTables) {
  EXPECT_NEAR(marl_ik::normal_quantile(0.95), 1.6448536269514722, 1e-9);
  EXPECT_NEAR(marl_ik::normal_quantile(0.999), 3.090232306167813, 1e-9);
  EXPECT_NEAR(marl_ik::chi_quantile(3, 0.95), std::sqrt(7.814727903251178), 2e-2);
}

TEST(Sensing, NoncentralChiSquareCdfAndQuantileMatchTheirTables) {
  // scipy.stats.ncx2 (and chi2 at noncentrality 0).
  EXPECT_NEAR(marl_ik::noncentral_chi2_cdf(3, 4.0, 2.0), 0.11125437457932574, 1e-10);
  EXPECT_NEAR(marl_ik::noncentral_chi2_cdf(2, 25.0, 30.0), 0.6484459543631381, 1e-10);
  EXPECT_NEAR(marl_ik::noncentral_chi2_cdf(3, 0.0, 7.814727903251178), 0.95, 1e-10);
  EXPECT_NEAR(marl_ik::noncentral_chi2_quantile(3, 12.0, 0.05 / 6), 2.2865195086170327, 1e-8);
  EXPECT_NEAR(marl_ik::noncentral_chi2_quantile(2, 256.0, 0.01), 187.893006663084, 1e-7);
}

namespace {

/// Confirmations of one pose at true distance d [m] from the target by the schedule of
/// `s` (every look until max_confirmations; the step-on rule would only stop earlier), over
/// `trials`: the fraction confirmed, and the fraction confirmed at the first look.
std::pair<double, double> confirmed_share(const marl_ik::Sensing& s, double d, double radius, int trials,
                                          uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, s.sigma);
  const Eigen::Vector3d target = Eigen::Vector3d::Zero(), tip(d, 0.0, 0.0);
  int confirmed = 0, first = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector3d> tips;
    for (int look = s.next_look(0), i = 0;; look = s.next_look(look), ++i) {
      while (static_cast<int>(tips.size()) < look) {
        tips.push_back(tip + Eigen::Vector3d(noise(rng), noise(rng), s.dims == 3 ? noise(rng) : 0.0));
      }
      if (marl_ik::confirms(s, marl_ik::estimate_pose(s, tips, target), i, radius)) {
        ++confirmed;
        first += i == 0;
        break;
      }
      if (look >= s.max_n) break;
    }
  }
  return {static_cast<double>(confirmed) / trials, static_cast<double>(first) / trials};
}

}  // namespace

TEST(Sensing, AtTheRadiusAConfirmationAcceptsAtMostOneMinusTheConfidence) {
  // The test's size is exact at d = radius (the first look spends its share, no less) and
  // the looks together spend at most 1 - confidence; binomial errors 3 sd.
  const int trials = 20000;
  for (const auto& [dims, sigma] : {std::pair<int, double>{3, 5e-4}, {2, 5e-4}, {3, 1e-3}}) {
    SolverConfig c;
    c.sensor_noise = sigma;
    const marl_ik::Sensing s(c, dims);
    const double alpha = 1.0 - c.confidence, first = s.alpha[0];
    const auto [all, at_first] = confirmed_share(s, 1e-3, 1e-3, trials, 11);
    EXPECT_LE(all, alpha + 3.0 * std::sqrt(alpha * (1 - alpha) / trials)) << dims << " " << sigma;
    EXPECT_NEAR(at_first, first, 3.0 * std::sqrt(first * (1 - first) / trials)) << dims << " " << sigma;
    // Beyond the radius it accepts less; later confirmations of a session spend less.
    EXPECT_LE(confirmed_share(s, 1.2e-3, 1e-3, trials, 12).first, all);
    marl_ik::Sensing fifth = s;
    fifth.attempt = 5;
    const double share = alpha * 2.25 / 25.0;
    EXPECT_LE(confirmed_share(fifth, 1e-3, 1e-3, trials, 13).first, share + 3.0 * std::sqrt(share / trials));
  }
}

TEST(Sensing, TheEstimateIsBiasCorrected) {
  SolverConfig c;
  c.sensor_noise = 1e-3;
  const marl_ik::Sensing s(c, 3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-3);
  const Eigen::Vector3d target = Eigen::Vector3d::Zero(), tip(1e-3, 0.0, 0.0);  // 1 mm away
  double mean_estimate = 0.0;
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector3d> tips;
    for (int k = 0; k < 12; ++k) tips.push_back(tip + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    mean_estimate += marl_ik::estimate_pose(s, tips, target).distance / trials;
  }
  EXPECT_NEAR(mean_estimate, 1e-3, 1e-4);  // the raw distance of the mean would be about 1.08 mm
}

TEST(Sensing, ARadiusTheNoiseCannotConfirmConfirmsNothing) {
  SolverConfig c;
  c.sensor_noise = 5e-4;
  const marl_ik::Sensing s(c, 3);
  EXPECT_TRUE(s.can_confirm(1e-3));
  EXPECT_FALSE(s.can_confirm(1e-4));
  EXPECT_GT(s.best_bound(), 1e-4);
  EXPECT_LT(s.best_bound(), 1e-3);
  // Even observations exactly at the target: a test without power confirms nothing.
  const std::vector<Eigen::Vector3d> at_target(3, Eigen::Vector3d::Zero());
  EXPECT_FALSE(marl_ik::confirms(s, marl_ik::estimate_pose(s, at_target, Eigen::Vector3d::Zero()), 0, 1e-4));
  EXPECT_TRUE(marl_ik::confirms(s, marl_ik::estimate_pose(s, at_target, Eigen::Vector3d::Zero()), 0, 1e-3));
}

TEST(Sensing, APoseNearTheRadiusStepsOnAndOneNearTheTargetStays) {
  SolverConfig c;
  c.sensor_noise = 5e-4;
  const marl_ik::Sensing s(c, 3);
  EXPECT_TRUE(s.step_on(0.9e-3, 3, 1e-3));    // ~48 observations here; a step and ~6 there
  EXPECT_FALSE(s.step_on(0.2e-3, 3, 1e-3));   // one more look confirms it
  EXPECT_EQ(s.looks_to_confirm(0.2e-3, 1e-3), 6);
  EXPECT_EQ(s.looks_to_confirm(1.1e-3, 1e-3), 2 * s.max_n);
  c.sensor_noise = 1e-3;  // a step from 3 observations lands too far to be cheaper
  EXPECT_FALSE(marl_ik::Sensing(c, 3).step_on(0.3e-3, 3, 1e-3));
}

TEST(Sensing, AGlitchAmongRepeatsIsDroppedAgainstTheMedian) {
  SolverConfig c;
  c.sensor_noise = 1e-4;
  const marl_ik::Sensing s(c, 3);
  std::vector<Eigen::Vector3d> tips(6, Eigen::Vector3d(1e-4, 0, 0));
  tips[2].x() += 0.02;
  const marl_ik::PoseEstimate e = marl_ik::estimate_pose(s, tips, Eigen::Vector3d::Zero());
  EXPECT_EQ(e.n, 5);
  EXPECT_EQ(e.outliers, 1);
  EXPECT_NEAR(e.raw, 1e-4, 1e-12);
}

TEST(Sensing, NoisySolvesOfTheBaxterAreOnlyReachedWhenTrulyWithinTheRadius) {
  const Robot arm = noisy_baxter(5e-4);
  const Robot truth = Robot::baxter_left_arm();
  const marl_ik::Solver solver(arm, noisy_config(arm, 5e-4));
  const Eigen::Vector3d targets[] = {{0.6, 0.5, 0.2}, {0.7, 0.3, 0.1}, {0.5, 0.6, 0.3}};
  int reached = 0;
  for (int i = 0; i < 3; ++i) {
    const marl_ik::SolveResult r = solver.solve(targets[i], static_cast<uint64_t>(i));
    if (!r.reached) continue;
    ++reached;
    EXPECT_LE((truth.fk(r.q) - targets[i]).norm(), 1e-3);
    EXPECT_GE(r.observations_of_final, 3);
    EXPECT_DOUBLE_EQ(r.error_sd, 5e-4 / std::sqrt(static_cast<double>(r.observations_of_final)));
  }
  EXPECT_GE(reached, 2);
}

TEST(Sensing, NanFromFkIsALostMeasurementUnderNoiseAndAnErrorWithout) {
  const Robot arm = noisy_baxter(1e-4, 7);
  const marl_ik::SolveResult r = marl_ik::Solver(arm, noisy_config(arm, 1e-4)).solve(Eigen::Vector3d(0.6, 0.5, 0.2), 1);
  EXPECT_GT(r.lost_measurements, 0);
  SolverConfig exact = noisy_config(arm, 0.0);
  EXPECT_THROW(marl_ik::Solver(arm, exact).solve(Eigen::Vector3d(0.6, 0.5, 0.2), 1), marl_ik::LostMeasurement);
}

TEST(Sensing, BadSensingFieldsNameTheField) {
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"sensor_noise", "-1"},
                                   {"confidence", "1"}, {"max_confirmations", "1"}, {"drift_check", "-0.5"}}) {
    SolverConfig c;
    try {
      marl_ik::set_config_field(c, name, text);
      FAIL() << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(Sensing, ANoisyRestTipBeyondATrueReachIsNoiseNotAWrongReach) {
  // The planar arm's rest tip is at its reach: half its noisy observations lie beyond it.
  const Eigen::Vector2d target(0.5, 0.3);
  for (unsigned seed = 0; seed < 8; ++seed) {
    const Robot arm = noisy_planar(1e-4, seed);
    marl_ik::Solver solver(arm, noisy_config(arm, 1e-4));
    EXPECT_NO_THROW(solver.solve(Eigen::Vector3d(target[0], target[1], 0.0), seed)) << seed;
    Eigen::MatrixXd targets(1, 2);
    targets.row(0) = target.transpose();
    EXPECT_NO_THROW(solver.solve_sequence(targets, seed)) << seed;
  }
}

TEST(Sensing, AGlitchedRestObservationIsLookedAtAgainNotRefused) {
  const Robot arm = noisy_planar(1e-4, 3, 1);  // the first observation, the rest pose's, is +20 mm
  const marl_ik::SolveResult r = marl_ik::Solver(arm, noisy_config(arm, 1e-4)).solve(Eigen::Vector3d(0.5, 0.3, 0.0), 1);
  EXPECT_TRUE(r.reached) << r.reason;  // it used to throw: 1.02 m from the origin, beyond the reach of 1 m
}

TEST(Sensing, AReachTooSmallIsStillRefusedUnderNoise) {
  const Robot arm = noisy_planar(1e-4, 3, 0, 0.5);  // the rest tip is 1 m out
  try {
    marl_ik::Solver(arm, noisy_config(arm, 1e-4)).solve(Eigen::Vector3d(0.3, 0.2, 0.0), 1);
    FAIL() << "a reach of 0.5 m below a rest tip at 1 m was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("beyond its reach"), std::string::npos) << e.what();
  }
}
