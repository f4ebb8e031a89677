// Tests of task.hpp and of oriented solves: what a position, pose or direction target's
// error, motion and goal test are, which arms refuse oriented targets, and solves of
// poses (the Baxter with its seven joints) and of tool directions (the continuum arm)
// that end within both tolerances, as the arm's own frame confirms.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "marl_ik/config.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/pose.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/task.hpp"

namespace {

using marl_ik::ContinuumParams;
using marl_ik::ForwardKinematics;
using marl_ik::OrientationSettings;
using marl_ik::Robot;
using marl_ik::Solver;
using marl_ik::SolverConfig;
using marl_ik::Target;
using marl_ik::Task;
using marl_ik::TipObservation;
using marl_ik::testing::contains;
using marl_ik::testing::error_message;
using marl_ik::testing::random_pose;

Robot baxter7() { return Robot::baxter_left_arm().with_locked({}); }

TipObservation frame_at(const Robot& robot, const Eigen::VectorXd& q) {
  const Eigen::Matrix4d f = robot.fk_pose(q);
  TipObservation o;
  o.p = f.topRightCorner<3, 1>();
  o.R = f.topLeftCorner<3, 3>();
  return o;
}

Target pose_target(const TipObservation& o) {
  Target t;
  t.position = o.p;
  t.rotation = o.R;
  return t;
}

TEST(PositionTask, ErrorIsTheTargetMinusTheTipAndScoreItsLength) {
  const Robot arm = Robot::baxter_left_arm();
  const Task task(arm, Eigen::Vector3d(0.5, 0.2, 0.1), 1e-3);
  EXPECT_EQ(task.rows(), 3);
  EXPECT_FALSE(task.oriented());
  TipObservation o;
  o.p = Eigen::Vector3d(0.4, 0.25, 0.1);
  EXPECT_TRUE(task.error(o).isApprox(Eigen::Vector3d(0.1, -0.05, 0.0)));
  EXPECT_DOUBLE_EQ(task.score(o), (o.p - Eigen::Vector3d(0.5, 0.2, 0.1)).norm());
  EXPECT_EQ(task.angle(o), 0.0);
  EXPECT_EQ(Task(Robot::planar(6, 1.0), Eigen::Vector3d(0.5, 0.2, 0.0), 1e-3).rows(), 2);
}

TEST(PoseTask, ErrorVanishesAtTheTargetAndGrowsWithTheRotationScaled) {
  const Robot arm = baxter7();
  std::mt19937_64 rng(3);
  const TipObservation at = frame_at(arm, random_pose(arm, rng));
  const OrientationSettings settings{0.01, 0.25};
  const Task task(arm, pose_target(at), 1e-3, settings);
  EXPECT_EQ(task.rows(), 6);
  EXPECT_LT(task.error(at).norm(), 1e-12);
  EXPECT_TRUE(task.reached(at));

  TipObservation turned = at;
  turned.R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix() * at.R;
  EXPECT_NEAR(task.angle(turned), 0.2, 1e-12);
  EXPECT_NEAR(task.error(turned).tail<3>().norm(), 0.25 * 0.2, 1e-12);
  EXPECT_NEAR(task.score(turned), 0.25 * 0.2, 1e-12);
  EXPECT_FALSE(task.reached(turned));  // in place, but turned by 0.2 rad > 0.01
}

TEST(PoseTask, ReachedNeedsBothThePositionAndTheAngle) {
  const Robot arm = baxter7();
  std::mt19937_64 rng(4);
  const TipObservation at = frame_at(arm, random_pose(arm, rng));
  const Task task(arm, pose_target(at), 1e-3, OrientationSettings{0.01, 0.3});
  EXPECT_TRUE(task.reached(0.9e-3, 0.009));
  EXPECT_FALSE(task.reached(1.1e-3, 0.0));
  EXPECT_FALSE(task.reached(0.0, 0.011));
}

TEST(PoseTask, MotionIsTheChangeOfTheError) {
  const Robot arm = baxter7();
  std::mt19937_64 rng(5);
  const Eigen::VectorXd q = random_pose(arm, rng);
  const Task task(arm, pose_target(frame_at(arm, random_pose(arm, rng))), 1e-3, OrientationSettings{});
  Eigen::VectorXd q2 = q;
  q2[2] += 1e-3;
  const TipObservation a = frame_at(arm, q), b = frame_at(arm, q2);
  EXPECT_TRUE(task.motion(a, b).isApprox(task.error(a) - task.error(b), 1e-12));
  EXPECT_TRUE(task.motion(a, b).head<3>().isApprox(b.p - a.p, 1e-12));
}

TEST(DirectionTask, SpinningAboutTheToolAxisChangesNothing) {
  const Robot arm = baxter7();
  std::mt19937_64 rng(6);
  const TipObservation at = frame_at(arm, random_pose(arm, rng));
  Target t;
  t.position = at.p;
  t.direction = at.R * arm.tool_axis();
  const Task task(arm, t, 1e-3, OrientationSettings{});
  EXPECT_EQ(task.rows(), 6);
  TipObservation spun = at;
  spun.R = at.R * Eigen::AngleAxisd(1.3, arm.tool_axis()).toRotationMatrix();
  EXPECT_LT(task.error(spun).norm(), 1e-12);
  EXPECT_NEAR(task.angle(spun), 0.0, 1e-7);
  TipObservation tilted = at;
  tilted.R = Eigen::AngleAxisd(0.1, at.R * Eigen::Vector3d::UnitX()).toRotationMatrix() * at.R;
  EXPECT_NEAR(task.angle(tilted), 0.1, 1e-9);
}

TEST(DirectionTask, UsesTheToolAxisTheRobotDeclares) {
  const Robot arm = baxter7().with_tool_axis(Eigen::Vector3d::UnitX());
  std::mt19937_64 rng(7);
  const TipObservation at = frame_at(arm, random_pose(arm, rng));
  Target t;
  t.position = at.p;
  t.direction = at.R.col(0);  // the tip's x axis
  EXPECT_NEAR(Task(arm, t, 1e-3, OrientationSettings{}).angle(at), 0.0, 1e-7);
  t.direction = at.R.col(2);  // its z axis: a quarter turn away
  EXPECT_NEAR(Task(arm, t, 1e-3, OrientationSettings{}).angle(at), M_PI / 2, 1e-9);
}

TEST(OrientedTask, PlanarArmsAndArmsWithoutFramesRefuseIt) {
  Target t;
  t.position = Eigen::Vector3d(0.5, 0.2, 0.0);
  t.direction = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [&] { Task(Robot::planar(6, 1.0), t, 1e-3, OrientationSettings{}); }),
                       "planar arm"));
}

TEST(SolverTargets, BadPoseInputNamesTheTarget) {
  const Robot arm = baxter7();
  const Solver solver(arm, SolverConfig::for_robot(arm));
  Target t;
  t.position = Eigen::Vector3d(0.5, 0.2, 0.1);
  t.rotation = Eigen::Matrix3d::Identity() * 2.0;  // not a rotation
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solver.solve(t); }), "target.rotation"));
  t.rotation = Eigen::Matrix3d::Identity();
  t.direction = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solver.solve(t); }), "rotation and a direction"));
  t.rotation.reset();
  t.direction = Eigen::Vector3d::Zero();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solver.solve(t); }), "target.direction"));
  t.direction = Eigen::Vector3d(std::nan(""), 0.0, 1.0);
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solver.solve(t); }), "target.direction"));
  std::vector<Target> many(2, t);
  many[0].direction = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solver.solve_many(many); }), "targets[1]"));
}

TEST(SolverTargets, OrientationFieldsAreCheckedByName) {
  SolverConfig c;
  c.orientation_tolerance = 0.0;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { c.validate(); }), "orientation_tolerance"));
  c = SolverConfig();
  c.orientation_scale = -1.0;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { c.validate(); }), "orientation_scale"));
}

TEST(OrientedSolve, BaxterWithSevenJointsReachesPosesWithinBothTolerances) {
  const Robot arm = baxter7();
  SolverConfig config = SolverConfig::for_robot(arm);
  config.target_radius = 1e-3;
  const Solver solver(arm, config);
  std::mt19937_64 rng(11);
  std::vector<Target> targets;
  for (int i = 0; i < 8; ++i) targets.push_back(pose_target(frame_at(arm, random_pose(arm, rng))));
  const std::vector<marl_ik::SolveResult> results = solver.solve_many(targets, 3);
  for (std::size_t i = 0; i < results.size(); ++i) {
    const marl_ik::SolveResult& r = results[i];
    ASSERT_TRUE(r.reached) << i << " " << marl_ik::to_string(r.status);
    EXPECT_TRUE(r.oriented);
    const TipObservation end = frame_at(arm, r.q);  // the arm's own frame at the answer
    EXPECT_LE((end.p - targets[i].position).norm(), 1e-3) << i;
    EXPECT_LE(marl_ik::rotation_error(end.R, *targets[i].rotation).norm(), config.orientation_tolerance) << i;
    EXPECT_NEAR(r.angle_error, marl_ik::rotation_error(end.R, *targets[i].rotation).norm(), 1e-12) << i;
  }
}

TEST(OrientedSolve, ContinuumArmPointsItsToolAlongADirection) {
  const Robot arm = Robot::continuum(ContinuumParams::preset("3x40"));
  SolverConfig config = SolverConfig::for_robot(arm);
  config.target_radius = 1e-3;
  config.orientation_tolerance = M_PI / 180.0;
  const Solver solver(arm, config);
  std::mt19937_64 rng(12);
  for (int i = 0; i < 6; ++i) {
    const TipObservation at = frame_at(arm, random_pose(arm, rng));
    Target t;
    t.position = at.p;
    t.direction = at.R * arm.tool_axis();
    const marl_ik::SolveResult r = solver.solve(t, static_cast<uint64_t>(i));
    ASSERT_TRUE(r.reached) << i << " " << marl_ik::to_string(r.status);
    const TipObservation end = frame_at(arm, r.q);
    EXPECT_LE((end.p - t.position).norm(), 1e-3) << i;
    EXPECT_LE(marl_ik::angle_between(end.R * arm.tool_axis(), *t.direction), M_PI / 180.0) << i;
  }
}

TEST(OrientedSolve, PositionTargetsGiveTheSameResultThroughEitherEntry) {
  const Robot arm = Robot::baxter_left_arm();
  SolverConfig config = SolverConfig::for_robot(arm);
  config.target_radius = 1e-3;
  const Solver solver(arm, config);
  std::mt19937_64 rng(13);
  const Eigen::Vector3d p = arm.fk(random_pose(arm, rng));
  Target t;
  t.position = p;
  const marl_ik::SolveResult a = solver.solve(Eigen::VectorXd(p), 2), b = solver.solve(t, 2);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.fk_evaluations, b.fk_evaluations);
  EXPECT_FALSE(b.oriented);
  EXPECT_EQ(b.angle_error, 0.0);
}

}  // namespace
