// Sensor noise (sensing.hpp, issue 18): the quantiles, the estimator and its bound, and
// noisy solves of a wrapped Baxter whose noise is the arm's (a seeded function arm).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "marl_ik/models/function.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/sensing.hpp"
#include "marl_ik/solver.hpp"

using marl_ik::Robot;
using marl_ik::SolverConfig;

namespace {

/// The Baxter's fk with seeded Gaussian noise `sigma` [m] per coordinate; every `nan_every`-th call (0: never) NaN.
Robot noisy_baxter(double sigma, int nan_every = 0, unsigned seed = 1) {
  const Robot baxter = Robot::baxter_left_arm();
  auto rng = std::make_shared<std::mt19937_64>(seed);
  auto calls = std::make_shared<long long>(0);
  auto fk = [baxter, rng, calls, sigma, nan_every](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    std::normal_distribution<double> noise(0.0, sigma);
    Eigen::VectorXd p = baxter.fk(q);
    for (int i = 0; i < 3; ++i) p[i] += noise(*rng);
    if (nan_every > 0 && ++*calls % nan_every == 0) p[1] = NAN;
    return p;
  };
  marl_ik::ArmDescription arm;
  arm.joint_names = baxter.joint_names();
  arm.lower = baxter.lower();
  arm.upper = baxter.upper();
  arm.rest = baxter.rest();
  arm.origin = baxter.origin();
  arm.reach = baxter.reach();
  return Robot::from_model(std::make_shared<marl_ik::FunctionModel>(7, fk, 3, "noisy_fk"), arm).with_locked({"left_w2"});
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

TEST(Sensing, TheEstimateIsBiasCorrectedAndItsBoundHoldsAtTheConfidence) {
  SolverConfig c;
  c.sensor_noise = 1e-3;
  const marl_ik::Sensing s(c, 3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-3);
  const Eigen::Vector3d target = Eigen::Vector3d::Zero(), tip(1e-3, 0.0, 0.0);  // 1 mm away
  int above = 0;
  double mean_estimate = 0.0;
  const int trials = 4000;
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector3d> tips;
    for (int k = 0; k < 12; ++k) tips.push_back(tip + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    const marl_ik::PoseEstimate e = marl_ik::estimate_pose(s, tips, target);
    if (e.upper < 1e-3) ++above;  // the bound below the true distance: a false confirmation
    mean_estimate += e.distance / trials;
  }
  EXPECT_LE(above, trials * (1.0 - c.confidence));
  EXPECT_NEAR(mean_estimate, 1e-3, 1e-4);  // the raw distance of the mean would be about 1.08 mm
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
