// Tests of marl_ik::Controller: the model-free trust-region controller of precise
// solves. It may only observe tip positions, and every observation is counted.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "marl_ik/controller.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/sensing.hpp"
#include "reaching.hpp"
#include "test_helpers.hpp"

namespace {

using marl_ik::ArmSession;
using marl_ik::ArmState;
using marl_ik::BestPose;
using marl_ik::Controller;
using marl_ik::ControllerEnd;
using marl_ik::ControllerSettings;
using marl_ik::ControllerStart;
using marl_ik::ForwardKinematics;
using marl_ik::Rng;
using marl_ik::Robot;

/// One solve from rest to `target` at `radius` with at most `budget` evaluations.
struct Scene {
  Scene(const Robot& r, const Eigen::Vector3d& t, double radius, long long budget = 3000)
      : robot(r), fk(r), target(t), session(robot, fk, arm, best, target, radius, budget, [] { return false; }) {
    arm.q = robot.rest();
    best = {arm.q, Eigen::Vector3d::Zero(), std::numeric_limits<double>::infinity()};
    arm.p = session.observe(arm.q).p;
  }
  ControllerEnd go(uint64_t seed = 0) {
    Controller c(robot, ControllerSettings{});
    Rng rng(seed);
    return c.run(session, ControllerStart{arm.q, arm.p, Eigen::MatrixXd()}, {}, rng);
  }
  Robot robot;
  ForwardKinematics fk;
  ArmState arm;
  BestPose best;
  Eigen::Vector3d target;
  ArmSession session;
};

TEST(TrustRegionStep, StaysWithinItsRadiusInUnits) {
  const Robot baxter = Robot::baxter_left_arm();
  const Eigen::MatrixXd jac = Eigen::MatrixXd::Random(3, baxter.n_active());
  const Eigen::VectorXd unit = Eigen::VectorXd::Constant(baxter.n_active(), 0.5);
  const Eigen::Vector3d e(1.0, -2.0, 0.5);  // far: the step is cut to the radius
  const Eigen::VectorXd dq = marl_ik::detail::trust_region_step(baxter, baxter.rest(), jac, e, unit, 0.2);
  EXPECT_NEAR(dq.cwiseQuotient(unit).norm(), 0.2, 0.2 * 2e-3);
  // Near: the Gauss-Newton step itself, which the linear model says removes the error.
  const Eigen::Vector3d small = 1e-4 * e;
  const Eigen::VectorXd gn = marl_ik::detail::trust_region_step(baxter, baxter.rest(), jac, small, unit, 0.2);
  EXPECT_LT((jac * gn - small).norm(), 1e-9);
}

TEST(TrustRegionStep, LeavesOutJointsPushedAgainstALimit) {
  const Robot planar = Robot::planar(3, 1.0);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(3);
  q[0] = planar.upper()[0];
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(2, 3);
  jac << 1.0, 0.2, 0.1, 0.0, 0.3, 0.2;
  const Eigen::VectorXd dq =
      marl_ik::detail::trust_region_step(planar, q, jac, Eigen::Vector2d(1e-3, 0.0), Eigen::VectorXd::Ones(3), 0.2);
  EXPECT_EQ(dq[0], 0.0);          // it would push joint 0 beyond its upper limit
  EXPECT_GT(dq.cwiseAbs().sum(), 0.0);  // the others take the motion up
}

TEST(Controller, ReachesBaxterTargetsAtATenthOfAMillimetre) {
  const Robot baxter = Robot::baxter_left_arm();
  std::mt19937_64 rng(5);
  for (int i = 0; i < 20; ++i) {
    Scene run(baxter, baxter.fk(marl_ik::testing::random_pose(baxter, rng)), 1e-4);
    EXPECT_EQ(run.go(i), ControllerEnd::Reached) << "target " << i;
    EXPECT_LE(run.best.distance, 1e-4);
  }
}

TEST(Controller, CountsEveryObservationThroughTheSession) {
  const Robot arm = Robot::continuum(marl_ik::ContinuumParams::preset("3x40"));
  Scene run(arm, Eigen::Vector3d(0.02, 0.01, 0.1), 1e-3);
  run.go();
  EXPECT_EQ(run.session.evaluations(), run.fk.evaluations());
  EXPECT_GT(run.session.evaluations(), arm.n_active());  // the probes, then steps
}

TEST(Controller, EndsWhenTheBudgetIsSpent) {
  const Robot baxter = Robot::baxter_left_arm();
  Scene run(baxter, Eigen::Vector3d(3.0, 0.0, 0.0), 1e-3, 25);  // beyond the reach: never reached
  EXPECT_EQ(run.go(), ControllerEnd::Budget);
  EXPECT_EQ(run.fk.evaluations(), 25);
}

TEST(Controller, ReachesTheTargetJustBelowAStraightContinuumTip) {
  // At the straight rest pose the bending planes do not move the tip and a target 2 mm
  // below it lies off every column of the Jacobian; the staircase probes bend first.
  const Robot arm = Robot::continuum(marl_ik::ContinuumParams::preset("3x40"));
  Scene run(arm, Eigen::Vector3d(0.0, 0.0, 0.118), 1e-3);
  EXPECT_EQ(run.go(), ControllerEnd::Reached);
}

/// A session on the Baxter measured with noise `sigma` [m], at pose q, whose target is
/// `offset` [m] from q's true tip; radius 1 mm, no budget.
struct NoisyScene {
  NoisyScene(double sigma, const Eigen::Vector3d& offset, unsigned seed)
      : robot(marl_ik::testing::noisy_baxter(sigma, 0, seed)), truth(Robot::baxter_left_arm()), fk(robot),
        session(robot, fk, arm, best, target_for(offset, seed), 1e-3, 0, [] { return false; }) {
    marl_ik::SolverConfig c;
    c.sensor_noise = sigma;
    session.set_sensing(marl_ik::Sensing(c, 3));
    arm.q = q;
    best = {q, Eigen::Vector3d::Zero(), std::numeric_limits<double>::infinity()};
  }
  Eigen::Vector3d target_for(const Eigen::Vector3d& offset, unsigned seed) {
    std::mt19937_64 rng(seed);
    q = marl_ik::testing::random_pose(truth, rng);
    return truth.fk(q) + offset;
  }
  Robot robot, truth;
  Eigen::VectorXd q;
  ForwardKinematics fk;
  ArmState arm;
  BestPose best;
  ArmSession session;
};

TEST(ControllerUnderNoise, AConfirmationNearTheRadiusStepsOnAfterItsFirstLook) {
  // 0.9 mm from the target at sigma = 0.5 mm: confirming would take ~48 observations; a
  // step from the mean of 3 lands ~0.5 mm away, where ~6 confirm. The first observation
  // chose the pose and is not evidence: 1 + 3.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    NoisyScene run(5e-4, Eigen::Vector3d(0.9e-3, 0.0, 0.0), seed);
    run.session.confirm(run.q);
    EXPECT_EQ(run.fk.evaluations(), 4) << seed;
    EXPECT_FALSE(run.best.confirmed) << seed;
  }
}

TEST(ControllerUnderNoise, APoseAtTheTargetIsMostlyConfirmedWithinTwoLooks) {
  // At the target (sigma = 0.5 mm, radius 1 mm) the rule confirms within 6 fresh
  // observations with probability ~0.92 and steps on (a noisy mean far from the target) or
  // confirms at 12 otherwise (4000 simulated confirmations of peers.Sensing, the same rule);
  // the first observation is not counted among them.
  int quick = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    NoisyScene run(5e-4, Eigen::Vector3d::Zero(), seed);
    run.session.confirm(run.q);
    EXPECT_LE(run.fk.evaluations(), 1 + 12) << seed;
    if (run.best.confirmed) EXPECT_EQ(run.best.observations, run.fk.evaluations() - 1) << seed;
    quick += run.best.confirmed && run.fk.evaluations() <= 1 + 6;
  }
  EXPECT_GE(quick, 15);
}

TEST(ControllerUnderNoise, ReachesBaxterTargetsThatAreTrulyWithinTheRadius) {
  // From a pose 40 mm off: probes above the noise, secants, confirmations; reached only
  // when the true tip is within the radius.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    NoisyScene run(5e-4, Eigen::Vector3d(0.03, -0.02, 0.02), seed);
    run.arm.p = run.session.observe(run.q).p;
    ControllerSettings settings;
    settings.sensor_noise = 5e-4;
    settings.reach = run.robot.reach();
    Controller c(run.robot, settings);
    Rng rng(seed);
    EXPECT_EQ(c.run(run.session, ControllerStart{run.q, run.arm.p, Eigen::MatrixXd()}, {}, rng), ControllerEnd::Reached)
        << seed;
    EXPECT_LE((run.truth.fk(run.best.q) - run.session.target()).norm(), 1e-3) << seed;
  }
}

}  // namespace

TEST(ControllerUnderNoise, TheRunsOfOneSolveCountTheirConfirmationsTogether) {
  // Every confirmation of a solve spends from one budget of 1 - confidence (sensing.hpp:
  // the j-th spends min(1, (1.5 / j)^2) of it): a second run of the controller in the same
  // solve (another attempt, the final check) continues the first's count, not from 1.
  const Robot robot = marl_ik::testing::noisy_baxter(5e-4, 0, 3);
  marl_ik::SolverConfig c = marl_ik::SolverConfig::for_robot(robot);
  c.target_radius = 1e-3;
  c.sensor_noise = 5e-4;
  ForwardKinematics fk(robot);
  Rng rng(1);
  int confirmations = 0;
  ArmState arm;
  arm.q = robot.rest();
  arm.p = fk.position(arm.q);
  std::vector<int> counts;
  for (const Eigen::Vector3d target : {Eigen::Vector3d(0.6, 0.5, 0.2), Eigen::Vector3d(0.65, 0.45, 0.25)}) {
    const marl_ik::Task task(robot, target, 1e-3);
    marl_ik::detail::ReachingInputs in{robot, c, task, fk, rng, [] { return false; }, nullptr, {}, &confirmations};
    BestPose best{arm.q, arm.p, (arm.p - target).norm()};
    EXPECT_EQ(marl_ik::detail::run_reaching(in, arm, best), marl_ik::detail::ReachingEnd::Reached);
    counts.push_back(confirmations);
  }
  EXPECT_GE(counts[0], 1);
  EXPECT_GE(counts[1], counts[0] + 1);  // the second run's confirmations were added to the first's
}
