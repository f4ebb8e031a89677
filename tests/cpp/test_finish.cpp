// Tests of marl_ik::ModelFreeFinish: the model-less local controller of the
// precise pipeline. It may only observe tip positions through ForwardKinematics.

#include <gtest/gtest.h>

#include <cmath>

#include "marl_ik/finish.hpp"
#include "marl_ik/robot.hpp"
#include "test_helpers.hpp"

namespace {

using marl_ik::ArmState;
using marl_ik::BestPose;
using marl_ik::FinishEnd;
using marl_ik::FinishSettings;
using marl_ik::ForwardKinematics;
using marl_ik::ModelFreeFinish;
using marl_ik::Robot;

bool never() { return false; }

/// The arm at q, its best pose there, and a target `offset` away from its tip.
struct Scene {
  Scene(const Robot& r, const Eigen::VectorXd& q, const Eigen::Vector3d& offset) : robot(r), fk(r) {
    arm.q = q;
    arm.p = fk.position(q);
    target = arm.p + offset;
    best = {arm.q, arm.p, offset.norm()};
  }
  Robot robot;
  ForwardKinematics fk;
  ArmState arm;
  BestPose best;
  Eigen::Vector3d target;
};

Eigen::VectorXd baxter_pose() {
  Eigen::VectorXd q(7);
  q << 0.3, -0.4, 0.2, 1.0, 0.1, 0.5, 0.0;
  return q;
}

TEST(ModelFreeFinish, ReachesATenthOfAMillimetreFromThreeCentimetresOnThePlanarArm) {
  const Robot arm = Robot::planar(6, 1.0);
  Eigen::VectorXd q(6);
  q << 0.4, -0.3, 0.5, 0.2, -0.6, 0.3;
  Scene scene(arm, q, Eigen::Vector3d(0.02, -0.02, 0.0));
  ModelFreeFinish finish(arm);
  const FinishEnd end = finish.run(arm, scene.fk, scene.arm, scene.best, scene.target, 1e-4, FinishSettings{}, never);
  EXPECT_EQ(end, FinishEnd::Reached);
  EXPECT_LE((scene.arm.p - scene.target).norm(), 1e-4);
  EXPECT_LE(scene.best.distance, 1e-4);
  EXPECT_TRUE(finish.has_estimate());
  EXPECT_GT(scene.arm.travel, 0.0);
  EXPECT_LE(scene.fk.evaluations(), 1 + arm.n_active() + FinishSettings{}.budget);  // its budget: 67
  EXPECT_LE(scene.fk.evaluations(), 10);  // measured: 10 samples (the first, 6 probes, 3 steps)
}

TEST(ModelFreeFinish, ReachesATenthOfAMillimetreFromThreeCentimetresOnTheBaxter) {
  const Robot baxter = Robot::baxter_left_arm();
  Scene scene(baxter, baxter_pose(), Eigen::Vector3d(0.02, 0.01, -0.015));
  ModelFreeFinish finish(baxter);
  EXPECT_EQ(finish.run(baxter, scene.fk, scene.arm, scene.best, scene.target, 1e-4, FinishSettings{}, never),
            FinishEnd::Reached);
  EXPECT_EQ(scene.arm.q[6], 0.0);  // the locked wrist roll never moves
}

TEST(ModelFreeFinish, ProbesEstimateTheJacobianOfTheActiveJoints) {
  const Robot baxter = Robot::baxter_left_arm();
  Scene scene(baxter, baxter_pose(), Eigen::Vector3d(0.05, 0.0, 0.0));
  ModelFreeFinish finish(baxter);
  FinishSettings probe_only;
  probe_only.budget = 0;  // probe, then stop before the first step
  EXPECT_EQ(finish.run(baxter, scene.fk, scene.arm, scene.best, scene.target, 1e-4, probe_only, never),
            FinishEnd::Budget);
  ASSERT_EQ(finish.jacobian().cols(), baxter.n_active());
  EXPECT_EQ(scene.fk.evaluations(), 1 + baxter.n_active());  // the first observation, then one probe a joint
  // Central differences at the start pose: the staircase probes are within O(probe) of them.
  for (int k = 0; k < baxter.n_active(); ++k) {
    Eigen::VectorXd up = baxter_pose(), down = baxter_pose();
    up[baxter.active_joints()[k]] += 1e-6;
    down[baxter.active_joints()[k]] -= 1e-6;
    const Eigen::Vector3d exact = (baxter.fk(up) - baxter.fk(down)) / 2e-6;
    // measured: at most 7.2e-4 x max(1, |column|) (was 5e-3)
    EXPECT_LT((finish.jacobian().col(k) - exact).norm(), 1e-3 * std::max(1.0, exact.norm())) << "joint " << k;
  }
}

TEST(ModelFreeFinish, AStepUpdatesTheEstimateToPredictTheMotionJustObserved) {
  const Robot arm = Robot::planar(3, 1.0);
  Scene scene(arm, Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(0.004, 0.003, 0.0));
  ModelFreeFinish finish(arm);
  FinishSettings settings;
  settings.budget = 0;  // the three probes only
  finish.run(arm, scene.fk, scene.arm, scene.best, scene.target, 1e-9, settings, never);
  const Eigen::VectorXd q_before = scene.arm.q;
  const Eigen::Vector3d p_before = scene.arm.p;
  settings.budget = 1;  // one step (a small, nearly linear one: it gets closer, so the arm stays there)
  finish.run(arm, scene.fk, scene.arm, scene.best, scene.target, 1e-9, settings, never);
  ASSERT_EQ(scene.fk.evaluations(), 1 + 3 + 1);
  ASSERT_NE(scene.arm.q, q_before);
  // Broyden's secant condition: J (q_after - q_before) = p_after - p_before.
  const Eigen::Vector3d predicted = finish.jacobian() * (scene.arm.q - q_before);
  EXPECT_LT((predicted - (scene.arm.p - p_before)).norm(), 1e-12);
}

TEST(ModelFreeFinish, StallsWhenEveryJointIsPushedAgainstItsLimit) {
  const Robot arm = Robot::planar(2, 1.0).with_limits(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 0.0));
  Scene scene(arm, Eigen::Vector2d(0.0, 0.0), Eigen::Vector3d(-0.1, 0.0, 0.0));
  ModelFreeFinish finish(arm);
  EXPECT_EQ(finish.run(arm, scene.fk, scene.arm, scene.best, scene.target, 1e-3, FinishSettings{}, never),
            FinishEnd::Stalled);
  EXPECT_EQ(scene.arm.travel, 0.0);
}

TEST(ModelFreeFinish, StopsWhenAskedTo) {
  const Robot arm = Robot::planar(6, 1.0);
  Scene scene(arm, Eigen::VectorXd::Constant(6, 0.3), Eigen::Vector3d(0.03, 0.0, 0.0));
  ModelFreeFinish finish(arm);
  EXPECT_EQ(finish.run(arm, scene.fk, scene.arm, scene.best, scene.target, 1e-4, FinishSettings{}, [] { return true; }),
            FinishEnd::Interrupted);
}

TEST(ModelFreeFinish, SetJacobianChecksItsShape) {
  ModelFreeFinish finish(Robot::planar(3, 1.0));
  EXPECT_TRUE(marl_ik::testing::contains(
      marl_ik::testing::error_message<std::invalid_argument>([&] { finish.set_jacobian(Eigen::Matrix3Xd::Zero(3, 2)); }),
      "jacobian columns must have size 3, got 2"));
  finish.set_jacobian(Eigen::Matrix3Xd::Ones(3, 3));
  EXPECT_TRUE(finish.has_estimate());
  finish.reset();
  EXPECT_FALSE(finish.has_estimate());
}

}  // namespace
