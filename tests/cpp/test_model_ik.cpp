// Tests of the model-based reference solvers (model_ik.hpp): KDL's LMA on KDL chains,
// damped least squares on the constant-curvature continuum arm, and the corrected solver
// that observes a perturbed ("true") arm.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/model_ik.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/perturbation.hpp"
#include "marl_ik/robot.hpp"

namespace {

using marl_ik::ContinuumParams;
using marl_ik::CorrectionSettings;
using marl_ik::ModelIkResult;
using marl_ik::ModelIkSettings;
using marl_ik::ModelIkStatus;
using marl_ik::Robot;
using marl_ik::testing::contains;
using marl_ik::testing::error_message;

/// The tip of a uniform random pose within the limits (locked joints at rest): reachable.
Eigen::Vector3d random_target(const Robot& robot, std::mt19937_64& rng) {
  return robot.fk(marl_ik::testing::random_pose(robot, rng));
}

void expect_within_limits_and_locks(const Robot& robot, const ModelIkResult& r) {
  ASSERT_EQ(r.q.size(), robot.n_joints());
  for (int j = 0; j < robot.n_joints(); ++j) {
    EXPECT_GE(r.q[j], robot.lower()[j]) << robot.joint_names()[j];
    EXPECT_LE(r.q[j], robot.upper()[j]) << robot.joint_names()[j];
    if (robot.locked()[j]) {
      EXPECT_EQ(r.q[j], robot.rest()[j]) << robot.joint_names()[j];
    }
  }
}

/// Every one of 20 random reachable targets solved to the tolerance by `solve`, within the
/// limits, with the reported tip and error those of the answer on the model.
template <typename Solve>
void expect_reaches_random_targets(const Robot& robot, Solve solve) {
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d target = random_target(robot, rng);
    const ModelIkResult r = solve(robot, target);
    EXPECT_EQ(r.status, ModelIkStatus::Converged) << robot.name() << " target " << i << ": " << r.error;
    EXPECT_LE(r.error, 1e-5) << robot.name() << " target " << i;
    expect_within_limits_and_locks(robot, r);
    EXPECT_NEAR((robot.fk(r.q) - r.position).norm(), 0.0, 1e-15);
    EXPECT_NEAR((r.position - target).norm(), r.error, 1e-15);
    EXPECT_GT(r.model_evaluations, 0);
    EXPECT_EQ(r.observations, 0);
    EXPECT_NEAR(r.joint_travel, (r.q - robot.rest()).lpNorm<1>(), 1e-12);
  }
}

const auto lma = [](const Robot& r, const Eigen::Vector3d& t) { return marl_ik::kdl_lma_solve(r, t); };
const auto dls = [](const Robot& r, const Eigen::Vector3d& t) { return marl_ik::dls_solve(r, t); };

// --- KDL LMA --------------------------------------------------------------------------

TEST(KdlLma, ReachesRandomReachableTargetsOfTheBaxterWithinTheLimits) {
  expect_reaches_random_targets(Robot::baxter_left_arm(), lma);
}

TEST(KdlLma, ReachesRandomReachableTargetsOfThePlanarArm) {
  expect_reaches_random_targets(Robot::planar(6, 1.0), lma);
}

TEST(KdlLma, StartsAtTheGivenPoseAndIsDeterministic) {
  const Robot baxter = Robot::baxter_left_arm();
  std::mt19937_64 rng(3);
  const Eigen::Vector3d target = random_target(baxter, rng);
  // A start at the answer of a first solve needs (almost) no iteration.
  const ModelIkResult first = marl_ik::kdl_lma_solve(baxter, target);
  const ModelIkResult again = marl_ik::kdl_lma_solve(baxter, target, {}, first.q);
  EXPECT_LE(again.iterations, 1);
  EXPECT_LE(again.error, 1e-5);
  const ModelIkResult twice = marl_ik::kdl_lma_solve(baxter, target);
  EXPECT_EQ(twice.q, first.q);
  EXPECT_EQ(twice.iterations, first.iterations);
}

TEST(KdlLma, RefusesAModelThatIsNotAKdlChain) {
  const Robot arm = Robot::continuum(ContinuumParams::preset("3x40"));
  const std::string msg = error_message<std::invalid_argument>(
      [&] { marl_ik::kdl_lma_solve(arm, Eigen::Vector3d(0.0, 0.0, 0.1)); });
  EXPECT_TRUE(contains(msg, "model 'continuum-3x40mm' has a 'continuum' model: kdl_lma_solve needs a KDL chain"));
}

TEST(KdlLma, RefusesMimicJointsWhichModelIkSolveHandsToDls) {
  // base -j1 (z)-> a -j2 (y)-> b -mm (y, mimics j2)-> tip: 2 actuators, 3 chain joints.
  const std::string xml = R"(<robot name="m"><link name="base"/><link name="a"/><link name="b"/><link name="tip"/>
    <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/>
      <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0"/>
      <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="1" velocity="1"/></joint>
    <joint name="mm" type="revolute"><parent link="b"/><child link="tip"/><origin xyz="0.2 0 0"/>
      <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="j2"/></joint>
    </robot>)";
  const Robot arm = Robot::from_urdf_string(xml, "base", "tip", "mimic.urdf");
  ASSERT_EQ(arm.n_joints(), 2);
  const Eigen::Vector3d target = arm.fk(Eigen::Vector2d(0.4, 0.3));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { marl_ik::kdl_lma_solve(arm, target); }),
                       "model 'm' has mimic joints: kdl_lma_solve needs a chain whose joints are its actuators"));
  const ModelIkResult r = marl_ik::model_ik_solve(arm, target);
  EXPECT_EQ(r.status, ModelIkStatus::Converged);
  EXPECT_EQ(r.q, marl_ik::dls_solve(arm, target).q);
}

// --- damped least squares ---------------------------------------------------------------

TEST(Dls, ReachesRandomReachableTargetsOfTheStiffFlopArm) {
  expect_reaches_random_targets(Robot::continuum(ContinuumParams::stiff_flop()), dls);
}

TEST(Dls, ReachesRandomReachableTargetsOfTheThreeSectionBendArm) {
  expect_reaches_random_targets(Robot::continuum(ContinuumParams::bend_40mm(3)), dls);
}

TEST(Dls, ReachesRandomReachableTargetsOfTheBaxterToo) {
  expect_reaches_random_targets(Robot::baxter_left_arm(), dls);
}

TEST(Dls, EndsNotConvergedAtTheClosestPoseForATargetBeyondTheReach) {
  const Robot arm = Robot::continuum(ContinuumParams::preset("3x40"));  // reach 0.12 m, straight up
  ModelIkSettings s;
  s.restarts = 2;
  const ModelIkResult r = marl_ik::dls_solve(arm, Eigen::Vector3d(0.0, 0.0, 0.5), s);
  EXPECT_EQ(r.status, ModelIkStatus::NotConverged);
  EXPECT_EQ(r.starts, 3);
  EXPECT_NEAR(r.error, 0.5 - 0.12, 1e-6);  // the straight arm
  expect_within_limits_and_locks(arm, r);
}

TEST(Dls, SameSeedSameAnswerAndAnotherSeedOtherRandomStarts) {
  const Robot arm = Robot::continuum(ContinuumParams::preset("3x40"));
  ModelIkSettings s;
  s.restarts = 3;
  s.max_iterations = 3;  // no start converges: all four run
  const Eigen::Vector3d target(0.05, 0.02, 0.06);
  const ModelIkResult a = marl_ik::dls_solve(arm, target, s), b = marl_ik::dls_solve(arm, target, s);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.model_evaluations, b.model_evaluations);
  s.seed = 1;
  EXPECT_NE(marl_ik::dls_solve(arm, target, s).q, a.q);
}

TEST(ModelIkSolve, IsLmaOnKdlChainsAndDlsOnOtherModels) {
  const Robot baxter = Robot::baxter_left_arm();
  const Robot stiff_flop = Robot::continuum(ContinuumParams::stiff_flop());
  const Eigen::Vector3d t1 = baxter.fk(Eigen::VectorXd::Constant(7, 0.3));
  const Eigen::Vector3d t2 = stiff_flop.fk((Eigen::VectorXd(9) << 0.045, 0.05, 0.055, 0.05, 0.05, 0.05, 0.05, 0.058,
                                            0.05).finished());
  EXPECT_EQ(marl_ik::model_ik_solve(baxter, t1).q, marl_ik::kdl_lma_solve(baxter, t1).q);
  EXPECT_EQ(marl_ik::model_ik_solve(stiff_flop, t2).q, marl_ik::dls_solve(stiff_flop, t2).q);
}

// --- the corrected solver on a true arm ---------------------------------------------------

TEST(ModelIkCorrected, ReachesTheRadiusOnAPerturbedArmWhereTheModelsAnswerMisses) {
  for (const Robot& nominal : {Robot::baxter_left_arm(), Robot::continuum(ContinuumParams::stiff_flop())}) {
    const Robot arm = marl_ik::perturbed_robot(nominal, 0.05, 1);
    std::mt19937_64 rng(11);
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d target = random_target(arm, rng);
      const ModelIkResult open = marl_ik::model_ik_solve(nominal, target);
      const double miss = (arm.fk(open.q) - target).norm();
      EXPECT_GT(miss, 0.001) << nominal.name() << " target " << i;  // the model is wrong by more than 1 mm
      const ModelIkResult r = marl_ik::model_ik_corrected(nominal, arm, target);
      EXPECT_EQ(r.status, ModelIkStatus::Converged) << nominal.name() << " target " << i << ": " << r.error;
      EXPECT_LE(r.error, 0.001);
      EXPECT_NEAR((arm.fk(r.q) - target).norm(), r.error, 1e-15);  // observed on the true arm
      EXPECT_GE(r.observations, 2);
      EXPECT_EQ(r.observations, r.corrections + 1);
      EXPECT_GE(r.joint_travel, (r.q - arm.rest()).lpNorm<1>() - 1e-12);
      expect_within_limits_and_locks(arm, r);
    }
  }
}

TEST(ModelIkCorrected, OnTheModelItselfObservesOnce) {
  const Robot baxter = Robot::baxter_left_arm();
  const Eigen::Vector3d target = baxter.fk(Eigen::VectorXd::Constant(7, 0.2));
  const ModelIkResult r = marl_ik::model_ik_corrected(baxter, baxter, target);
  EXPECT_EQ(r.status, ModelIkStatus::Converged);
  EXPECT_EQ(r.observations, 1);
  EXPECT_EQ(r.corrections, 0);
  EXPECT_LE(r.error, 1e-5);
}

TEST(ModelIkCorrected, StopsAfterMaxObservations) {
  const Robot nominal = Robot::baxter_left_arm();
  const Robot arm = marl_ik::perturbed_robot(nominal, 0.2, 2);
  CorrectionSettings c;
  c.radius = 1e-9;
  c.max_observations = 3;
  const ModelIkResult r = marl_ik::model_ik_corrected(nominal, arm, arm.fk(Eigen::VectorXd::Constant(7, 0.4)), {}, c);
  EXPECT_EQ(r.status, ModelIkStatus::NotConverged);
  EXPECT_EQ(r.observations, 3);  // measured: all three taken, none within 1e-9 m (was <= 3)
}

TEST(ModelIkCorrected, RefusesAnArmWithOtherJointsOrLimits) {
  const Robot baxter = Robot::baxter_left_arm();
  const Robot planar = Robot::planar(7, 1.0);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         marl_ik::model_ik_corrected(baxter, planar, Eigen::Vector3d(0.5, 0.2, 0.1));
                       }),
                       "arm 'planar-7' must have the joints of model 'baxter_left_arm' (7)"));
  const Robot narrow = baxter.with_limits(baxter.lower() * 0.5, baxter.upper() * 0.5);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         marl_ik::model_ik_corrected(baxter, narrow, Eigen::Vector3d(0.5, 0.2, 0.1));
                       }),
                       "must have the limits and locked joints of model 'baxter_left_arm'"));
}

// --- validation -------------------------------------------------------------------------

TEST(ModelIkSettings, ValidateNamesTheField) {
  const auto msg = [](auto change) {
    ModelIkSettings s;
    change(s);
    return error_message<std::invalid_argument>([&] { s.validate(); });
  };
  EXPECT_TRUE(contains(msg([](ModelIkSettings& s) { s.tolerance = 0.0; }), "tolerance must be > 0, got 0"));
  EXPECT_TRUE(contains(msg([](ModelIkSettings& s) { s.tolerance = NAN; }), "tolerance must be finite"));
  EXPECT_TRUE(contains(msg([](ModelIkSettings& s) { s.max_iterations = 0; }), "max_iterations must be >= 1, got 0"));
  EXPECT_TRUE(contains(msg([](ModelIkSettings& s) { s.restarts = -1; }), "restarts must be >= 0, got -1"));
  EXPECT_TRUE(contains(msg([](ModelIkSettings& s) { s.damping = -1.0; }), "damping must be > 0, got -1"));
  EXPECT_TRUE(contains(msg([](ModelIkSettings& s) { s.fd_step = 0.0; }), "fd_step must be > 0, got 0"));
  EXPECT_TRUE(contains(msg([](ModelIkSettings& s) { s.max_step = INFINITY; }), "max_step must be finite"));
}

TEST(CorrectionSettings, ValidateNamesTheField) {
  const auto msg = [](auto change) {
    CorrectionSettings c;
    change(c);
    return error_message<std::invalid_argument>([&] { c.validate(); });
  };
  EXPECT_TRUE(contains(msg([](CorrectionSettings& c) { c.radius = 0.0; }), "radius must be > 0, got 0"));
  EXPECT_TRUE(contains(msg([](CorrectionSettings& c) { c.max_observations = 0; }),
                       "max_observations must be >= 1, got 0"));
  EXPECT_TRUE(contains(msg([](CorrectionSettings& c) { c.patience = 0; }), "patience must be >= 1, got 0"));
  const Robot baxter = Robot::baxter_left_arm();
  CorrectionSettings c;
  c.radius = -1.0;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         marl_ik::model_ik_corrected(baxter, baxter, Eigen::Vector3d(0.5, 0.2, 0.1), {}, c);
                       }),
                       "radius must be > 0, got -1"));
}

TEST(ModelIk, TargetAndStartAreCheckedByName) {
  const Robot baxter = Robot::baxter_left_arm();
  const Robot planar = Robot::planar(6, 1.0);
  for (const auto& solve : {marl_ik::kdl_lma_solve, marl_ik::dls_solve, marl_ik::model_ik_solve}) {
    EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                             [&] { solve(baxter, Eigen::Vector2d(0.1, 0.2), {}, {}); }),
                         "target must have size 3, got 2"));
    EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                             [&] { solve(baxter, Eigen::Vector3d(0.1, NAN, 0.2), {}, {}); }),
                         "target[1] must be finite"));
    EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solve(planar, Eigen::Vector4d::Zero(), {}, {}); }),
                         "target must have size 3 (or 2 for a planar arm), got 4"));
    EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                             [&] { solve(baxter, Eigen::Vector3d(0.5, 0.2, 0.1), {}, Eigen::VectorXd::Zero(3)); }),
                         "start must have size 7, got 3"));
    Eigen::VectorXd start = baxter.rest();
    start[3] = -1.0;  // left_e1 in [-0.05, 2.618]
    EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                             [&] { solve(baxter, Eigen::Vector3d(0.5, 0.2, 0.1), {}, start); }),
                         "start[3] (left_e1) = -1 is outside the limits ["));
    ModelIkSettings s;
    s.restarts = -2;
    EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                             [&] { solve(baxter, Eigen::Vector3d(0.5, 0.2, 0.1), s, {}); }),
                         "restarts must be >= 0, got -2"));
  }
  // A planar arm takes (x, y) targets.
  const ModelIkResult r = marl_ik::kdl_lma_solve(planar, Eigen::Vector2d(0.5, 0.3));
  EXPECT_EQ(r.status, ModelIkStatus::Converged);
  EXPECT_NEAR(r.position.z(), 0.0, 1e-12);
}

TEST(ModelIk, StatusNames) {
  EXPECT_EQ(marl_ik::to_string(ModelIkStatus::Converged), "converged");
  EXPECT_EQ(marl_ik::to_string(ModelIkStatus::NotConverged), "not_converged");
}

}  // namespace
