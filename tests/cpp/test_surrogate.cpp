// Tests of marl_ik::SurrogateModel (the forward model learnt from observations) and
// marl_ik::ObservationMemory (every observation of a sequence, indexed by its tip).

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "marl_ik/memory.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/perturbation.hpp"
#include "marl_ik/surrogate.hpp"
#include "test_helpers.hpp"

namespace {

using marl_ik::ContinuumParams;
using marl_ik::ObservationMemory;
using marl_ik::Robot;
using marl_ik::SurrogateBasis;
using marl_ik::SurrogateModel;
using marl_ik::testing::random_pose;

/// Fits the robot's surrogate to n uniform random observations (seed 1) and returns the
/// largest error [m] of its prediction at 200 other random poses (seed 2).
double held_out_error(const Robot& robot, int n) {
  auto model = SurrogateModel::make(robot);
  EXPECT_TRUE(model.has_value());
  std::mt19937_64 rng(1);
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd q = random_pose(robot, rng);
    model->add(q, robot.fk(q));
  }
  model->fit();
  std::mt19937_64 test(2);
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::VectorXd q = random_pose(robot, test);
    worst = std::max(worst, (model->predict(q) - robot.fk(q)).norm());
  }
  return worst;
}

TEST(Surrogate, IdentifiesTheBaxterFromObservationsAlone) {
  const Robot baxter = Robot::baxter_left_arm();
  auto model = SurrogateModel::make(baxter);
  ASSERT_TRUE(model.has_value());
  EXPECT_EQ(model->basis(), SurrogateBasis::Trigonometric);
  EXPECT_EQ(model->features(), 729);  // 3^6 for six unlocked revolute joints
  // Measured 1.7e-9 m (test_surrogate): nanometres, the ridge of the fit (1e-12) and rounding.
  EXPECT_LT(held_out_error(baxter, 1000), 5e-9);
}

TEST(Surrogate, IdentifiesThePlanarArmFromThirtyObservations) {
  const Robot planar = Robot::planar(6, 1.0);
  auto model = SurrogateModel::make(planar);
  ASSERT_TRUE(model.has_value());
  EXPECT_EQ(model->basis(), SurrogateBasis::PlanarChain);
  EXPECT_EQ(model->features(), 13);
  EXPECT_LT(held_out_error(planar, 30), 1e-9);
}

TEST(Surrogate, IdentifiesABentContinuumArmAndItsMiscalibration) {
  const Robot arm = Robot::continuum(ContinuumParams::preset("3x40"));
  auto model = SurrogateModel::make(arm);
  ASSERT_TRUE(model.has_value());
  EXPECT_EQ(model->basis(), SurrogateBasis::ConstantCurvature);
  EXPECT_EQ(model->features(), 219);  // 3 + 3 x 8 + 3 x 64
  EXPECT_LT(held_out_error(arm, 400), 5e-9);
  // Section lengths and bending planes off the nominal arm stay in the class.
  EXPECT_LT(held_out_error(marl_ik::perturbed_robot(arm, 0.2, 3), 400), 5e-9);
}

TEST(Surrogate, JacobianMatchesFiniteDifferencesOfItsPrediction) {
  for (const Robot& robot : {Robot::baxter_left_arm(), Robot::planar(4, 1.0),
                             Robot::continuum(ContinuumParams::preset("3x40"))}) {
    auto model = SurrogateModel::make(robot);
    std::mt19937_64 rng(3);
    for (int i = 0; i < 1000; ++i) {
      const Eigen::VectorXd q = random_pose(robot, rng);
      model->add(q, robot.fk(q));
    }
    model->fit();
    const Eigen::VectorXd q = random_pose(robot, rng);
    Eigen::MatrixXd jac;
    model->predict(q, jac);
    ASSERT_EQ(jac.cols(), robot.n_active());
    for (int k = 0; k < robot.n_active(); ++k) {
      Eigen::VectorXd a = q, b = q;
      const int j = robot.active_joints()[static_cast<std::size_t>(k)];
      a[j] -= 1e-6;
      b[j] += 1e-6;
      const Eigen::Vector3d fd = (model->predict(b) - model->predict(a)) / 2e-6;
      EXPECT_LT((jac.col(k) - fd.head(jac.rows())).norm(), 1e-6) << robot.name() << " column " << k;
    }
  }
}

TEST(Surrogate, IsNotOfferedForArmsOutsideItsClasses) {
  EXPECT_FALSE(SurrogateModel::make(Robot::continuum(ContinuumParams::preset("stiff_flop"))).has_value());
}

TEST(Memory, NearestAgreesWithAScanOfEveryObservation) {
  ObservationMemory memory(0.05, 1000);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 600; ++i) {
    memory.add(Eigen::VectorXd::Constant(2, i), Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng)));
    if (i % 3 != 0) memory.annotate_newest(Eigen::MatrixXd::Ones(3, 2));  // only these are candidates
  }
  for (int t = 0; t < 50; ++t) {
    const Eigen::Vector3d target(1.5 * u(rng), 1.5 * u(rng), u(rng));
    const std::vector<std::size_t> got = memory.nearest(target, 5);
    std::vector<std::pair<double, std::size_t>> all;
    for (std::size_t i = 0; i < memory.size(); ++i) {
      if (memory.at(i).jacobian.cols() > 0) all.push_back({(memory.at(i).p - target).norm(), i});
    }
    std::sort(all.begin(), all.end());
    ASSERT_EQ(got.size(), 5u);
    for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(got[k], all[k].second) << "target " << t << " rank " << k;
  }
}

TEST(Memory, ForgetsTheOldestBeyondItsCapacity) {
  ObservationMemory memory(0.1, 10);
  for (int i = 0; i < 25; ++i) {
    memory.add(Eigen::VectorXd::Constant(1, i), Eigen::Vector3d(0.01 * i, 0, 0));
    memory.annotate_newest(Eigen::MatrixXd::Ones(3, 1));
  }
  EXPECT_EQ(memory.size(), 10u);
  EXPECT_EQ(memory.added(), 25);
  EXPECT_EQ(memory.at(0).q[0], 15.0);
  const std::vector<std::size_t> got = memory.nearest(Eigen::Vector3d::Zero(), 3);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(memory.at(got[0]).q[0], 15.0);  // the nearest still held
}

TEST(Memory, RefusesACellOrCapacityItCannotUse) {
  using marl_ik::testing::contains;
  using marl_ik::testing::error_message;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { ObservationMemory(0.0, 10); }), "memory cell"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] { ObservationMemory(0.1, 0); }), "memory capacity"));
}

}  // namespace
