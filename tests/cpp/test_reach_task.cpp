// Tests of marl_ik::ReachTask and marl_ik::ReachBatch: the solver's step as an
// environment (increments, clamping, FK, reward, termination, truncation), the
// continuous variant, batches on threads, the input checks, and the solver's own
// learner reproducing Solver::solve through the task.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/agent.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/learner.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/reach_task.hpp"
#include "marl_ik/reward.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"

namespace {

using marl_ik::ActionIndices;
using marl_ik::ActionMatrix;
using marl_ik::BatchStep;
using marl_ik::ReachBatch;
using marl_ik::ReachStep;
using marl_ik::ReachTask;
using marl_ik::Reward;
using marl_ik::Robot;
using marl_ik::RowMatrix;
using marl_ik::SolveResult;
using marl_ik::Solver;
using marl_ik::SolverConfig;
using marl_ik::Status;

using marl_ik::testing::contains;
using marl_ik::testing::error_message;

using Mask = Eigen::Array<bool, Eigen::Dynamic, 1>;

ActionIndices indices(std::initializer_list<int64_t> values) {
  ActionIndices a(static_cast<Eigen::Index>(values.size()));
  std::copy(values.begin(), values.end(), a.data());
  return a;
}

ActionIndices constant_actions(int n, int64_t index) { return ActionIndices::Constant(n, index); }

/// Action indices drawn from a fixed-seed generator, shape n_rows x n_active.
ActionMatrix random_actions(int n_rows, int n_active, int n_actions, uint64_t seed) {
  marl_ik::Rng rng(seed);
  ActionMatrix a(n_rows, n_active);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.below(n_actions);
  return a;
}

Eigen::Vector3d planar_target() {
  Eigen::VectorXd q(6);
  q << 0.3, -0.4, 0.5, 0.2, -0.3, 0.4;
  return Robot::planar().fk(q);
}

// --- one step ---------------------------------------------------------------------

TEST(ReachTask, TakesActionsRewardAndStepLimitFromTheConfig) {
  SolverConfig c = SolverConfig::paper_planar();
  c.steps = 37;
  c.target_radius = 0.01;
  c.reward_quantum = 0.002;
  c.actions = {-0.2, 0.0, 0.05};
  const ReachTask task(Robot::planar(), c);
  EXPECT_EQ(task.actions(), c.actions);
  EXPECT_EQ(task.n_actions(), 3);
  EXPECT_EQ(task.max_increment(), 0.2);
  EXPECT_EQ(task.reward().target_radius, 0.01);
  EXPECT_EQ(task.reward().quantum, 0.002);
  EXPECT_EQ(task.max_steps(), 37);
  EXPECT_FALSE(task.started());
}

TEST(ReachTask, ResetStartsAtRestOrTheGivenPose) {
  const Robot arm = Robot::planar();
  ReachTask task(arm, SolverConfig::paper_planar());
  const Eigen::Vector3d target = planar_target();
  task.reset(target);
  EXPECT_EQ(task.q(), arm.rest());
  EXPECT_EQ(task.tip(), arm.fk(arm.rest()));
  EXPECT_EQ(task.target(), target);
  EXPECT_EQ(task.distance(), (arm.fk(arm.rest()) - target).norm());
  EXPECT_EQ(task.steps(), 0);
  EXPECT_TRUE(task.started());
  EXPECT_FALSE(task.done());

  Eigen::VectorXd q(6);
  q << 0.1, 0.2, -0.3, 0.4, 0.0, -1.0;
  task.reset(Eigen::Vector2d(target[0], target[1]), q);  // a planar target may be (x, y)
  EXPECT_EQ(task.q(), q);
  EXPECT_EQ(task.tip(), arm.fk(q));
  EXPECT_EQ(task.target(), target);
}

TEST(ReachTask, StepAddsTheChosenIncrementToEachJointThenOneFk) {
  const Robot arm = Robot::planar();
  const SolverConfig c = SolverConfig::paper_planar();
  ReachTask task(arm, c);
  task.reset(planar_target());
  const ActionIndices a = indices({0, 1, 2, 3, 4, 5});
  const ReachStep s = task.step(a);
  Eigen::VectorXd expected(6);
  for (int j = 0; j < 6; ++j) expected[j] = arm.rest()[j] + c.actions[static_cast<std::size_t>(a[j])];
  EXPECT_EQ(task.q(), expected);
  EXPECT_EQ(s.tip, arm.fk(expected));
  EXPECT_EQ(s.distance, (arm.fk(expected) - planar_target()).norm());
  EXPECT_EQ(task.steps(), 1);
}

TEST(ReachTask, RewardIsTheSolversRewardOfTheDistance) {
  const SolverConfig c = SolverConfig::paper_planar();
  const Reward reward{c.target_radius, c.reward_quantum};
  ReachTask task(Robot::planar(), c);
  task.reset(planar_target());
  const ActionMatrix a = random_actions(40, 6, task.n_actions(), 3);
  for (int k = 0; k < a.rows(); ++k) {
    const ReachStep s = task.step(a.row(k).transpose());
    EXPECT_EQ(s.reward, reward(s.distance)) << "step " << k;
    EXPECT_EQ(s.distance, (s.tip - task.target()).norm()) << "step " << k;
    EXPECT_LT(s.reward, 0.0);
  }
}

TEST(ReachTask, IncrementsAreClampedToTheJointLimits) {
  const Robot arm = Robot::planar().with_limits(Eigen::VectorXd::Constant(6, -0.1), Eigen::VectorXd::Constant(6, 0.1));
  ReachTask task(arm, SolverConfig::paper_planar());
  Eigen::VectorXd q = Eigen::VectorXd::Constant(6, 0.05);
  task.reset(planar_target(), q);
  task.step(constant_actions(6, 6));  // +0.087 each: 0.137 -> 0.1
  EXPECT_EQ(task.q(), Eigen::VectorXd::Constant(6, 0.1));
  task.step(constant_actions(6, 0));  // -0.087 each: 0.013
  task.step(constant_actions(6, 0));  // -0.074 -> clamped at -0.1
  task.step(constant_actions(6, 0));
  EXPECT_EQ(task.q(), Eigen::VectorXd::Constant(6, -0.1));
}

TEST(ReachTask, LockedJointsStayAtRest) {
  const Robot baxter = Robot::baxter_left_arm();  // left_w2 (index 6) locked
  ReachTask task(baxter, SolverConfig::paper_baxter());
  Eigen::VectorXd t(3);
  t << 0.6, 0.5, 0.2;
  task.reset(t);
  ASSERT_EQ(baxter.n_active(), 6);
  for (int k = 0; k < 5; ++k) task.step(constant_actions(6, 6));
  EXPECT_EQ(task.q()[6], baxter.rest()[6]);
  for (int j = 0; j < 6; ++j) EXPECT_NE(task.q()[j], baxter.rest()[j]) << j;
}

TEST(ReachTask, TerminatesInsideTheGoalRadiusWithRewardZero) {
  const Robot arm = Robot::planar();
  const SolverConfig c = SolverConfig::paper_planar();
  ReachTask task(arm, c);
  Eigen::VectorXd after = arm.rest();
  after.array() += c.actions[4];
  task.reset(arm.fk(after));  // the goal is one step away
  const ReachStep s = task.step(constant_actions(6, 4));
  EXPECT_TRUE(s.terminated);
  EXPECT_FALSE(s.truncated);
  EXPECT_EQ(s.reward, 0.0);
  EXPECT_EQ(s.distance, 0.0);
  EXPECT_TRUE(task.done());
  EXPECT_EQ(error_message<std::logic_error>([&] { task.step(constant_actions(6, 3)); }),
            "step after the episode terminated (the tip reached the goal); reset first");
}

TEST(ReachTask, TruncatesAtTheStepLimit) {
  SolverConfig c = SolverConfig::paper_planar();
  c.steps = 3;
  ReachTask task(Robot::planar(), c);
  task.reset(planar_target());
  EXPECT_FALSE(task.step(constant_actions(6, 3)).truncated);
  EXPECT_FALSE(task.step(constant_actions(6, 3)).truncated);
  const ReachStep last = task.step(constant_actions(6, 3));
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_TRUE(contains(error_message<std::logic_error>([&] { task.step(constant_actions(6, 3)); }),
                       "step after the episode was truncated (3 steps); reset first"));
  task.reset(planar_target());  // a new episode
  EXPECT_EQ(task.steps(), 0);
  EXPECT_FALSE(task.step(constant_actions(6, 3)).truncated);
}

TEST(ReachTask, ObservationIsTipTargetThenJoints) {
  const Robot baxter = Robot::baxter_left_arm();
  ReachTask task(baxter, SolverConfig::paper_baxter());
  Eigen::VectorXd t(3);
  t << 0.6, 0.5, 0.2;
  task.reset(t);
  task.step(constant_actions(6, 5));
  const Eigen::VectorXd obs = task.observation();
  ASSERT_EQ(obs.size(), 13);
  EXPECT_EQ(task.observation_size(), 13);
  EXPECT_EQ(Eigen::Vector3d(obs.head<3>()), task.tip());
  EXPECT_EQ(Eigen::Vector3d(obs.segment<3>(3)), task.target());
  EXPECT_EQ(Eigen::VectorXd(obs.tail(7)), task.q());
}

TEST(ReachTask, ObservationBoxHoldsTipsTargetsAndJoints) {
  const Robot baxter = Robot::baxter_left_arm();
  const ReachTask task(baxter, SolverConfig::paper_baxter());
  const Eigen::VectorXd low = task.observation_low(), high = task.observation_high();
  EXPECT_EQ(task.position_bound(), 2.0 * baxter.reach());
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(low[k], baxter.origin()[k] - 2.0 * baxter.reach());
    EXPECT_EQ(high[3 + k], baxter.origin()[k] + 2.0 * baxter.reach());
  }
  EXPECT_EQ(Eigen::VectorXd(low.tail(7)), baxter.lower());
  EXPECT_EQ(Eigen::VectorXd(high.tail(7)), baxter.upper());
}

// --- continuous increments ------------------------------------------------------------

TEST(ReachTask, IncrementsEqualToActionsGiveTheDiscreteStep) {
  const SolverConfig c = SolverConfig::paper_baxter();
  ReachTask discrete(Robot::baxter_left_arm(), c), continuous(Robot::baxter_left_arm(), c);
  Eigen::VectorXd t(3);
  t << 0.6, 0.5, 0.2;
  discrete.reset(t);
  continuous.reset(t);
  const ActionMatrix a = random_actions(20, 6, discrete.n_actions(), 5);
  for (int k = 0; k < a.rows(); ++k) {
    Eigen::VectorXd d(6);
    for (int i = 0; i < 6; ++i) d[i] = c.actions[static_cast<std::size_t>(a(k, i))];
    const ReachStep sd = discrete.step(a.row(k).transpose());
    const ReachStep sc = continuous.step_increments(d);
    EXPECT_EQ(sd.tip, sc.tip) << "step " << k;
    EXPECT_EQ(sd.reward, sc.reward) << "step " << k;
  }
  EXPECT_EQ(discrete.q(), continuous.q());
}

TEST(ReachTask, IncrementsAreClippedToTheLargestAction) {
  ReachTask task(Robot::planar(), SolverConfig::paper_planar());  // largest |action| 0.087
  task.reset(planar_target());
  Eigen::VectorXd d(6);
  d << 1.0, -1.0, 0.05, -0.087, 0.087, 0.0;
  task.step_increments(d);
  Eigen::VectorXd expected(6);
  expected << 0.087, -0.087, 0.05, -0.087, 0.087, 0.0;
  EXPECT_EQ(task.q(), expected);
}

// --- input checks ---------------------------------------------------------------------

TEST(ReachTask, RejectsActionsOfTheWrongSizeOrOutOfRange) {
  ReachTask task(Robot::planar(), SolverConfig::paper_planar());
  task.reset(planar_target());
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.step(constant_actions(5, 0)); }),
                       "actions must have size 6 (one action index per unlocked joint), got 5"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.step(indices({0, 1, 2, 7, 0, 0})); }),
                       "actions[3] must be an action index in [0, 7), got 7"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.step(indices({0, -1, 2, 3, 0, 0})); }),
                       "actions[1] must be an action index in [0, 7), got -1"));
  EXPECT_EQ(task.steps(), 0);  // a rejected step changes nothing
  EXPECT_EQ(task.q(), Robot::planar().rest());
}

TEST(ReachTask, RejectsNonFiniteOrMissizedIncrements) {
  ReachTask task(Robot::planar(), SolverConfig::paper_planar());
  task.reset(planar_target());
  Eigen::VectorXd d = Eigen::VectorXd::Zero(6);
  d[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.step_increments(d); }),
                       "increments[2] must be finite, got nan"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.step_increments(Eigen::VectorXd::Zero(7)); }),
                       "increments must have size 6 (one increment per unlocked joint), got 7"));
}

TEST(ReachTask, RejectsAStepBeforeTheFirstReset) {
  ReachTask task(Robot::planar(), SolverConfig::paper_planar());
  EXPECT_EQ(error_message<std::logic_error>([&] { task.step(constant_actions(6, 0)); }),
            "step before the first reset");
}

TEST(ReachTask, RejectsBadTargets) {
  ReachTask planar(Robot::planar(), SolverConfig::paper_planar());
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { planar.reset(Eigen::Vector4d::Zero().eval()); }),
                       "target must have size 2 or 3 for a planar arm, got 4"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { planar.reset(Eigen::Vector3d(0.5, 0.2, 0.1)); }),
                       "target[2] must be 0 for a planar arm (it moves in the x-y plane), got 0.1"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { planar.reset(Eigen::Vector3d(2.5, 0.0, 0.0)); }),
                       "target[0] = 2.5 lies outside the observation box [-2, 2] [m] (origin +- 2 x reach, reach = "
                       "1 m)"));
  ReachTask baxter(Robot::baxter_left_arm(), SolverConfig::paper_baxter());
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { baxter.reset(Eigen::Vector2d(0.5, 0.2)); }),
                       "target must have size 3, got 2"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         baxter.reset(Eigen::Vector3d(0.5, std::numeric_limits<double>::infinity(), 0.2));
                       }),
                       "target[1] must be finite, got inf"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         baxter.check_target(Eigen::Vector2d(0.5, 0.2), "targets[4]");
                       }),
                       "targets[4] must have size 3, got 2"));
  EXPECT_FALSE(baxter.started());
}

TEST(ReachTask, RejectsStartPosesOutsideTheLimitsOrMovingALockedJoint) {
  const Robot baxter = Robot::baxter_left_arm();
  ReachTask task(baxter, SolverConfig::paper_baxter());
  const Eigen::Vector3d t(0.6, 0.5, 0.2);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.reset(t, Eigen::VectorXd::Zero(6)); }),
                       "q must have size 7, got 6"));
  Eigen::VectorXd q = baxter.rest();
  q[1] = 5.0;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.reset(t, q); }),
                       "q[1] (left_s1) must be within the limits ["));
  q = baxter.rest();
  q[6] = 0.3;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.reset(t, q); }),
                       "q[6] (left_w2) is locked at its rest value 0, got 0.29999999999999999"));
  q = baxter.rest();
  q[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.reset(t, q); }),
                       "q[0] must be finite, got nan"));
}

TEST(ReachTask, RejectsAnInvalidConfig) {
  SolverConfig c = SolverConfig::paper_planar();
  c.steps = 0;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { ReachTask(Robot::planar(), c); }),
                       "steps must be >= 1, got 0"));
}

TEST(ReachTask, AFailingFkLeavesTheEpisodeAsItWas) {
  // An arm behind a callable that fails past x = 0.5 [m]: the failed step changes nothing.
  auto fk = [](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    if (q[0] > 0.5) throw std::runtime_error("the arm hit its end stop");
    return Eigen::Vector3d(q[0], 0.0, 0.0);
  };
  marl_ik::ArmDescription arm;
  arm.joint_names = {"slide"};
  arm.lower = Eigen::VectorXd::Constant(1, 0.0);
  arm.upper = Eigen::VectorXd::Constant(1, 1.0);
  arm.origin = Eigen::Vector3d::Zero();
  arm.reach = 1.0;
  const Robot robot = Robot::from_model(std::make_shared<marl_ik::FunctionModel>(1, fk), arm);
  SolverConfig c = SolverConfig::paper_baxter();
  c.actions = {-0.3, 0.3};
  ReachTask task(robot, c);
  task.reset(Eigen::Vector3d(0.9, 0.0, 0.0));
  task.step(indices({1}));
  EXPECT_EQ(task.q()[0], 0.3);
  EXPECT_TRUE(contains(error_message<std::runtime_error>([&] { task.step(indices({1})); }), "end stop"));
  EXPECT_EQ(task.q()[0], 0.3);
  EXPECT_EQ(task.tip(), Eigen::Vector3d(0.3, 0.0, 0.0));
  EXPECT_EQ(task.steps(), 1);
}

// --- batches --------------------------------------------------------------------------

/// A batch of n Baxter tasks reset to n targets, and the same as single tasks.
struct BaxterBatch {
  explicit BaxterBatch(int n) : batch(Robot::baxter_left_arm(), SolverConfig::paper_baxter(), n) {
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d t(0.5 + 0.02 * i, 0.4, 0.2);
      batch.reset(i, t, Robot::baxter_left_arm().rest());
      singles.emplace_back(Robot::baxter_left_arm(), SolverConfig::paper_baxter());
      singles.back().reset(t);
    }
  }
  ReachBatch batch;
  std::vector<ReachTask> singles;
};

// --- pose tasks --------------------------------------------------------------------

namespace {

Robot baxter7() { return Robot::baxter_left_arm().with_locked({}); }

marl_ik::Target pose_target(const Eigen::Matrix4d& frame) {
  marl_ik::Target t;
  t.position = frame.topRightCorner<3, 1>();
  t.rotation = frame.topLeftCorner<3, 3>();
  return t;
}

}  // namespace

TEST(ReachTask, PoseTaskObservesTheScaledRotationVectorToTheTarget) {
  const Robot arm = baxter7();
  const SolverConfig c = SolverConfig::for_robot(arm);
  ReachTask task(arm, c, true);
  ASSERT_EQ(task.observation_size(), 9 + 7);
  Eigen::VectorXd q = arm.rest();
  q.array() += 0.3;
  task.reset(pose_target(arm.fk_pose(q)), arm.rest());
  const ReachStep s = task.step(constant_actions(7, 4));
  const Eigen::Matrix4d frame = arm.fk_pose(task.q());
  const Eigen::Vector3d w = marl_ik::rotation_error(frame.topLeftCorner<3, 3>(), task.target_rotation());
  const Eigen::VectorXd o = task.observation();
  EXPECT_EQ(o.head<3>(), Eigen::Vector3d(frame.topRightCorner<3, 1>()));
  EXPECT_LT((o.segment<3>(6) - c.orientation_scale * w).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(o.tail(7), task.q());
  EXPECT_NEAR(s.angle, w.norm(), 1e-15);
  EXPECT_EQ(task.angle(), s.angle);
  const Eigen::VectorXd high = task.observation_high();
  EXPECT_EQ(high.segment<3>(6), Eigen::Vector3d::Constant(M_PI * c.orientation_scale));
  EXPECT_EQ(task.observation_low().segment<3>(6), Eigen::Vector3d::Constant(-M_PI * c.orientation_scale));
}

TEST(ReachTask, PoseTaskEndsOnlyWithThePositionAndTheAngleWithinTolerance) {
  const Robot arm = baxter7();
  const SolverConfig c = SolverConfig::for_robot(arm);
  ReachTask task(arm, c, true);
  Eigen::VectorXd after = arm.rest();
  after.array() += c.actions[4];
  const Eigen::Matrix4d goal = arm.fk_pose(after);
  task.reset(pose_target(goal), arm.rest());
  ReachStep s = task.step(constant_actions(7, 4));
  EXPECT_TRUE(s.terminated);
  EXPECT_EQ(s.reward, 0.0);
  // The same position, the orientation turned by 2 degrees: no goal, a reward of -1 or less.
  Eigen::Matrix4d turned = goal;
  turned.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * goal.topLeftCorner<3, 3>();
  task.reset(pose_target(turned), arm.rest());
  s = task.step(constant_actions(7, 4));
  EXPECT_LE(s.distance, c.target_radius);
  EXPECT_FALSE(s.terminated);
  EXPECT_LE(s.reward, -1.0);
  EXPECT_NEAR(s.angle, 2.0 * M_PI / 180.0, 1e-12);
}

TEST(ReachTask, PoseTaskRefusesPositionsArmsWithoutFramesAndBadRotations) {
  const Robot arm = baxter7();
  const SolverConfig c = SolverConfig::for_robot(arm);
  EXPECT_EQ(error_message<std::invalid_argument>([] { ReachTask(Robot::planar(), SolverConfig::paper_planar(), true); }),
            "'planar-6' is a planar arm: it takes position targets only");
  ReachTask task(arm, c, true);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.reset(Eigen::Vector3d(0.6, 0.5, 0.2)); }),
                       "this is a pose task"));
  Eigen::Matrix4d scaled = arm.fk_pose(arm.rest());
  scaled.topLeftCorner<3, 3>() *= 2.0;
  const marl_ik::Target t = pose_target(scaled);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { task.reset(t, arm.rest()); }),
                       "target rotation is not a rotation"));
  ReachTask positions(arm, c);
  EXPECT_EQ(error_message<std::invalid_argument>([&] { positions.reset(pose_target(arm.fk_pose(arm.rest())), arm.rest()); }),
            "this task takes position targets; make it with poses = true for pose targets");
  EXPECT_FALSE(task.started());
}

TEST(ReachBatch, EqualsSteppingTheTasksOneByOne) {
  BaxterBatch b(5);
  for (int k = 0; k < 12; ++k) {
    const ActionMatrix a = random_actions(5, 6, 9, 100 + static_cast<uint64_t>(k));
    const BatchStep s = b.batch.step(a);
    for (int i = 0; i < 5; ++i) {
      const ReachStep one = b.singles[static_cast<std::size_t>(i)].step(a.row(i).transpose());
      EXPECT_EQ(s.rewards[i], one.reward);
      EXPECT_EQ(s.distances[i], one.distance);
      EXPECT_EQ(s.terminated[i], one.terminated);
      EXPECT_EQ(s.truncated[i], one.truncated);
      EXPECT_EQ(Eigen::VectorXd(s.observations.row(i).transpose()),
                b.singles[static_cast<std::size_t>(i)].observation());
    }
  }
  EXPECT_EQ(b.batch.observations(), b.batch.step(ActionMatrix::Constant(5, 6, 3)).observations);
}

TEST(ReachBatch, ResultsDoNotDependOnTheThreads) {
  BaxterBatch one(7), two(7), all(7);
  for (int k = 0; k < 10; ++k) {
    const ActionMatrix a = random_actions(7, 6, 9, 200 + static_cast<uint64_t>(k));
    const BatchStep s1 = one.batch.step(a, {}, 1);
    const BatchStep s2 = two.batch.step(a, {}, 2);
    const BatchStep s0 = all.batch.step(a, {}, 0);
    EXPECT_EQ(s1.observations, s2.observations);
    EXPECT_EQ(s1.observations, s0.observations);
    EXPECT_EQ(s1.rewards, s2.rewards);
    EXPECT_EQ(s1.rewards, s0.rewards);
  }
  RowMatrix d = RowMatrix::Constant(7, 6, 0.01);
  EXPECT_EQ(one.batch.step_increments(d, {}, 1).observations, two.batch.step_increments(d, {}, 2).observations);
}

TEST(ReachBatch, InactiveTasksKeepTheirStateWithRewardZero) {
  BaxterBatch b(3);
  const RowMatrix before = b.batch.observations();
  Mask active(3);
  active << true, false, true;
  const BatchStep s = b.batch.step(ActionMatrix::Constant(3, 6, 6), active);
  EXPECT_EQ(b.batch.task(1).steps(), 0);
  EXPECT_EQ(Eigen::VectorXd(s.observations.row(1)), Eigen::VectorXd(before.row(1)));
  EXPECT_EQ(s.rewards[1], 0.0);
  EXPECT_FALSE(s.terminated[1]);
  EXPECT_FALSE(s.truncated[1]);
  EXPECT_EQ(b.batch.task(0).steps(), 1);
  EXPECT_LT(s.rewards[0], 0.0);
}

TEST(ReachBatch, ChecksEveryRowBeforeAnyTaskMoves) {
  BaxterBatch b(3);
  ActionMatrix a = ActionMatrix::Constant(3, 6, 2);
  a(2, 4) = 9;  // the Baxter preset has 9 actions
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { b.batch.step(a); }),
                       "actions[2][4] must be an action index in [0, 9), got 9"));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(b.batch.task(i).steps(), 0) << i;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { b.batch.step(ActionMatrix::Constant(2, 6, 0)); }),
                       "actions must have shape (3, 6) (one row per task, one column per unlocked joint), got (2, 6)"));
  RowMatrix d = RowMatrix::Zero(3, 6);
  d(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { b.batch.step_increments(d); }),
                       "increments[1][0] must be finite, got inf"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         b.batch.step(ActionMatrix::Constant(3, 6, 0), Mask::Constant(2, true));
                       }),
                       "active must have size 3 (one flag per task), got 2"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         b.batch.step(ActionMatrix::Constant(3, 6, 0), {}, -1);
                       }),
                       "threads must be >= 0, got -1"));
}

TEST(ReachBatch, RejectsStepsOfTasksNotStartedOrEnded) {
  ReachBatch batch(Robot::planar(), SolverConfig::paper_planar(), 2);
  batch.reset(0, planar_target(), Robot::planar().rest());
  EXPECT_TRUE(contains(error_message<std::logic_error>([&] { batch.step(ActionMatrix::Constant(2, 6, 3)); }),
                       "tasks[1]: step before the first reset"));
  Mask first(2);
  first << true, false;
  EXPECT_NO_THROW(batch.step(ActionMatrix::Constant(2, 6, 3), first));
}

TEST(ReachBatch, RejectsBadSizesAndTaskIndices) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         ReachBatch(Robot::planar(), SolverConfig::paper_planar(), 0);
                       }),
                       "n_tasks must be >= 1, got 0"));
  ReachBatch batch(Robot::planar(), SolverConfig::paper_planar(), 2);
  EXPECT_TRUE(contains(error_message<std::out_of_range>([&] { batch.task(2); }),
                       "i must be a task index in [0, 2), got 2"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] {
                         batch.reset(1, Eigen::Vector3d(0.5, 0.2, 0.3), Robot::planar().rest());
                       }),
                       "tasks[1]: target[2] must be 0 for a planar arm"));
}

// --- the solver's learner through the task ----------------------------------------------

/// Solver::run_attempt's episode loop (reward-guided restarts, one attempt) with every
/// step taken by a ReachTask: the learner, the tile coder and the random draws are the
/// solver's, only the step is the task's.
struct Replay {
  Eigen::VectorXd q;
  double error = 0.0;
  int episodes = 0;
  long long actions = 0;
  int goal_hits = 0;
  bool converged = false;
};

Replay solve_through_the_task(const Solver& solver, const Eigen::Vector3d& target, uint64_t seed) {
  const SolverConfig& c = solver.config();
  const Robot& robot = solver.robot();
  const marl_ik::TileCoder& coder = solver.tile_coder();
  marl_ik::SarsaTeam team(robot.n_active(), coder.n_features(), static_cast<int>(c.actions.size()),
                          coder.tilings(), c.trace_mode,
                          {c.alpha, c.gamma, c.lambda, c.trace_cutoff, c.divergence_limit});
  marl_ik::Rng rng(seed);
  ReachTask task(robot, c);
  std::vector<int32_t> s(static_cast<std::size_t>(coder.tilings()));
  ActionIndices a(robot.n_active());

  Replay out;
  task.reset(target);
  Eigen::VectorXd best_q = robot.rest();
  double best_reward = task.reward()(task.distance());
  out.q = best_q;
  out.error = task.distance();
  double epsilon = c.epsilon;
  for (int episode = 0; episode < c.episodes && !(out.converged && c.stop_on_convergence); ++episode) {
    const bool greedy = out.goal_hits >= c.greedy_after;
    if (greedy) epsilon = 0.0;
    task.reset(target, best_q);
    coder.active_features(task.tip(), s.data());
    team.begin_episode(s.data(), epsilon, rng);
    ++out.episodes;
    while (true) {
      for (int i = 0; i < a.size(); ++i) a[i] = team.actions()[static_cast<std::size_t>(i)];
      const ReachStep step = task.step(a);
      ++out.actions;
      if (step.distance < out.error) {
        out.error = step.distance;
        out.q = task.q();
      }
      if (step.terminated) {
        team.learn_terminal(step.reward);
        ++out.goal_hits;
        out.converged = out.converged || greedy;
        break;
      }
      if (step.reward > best_reward) {
        best_reward = step.reward;
        best_q = task.q();
        if (!greedy) epsilon *= 0.5;
      }
      coder.active_features(step.tip, s.data());
      EXPECT_TRUE(team.learn_step(step.reward, s.data(), epsilon, rng));
      if (step.truncated) break;
    }
  }
  return out;
}

void expect_replay_equals_solve(const Solver& solver, const Eigen::Vector3d& target, uint64_t seed) {
  const SolveResult res = solver.solve(target, seed);
  const Replay replay = solve_through_the_task(solver, target, seed);
  EXPECT_EQ(res.status == Status::Converged, replay.converged) << "seed " << seed;
  EXPECT_EQ(res.episodes, replay.episodes) << "seed " << seed;
  EXPECT_EQ(res.actions, replay.actions) << "seed " << seed;
  EXPECT_EQ(res.goal_hits, replay.goal_hits) << "seed " << seed;
  EXPECT_EQ(res.q, replay.q) << "seed " << seed;  // bit for bit
  EXPECT_EQ(res.error, replay.error) << "seed " << seed;
}

TEST(ReachTask, TheSolversLearnerThroughTheTaskReproducesSolvePlanar) {
  const Solver solver(Robot::planar(), SolverConfig::paper_planar());
  for (uint64_t seed = 0; seed < 3; ++seed) expect_replay_equals_solve(solver, planar_target(), seed);
}

TEST(ReachTask, TheSolversLearnerThroughTheTaskReproducesSolveBaxter) {
  SolverConfig c = SolverConfig::paper_baxter();
  c.episodes = 60;  // bounded: the replay must match whether or not it converges
  const Solver solver(Robot::baxter_left_arm(), c);
  Eigen::VectorXd q(7);
  q << 0.3, -0.3, 0.2, 1.0, -0.2, 0.9, 0.0;
  expect_replay_equals_solve(solver, Robot::baxter_left_arm().fk(q), 1);
}

}  // namespace
