// Tests of marl_ik::Reward and marl_ik::Solver: reaching planar and Baxter
// targets, determinism, threading, the episode history, safety and input checks.

#include <gtest/gtest.h>

#include "test_helpers.hpp"

#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "marl_ik/agent.hpp"
#include "marl_ik/config.hpp"
#include "marl_ik/errors.hpp"
#include "marl_ik/forward_model.hpp"
#include "marl_ik/models/function.hpp"
#include "marl_ik/reward.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"

namespace {

using marl_ik::EpisodeRecord;
using marl_ik::Reward;
using marl_ik::Robot;
using marl_ik::SolveMode;
using marl_ik::SolveResult;
using marl_ik::Solver;
using marl_ik::SolverConfig;
using marl_ik::Status;
using marl_ik::TraceMode;

using marl_ik::testing::contains;
using marl_ik::testing::error_message;

/// Joint vectors inside the limits whose tips are the test targets.
Eigen::VectorXd planar_q(int which) {
  Eigen::VectorXd q(6);
  switch (which) {
    case 0: q << 0.3, -0.4, 0.5, 0.2, -0.3, 0.4; break;
    case 1: q << 0.8, 0.3, 0.2, -0.4, 0.6, 0.1; break;
    default: q << -0.5, 0.4, 0.4, 0.3, 0.2, 0.1; break;
  }
  return q;
}

Eigen::VectorXd baxter_q() {
  Eigen::VectorXd q(7);
  q << 0.3, -0.3, 0.2, 1.0, -0.2, 0.9, 0.0;
  return q;
}

const Solver& planar_solver() {
  static const Solver solver(Robot::planar(), SolverConfig::paper_planar());
  return solver;
}

const Solver& baxter_solver() {
  static const Solver solver(Robot::baxter_left_arm(), SolverConfig::paper_baxter());
  return solver;
}

void expect_within_limits(const Robot& robot, const Eigen::VectorXd& q) {
  ASSERT_EQ(q.size(), robot.n_joints());
  for (int i = 0; i < robot.n_joints(); ++i) {
    EXPECT_TRUE(std::isfinite(q[i])) << "q[" << i << "]";
    EXPECT_GE(q[i], robot.lower()[i]) << "q[" << i << "]";
    EXPECT_LE(q[i], robot.upper()[i]) << "q[" << i << "]";
  }
}

void expect_same_history(const std::vector<EpisodeRecord>& a, const std::vector<EpisodeRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t e = 0; e < a.size(); ++e) {
    EXPECT_EQ(a[e].accumulated_reward, b[e].accumulated_reward) << "episode " << e;
    EXPECT_EQ(a[e].best_reward, b[e].best_reward) << "episode " << e;
    EXPECT_EQ(a[e].steps, b[e].steps) << "episode " << e;
    EXPECT_EQ(a[e].epsilon, b[e].epsilon) << "episode " << e;
    EXPECT_EQ(a[e].reached_goal, b[e].reached_goal) << "episode " << e;
  }
}

void expect_identical(const SolveResult& a, const SolveResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.q, b.q);  // bit-identical
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.target, b.target);
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.reached, b.reached);
  EXPECT_EQ(a.episodes, b.episodes);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.fk_evaluations, b.fk_evaluations);
  EXPECT_EQ(a.goal_hits, b.goal_hits);
  expect_same_history(a.history, b.history);
}

// --- reward ------------------------------------------------------------------------

TEST(Reward, ZeroInsideTargetRadius) {
  const Reward reward{0.008, 0.001};
  EXPECT_EQ(reward(0.0), 0.0);
  EXPECT_EQ(reward(0.005), 0.0);
  EXPECT_EQ(reward(0.008), 0.0);  // the boundary belongs to the goal
}

TEST(Reward, MinusOneJustOutsideTargetRadius) {
  const Reward reward{0.008, 0.001};
  EXPECT_EQ(reward(0.0080001), -1.0);
  EXPECT_EQ(reward(0.0085), -1.0);
}

TEST(Reward, GrowsByOneLevelPerQuantum) {
  // -ceil((d - r) / q): (0.0125 - 0.008) / 0.001 = 4.5 -> -5; (0.1005 - 0.008) / 0.001 = 92.5 -> -93.
  const Reward reward{0.008, 0.001};
  EXPECT_EQ(reward(0.0125), -5.0);
  EXPECT_EQ(reward(0.1005), -93.0);
  // Another radius and quantum: (0.075 - 0.05) / 0.01 = 2.5 -> -3.
  EXPECT_EQ((Reward{0.05, 0.01})(0.075), -3.0);
  for (double d : {0.0093, 0.0417, 0.2566, 1.33}) {
    EXPECT_EQ(reward(d), -std::ceil((d - 0.008) / 0.001)) << d;
  }
}

TEST(Reward, DefaultsMatchPaper) {
  const Reward reward;
  EXPECT_DOUBLE_EQ(reward.target_radius, 0.008);
  EXPECT_DOUBLE_EQ(reward.quantum, 0.001);
}

// --- solver construction -----------------------------------------------------------

TEST(Solver, PlanarPresetCodesPlaneWithGivenRanges) {
  const Solver& solver = planar_solver();
  EXPECT_EQ(solver.tile_coder().dims(), 2);
  EXPECT_EQ(solver.tile_coder().tilings(), 4);
  EXPECT_EQ(solver.tile_coder().ranges().r_max, 1.0);
  EXPECT_EQ(solver.tile_coder().origin(), Eigen::Vector3d::Zero());
  EXPECT_EQ(solver.robot().n_joints(), 6);
}

TEST(Solver, BaxterPresetEstimatesRangesAboutShoulder) {
  const Solver& solver = baxter_solver();
  EXPECT_EQ(solver.tile_coder().dims(), 3);
  EXPECT_EQ(solver.tile_coder().origin(), solver.robot().origin());
  // The estimate, the farthest of 4096 sampled tips plus a margin of 2 % of the sampled
  // span, covers the proven reach (1.2814 m; measured r_max = 1.3019 m), and the margin
  // cannot take it beyond 1.02 x the reach.
  EXPECT_GE(solver.tile_coder().ranges().r_max, solver.robot().reach());
  EXPECT_LE(solver.tile_coder().ranges().r_max, 1.02 * solver.robot().reach());
}

TEST(Solver, BaxterLearnerFitsInSixteenMegabytes) {
  const Solver& solver = baxter_solver();
  const std::size_t weights = static_cast<std::size_t>(solver.tile_coder().n_features()) *
                              solver.config().actions.size() * solver.robot().n_active();
  EXPECT_GE(solver.learner_bytes(), weights * sizeof(double));
  EXPECT_LE(solver.learner_bytes(), 16u * 1024 * 1024);
}

TEST(Solver, StatusHasNames) {
  EXPECT_EQ(marl_ik::to_string(Status::Converged), "converged");
  EXPECT_EQ(marl_ik::to_string(Status::Reached), "reached");
  EXPECT_EQ(marl_ik::to_string(Status::NotReached), "not_reached");
  EXPECT_EQ(marl_ik::to_string(Status::Diverged), "diverged");
}

// --- reaching -----------------------------------------------------------------------

TEST(Solver, ReachesPlanarTargetWithPaperPreset) {
  const Solver& solver = planar_solver();
  const Eigen::Vector3d target = solver.robot().fk(planar_q(0));
  const SolveResult res = solver.solve(target, 1);
  EXPECT_EQ(res.status, Status::Converged);
  EXPECT_LE(res.error, 0.008);
  EXPECT_TRUE(res.reached);
  ASSERT_EQ(res.q.size(), 6);
  expect_within_limits(solver.robot(), res.q);
  EXPECT_EQ(res.position, solver.robot().fk(res.q));
  EXPECT_EQ(res.target, target);
  EXPECT_DOUBLE_EQ(res.error, (res.position - target).norm());
  EXPECT_GE(res.goal_hits, solver.config().greedy_after + 1);
  EXPECT_GT(res.fk_evaluations, res.actions);
}

TEST(Solver, PlanarTargetMayBeGivenAsTwoCoordinates) {
  const Solver& solver = planar_solver();
  const Eigen::Vector3d target = solver.robot().fk(planar_q(1));
  expect_identical(solver.solve(Eigen::Vector2d(target.x(), target.y()), 3), solver.solve(target, 3));
}

TEST(Solver, RestPoseInsideGoalConvergesWithoutEpisodes) {
  const Solver& solver = planar_solver();
  const Eigen::Vector3d target = solver.robot().fk(solver.robot().rest()) + Eigen::Vector3d(0.003, 0.002, 0.0);
  const SolveResult res = solver.solve(target, 0);
  EXPECT_EQ(res.status, Status::Converged);
  EXPECT_EQ(res.episodes, 0);
  EXPECT_TRUE(res.history.empty());
  EXPECT_EQ(res.actions, 0);
  EXPECT_TRUE(res.reached);
  EXPECT_EQ(res.q, solver.robot().rest());
  EXPECT_NEAR(res.error, std::sqrt(0.003 * 0.003 + 0.002 * 0.002), 1e-12);
}

TEST(Solver, ReachableBaxterTargetGivesFiniteResultWithWristRollAtRest) {
  const Solver& solver = baxter_solver();
  const Robot& baxter = solver.robot();
  const Eigen::Vector3d target = baxter.fk(baxter_q());
  const SolveResult res = solver.solve(target, 1);
  EXPECT_NE(res.status, Status::Diverged);
  EXPECT_TRUE(std::isfinite(res.error));
  expect_within_limits(baxter, res.q);
  EXPECT_EQ(res.q[6], baxter.rest()[6]);  // left_w2 is locked
  EXPECT_EQ(res.position, baxter.fk(res.q));
  EXPECT_DOUBLE_EQ(res.error, (res.position - target).norm());
  EXPECT_EQ(static_cast<int>(res.history.size()), res.episodes);
  EXPECT_LE(res.episodes, solver.config().episodes);
  // Any progress at all: the best pose is no farther than the rest pose.
  EXPECT_LE(res.error, (baxter.fk(baxter.rest()) - target).norm());
}

TEST(Solver, LockedJointStaysAtCustomRest) {
  Eigen::VectorXd rest = Robot::baxter_left_arm().rest();
  rest[6] = 1.0;
  const Robot baxter = Robot::baxter_left_arm().with_rest(rest);
  SolverConfig config = SolverConfig::paper_baxter();
  config.episodes = 20;
  const Solver solver(baxter, config);
  const SolveResult res = solver.solve(baxter.fk(baxter_q()), 2);
  EXPECT_EQ(res.q[6], 1.0);
}

// --- determinism and threads ----------------------------------------------------------

TEST(Solver, SameSeedGivesBitIdenticalResult) {
  const Solver& solver = planar_solver();
  const Eigen::Vector3d target = solver.robot().fk(planar_q(2));
  expect_identical(solver.solve(target, 7), solver.solve(target, 7));
  const Eigen::Vector3d baxter_target = baxter_solver().robot().fk(baxter_q());
  expect_identical(baxter_solver().solve(baxter_target, 5), baxter_solver().solve(baxter_target, 5));
}

TEST(Solver, DifferentSeedsUsuallyDiffer) {
  const Solver& solver = planar_solver();
  const Eigen::Vector3d target = solver.robot().fk(planar_q(0));
  const SolveResult base = solver.solve(target, 0);
  int differ = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const SolveResult other = solver.solve(target, seed);
    differ += other.q != base.q || other.actions != base.actions;
  }
  EXPECT_EQ(differ, 5);  // measured: each of the five other seeds gives another solve
}

TEST(Solver, SolveManyOnTwoThreadsEqualsSequentialSolves) {
  const Solver& solver = planar_solver();
  Eigen::MatrixXd targets(3, 3);
  for (int i = 0; i < 3; ++i) targets.row(i) = solver.robot().fk(planar_q(i)).transpose();
  const uint64_t seed = 10;
  const std::vector<SolveResult> parallel = solver.solve_many(targets, seed, 2);
  ASSERT_EQ(parallel.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE("target " + std::to_string(i));
    expect_identical(parallel[i], solver.solve(targets.row(i).transpose(), seed + i));
  }
  const std::vector<SolveResult> single = solver.solve_many(targets, seed, 1);
  for (int i = 0; i < 3; ++i) expect_identical(parallel[i], single[i]);
}

TEST(Solver, SolveManyAcceptsTwoColumnsForPlanarArm) {
  const Solver& solver = planar_solver();
  Eigen::MatrixXd targets(2, 2);
  for (int i = 0; i < 2; ++i) targets.row(i) = solver.robot().fk(planar_q(i)).head<2>().transpose();
  const std::vector<SolveResult> res = solver.solve_many(targets, 4, 0);
  ASSERT_EQ(res.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    expect_identical(res[i], solver.solve(targets.row(i).transpose(), 4 + i));
  }
}

TEST(Solver, SolveManyOfNoTargetsIsEmpty) {
  EXPECT_TRUE(planar_solver().solve_many(Eigen::MatrixXd(0, 3), 0, 2).empty());
}

// --- history -------------------------------------------------------------------------------

TEST(Solver, HistoryHasOneRecordPerEpisodeWithNonIncreasingEpsilon) {
  const Solver& solver = planar_solver();
  const SolverConfig& c = solver.config();
  ASSERT_TRUE(c.reward_guided);
  const SolveResult res = solver.solve(solver.robot().fk(planar_q(1)), 2);
  ASSERT_EQ(static_cast<int>(res.history.size()), res.episodes);
  ASSERT_GT(res.episodes, 0);
  EXPECT_EQ(res.history.front().epsilon, c.epsilon);
  long long actions = 0;
  int hits = 0;
  for (std::size_t e = 0; e < res.history.size(); ++e) {
    const EpisodeRecord& r = res.history[e];
    if (e > 0) {
      EXPECT_LE(r.epsilon, res.history[e - 1].epsilon) << "episode " << e;
      EXPECT_GE(r.best_reward, res.history[e - 1].best_reward) << "episode " << e;
    }
    EXPECT_GE(r.steps, 1);
    EXPECT_LE(r.steps, c.steps);
    EXPECT_LE(r.accumulated_reward, 0.0);
    EXPECT_LE(r.best_reward, 0.0);
    actions += r.steps;
    hits += r.reached_goal;
  }
  EXPECT_EQ(res.actions, actions);
  EXPECT_EQ(res.goal_hits, hits);
  // Converged: the last episode was greedy and reached the goal.
  ASSERT_EQ(res.status, Status::Converged);
  EXPECT_EQ(res.history.back().epsilon, 0.0);
  EXPECT_TRUE(res.history.back().reached_goal);
}

TEST(Solver, WorksWithoutRewardGuidance) {
  SolverConfig config = SolverConfig::paper_planar();
  config.reward_guided = false;
  config.episodes = 100;
  const Solver solver(Robot::planar(), config);
  const Eigen::Vector3d target = solver.robot().fk(planar_q(0));
  const SolveResult res = solver.solve(target, 3);
  EXPECT_NE(res.status, Status::Diverged);
  EXPECT_TRUE(std::isfinite(res.error));
  expect_within_limits(solver.robot(), res.q);
  EXPECT_EQ(res.position, solver.robot().fk(res.q));
  EXPECT_EQ(static_cast<int>(res.history.size()), res.episodes);
  // Without the mechanism epsilon is never halved: it stays at its start until greedy.
  for (const EpisodeRecord& r : res.history) {
    EXPECT_TRUE(r.epsilon == config.epsilon || r.epsilon == 0.0) << r.epsilon;
  }
  expect_identical(res, solver.solve(target, 3));
}

TEST(Solver, HistoryBestRewardIsBestRewardSeenSoFar) {
  // EpisodeRecord::best_reward is "the best reward seen so far in the solve": it never
  // decreases, it is never below the mean step reward of its episode, and it is 0 once
  // an episode has ended in the goal (reward 0), with or without reward guidance.
  for (bool guided : {true, false}) {
    SCOPED_TRACE(guided ? "reward_guided" : "no reward guidance");
    SolverConfig config = SolverConfig::paper_planar();
    config.reward_guided = guided;
    config.episodes = 100;
    const Solver solver(Robot::planar(), config);
    const SolveResult res = solver.solve(solver.robot().fk(planar_q(0)), 3);
    ASSERT_FALSE(res.history.empty());
    bool goal_seen = false;
    for (std::size_t e = 0; e < res.history.size(); ++e) {
      const EpisodeRecord& r = res.history[e];
      goal_seen = goal_seen || r.reached_goal;
      EXPECT_GE(r.best_reward, r.accumulated_reward / r.steps) << "episode " << e;
      if (e > 0) {
        EXPECT_GE(r.best_reward, res.history[e - 1].best_reward) << "episode " << e;
      }
      if (goal_seen) {
        EXPECT_EQ(r.best_reward, 0.0) << "episode " << e;
      }
    }
  }
}

TEST(Solver, RunsEveryEpisodeWhenNotStoppingOnConvergence) {
  SolverConfig config = SolverConfig::paper_planar();
  config.stop_on_convergence = false;
  config.episodes = 60;
  const Solver solver(Robot::planar(), config);
  const SolveResult res = solver.solve(solver.robot().fk(planar_q(0)), 1);
  EXPECT_EQ(res.episodes, 60);
  EXPECT_EQ(res.history.size(), 60u);
  // Seed 1 converges on this target well within 60 episodes; the run then goes on greedily.
  EXPECT_EQ(res.status, Status::Converged);
}

TEST(Solver, TinyBudgetReportsNotReached) {
  SolverConfig config = SolverConfig::paper_planar();
  config.episodes = 1;
  config.steps = 1;
  const Solver solver(Robot::planar(), config);
  // A target 0.5 m from the rest tip cannot be reached in one action of at most 0.087 rad.
  const SolveResult res = solver.solve(Eigen::Vector2d(0.5, 0.0), 0);
  EXPECT_EQ(res.status, Status::NotReached);
  EXPECT_FALSE(res.reached);
  EXPECT_EQ(res.episodes, 1);
  EXPECT_EQ(res.actions, 1);
  EXPECT_GT(res.error, 0.008);
}

// --- safety -----------------------------------------------------------------------------

TEST(Solver, HugeStepSizeNeverReturnsNan) {
  SolverConfig config = SolverConfig::paper_baxter();
  config.alpha = 1.0;
  config.trace_mode = TraceMode::Accumulating;
  config.lambda = 1.0;
  config.episodes = 50;
  const Solver solver(Robot::baxter_left_arm(), config);
  const Robot& baxter = solver.robot();
  for (uint64_t seed : {0u, 1u}) {
    const SolveResult res = solver.solve(baxter.fk(baxter_q()), seed);
    SCOPED_TRACE("seed " + std::to_string(seed) + ", status " + marl_ik::to_string(res.status));
    EXPECT_TRUE(std::isfinite(res.error));
    expect_within_limits(baxter, res.q);
    EXPECT_TRUE(res.position.allFinite());
    EXPECT_EQ(static_cast<int>(res.history.size()), res.episodes);
    for (const EpisodeRecord& r : res.history) EXPECT_TRUE(std::isfinite(r.accumulated_reward));
  }
}

// --- input checks ---------------------------------------------------------------------------

TEST(SolverValidation, TargetOfWrongSizeNamesTarget) {
  const std::string baxter_msg = error_message<std::invalid_argument>(
      [] { baxter_solver().solve(Eigen::Vector2d(0.5, 0.5)); });
  EXPECT_TRUE(contains(baxter_msg, "target"));
  EXPECT_TRUE(contains(baxter_msg, "3"));
  EXPECT_TRUE(contains(baxter_msg, "2"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { planar_solver().solve(Eigen::Vector4d(0.5, 0.5, 0.0, 0.0)); }),
                       "target"));
}

TEST(SolverValidation, NanTargetNamesTheIndex) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { baxter_solver().solve(Eigen::Vector3d(0.5, std::nan(""), 0.2)); }),
                       "target[1]"));
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([] { planar_solver().solve(Eigen::Vector2d(INFINITY, 0.0)); }),
      "target[0]"));
}

TEST(SolverValidation, PlanarTargetOutOfPlaneIsRejected) {
  const std::string msg = error_message<std::invalid_argument>(
      [] { planar_solver().solve(Eigen::Vector3d(0.5, 0.2, 0.1)); });
  EXPECT_TRUE(contains(msg, "target[2]"));
}

TEST(SolverValidation, SolveManyNamesTheBadRow) {
  Eigen::MatrixXd targets(3, 3);
  targets << 0.5, 0.2, 0.0,  //
      0.4, std::nan(""), 0.0,  //
      0.3, 0.3, 0.0;
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { planar_solver().solve_many(targets, 0, 2); }),
      "targets[1]"));
  targets(1, 1) = 0.1;
  targets(2, 2) = 0.4;  // out of the plane
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { planar_solver().solve_many(targets, 0, 2); }),
      "targets[2]"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { baxter_solver().solve_many(Eigen::MatrixXd::Zero(2, 4), 0, 1); }),
                       "targets[0]"));
}

TEST(SolverValidation, CheckTargetNamesTheGivenArgument) {
  EXPECT_EQ(planar_solver().check_target(Eigen::Vector2d(0.4, -0.2), "goal"), Eigen::Vector3d(0.4, -0.2, 0.0));
  EXPECT_EQ(baxter_solver().check_target(Eigen::Vector3d(0.4, -0.2, 0.3), "goal"),
            Eigen::Vector3d(0.4, -0.2, 0.3));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { baxter_solver().check_target(Eigen::Vector2d(0.4, 0.1), "goal"); }),
                       "goal"));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([] {
                         planar_solver().check_target(Eigen::Vector3d(0.4, 0.1, NAN), "targets[4]");
                       }),
                       "targets[4][2]"));
}

TEST(SolverValidation, SolveManyRejectsNegativeThreadCount) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { planar_solver().solve_many(Eigen::MatrixXd::Zero(1, 2), 0, -1); }),
                       "threads"));
}

}  // namespace

// --- stopping: caller's flag, time budget, unreachable targets --------------------------

namespace {

/// A config whose solves run until they are stopped: a huge budget, and a goal radius
/// (1e-12 m) that no pose hits, for a reachable target (an unreachable one is refused
/// before learning starts).
SolverConfig endless(SolverConfig config) {
  config.episodes = 1000000;
  config.target_radius = 1e-12;  // reachable, but not by the paper's learner
  config.refine_below = 0.0;     // (the precise pipeline's finish gets there)
  return config;
}

}  // namespace

TEST(Solver, SetStopFlagEndsTheSolveAsInterrupted) {
  const Solver solver(Robot::planar(), endless(SolverConfig::paper_planar()));
  std::atomic<bool> stop{true};
  const SolveResult res = solver.solve(Eigen::Vector2d(0.5, 0.3), 0, &stop);
  EXPECT_EQ(res.status, Status::Interrupted);
  // The flag is read every step (the time budget every 128), so a flag set before the
  // solve stops it before the first action: measured 0 actions, 1 FK sample (the rest pose).
  EXPECT_EQ(res.actions, 0);
  EXPECT_EQ(res.fk_evaluations, 1);
  EXPECT_TRUE(std::isfinite(res.error));
}

TEST(Solver, StopFlagSetFromAnotherThreadEndsSolveMany) {
  const Solver solver(Robot::planar(), endless(SolverConfig::paper_planar()));
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop = true;
  });
  const Eigen::MatrixXd targets = Eigen::MatrixXd::Constant(6, 2, 0.4);
  const std::vector<SolveResult> results = solver.solve_many(targets, 0, 2, &stop);
  stopper.join();
  ASSERT_EQ(results.size(), 6u);
  for (const SolveResult& r : results) EXPECT_EQ(r.status, Status::Interrupted);
}

TEST(Solver, MaxSecondsEndsTheSolveWithTimeLimit) {
  SolverConfig config = endless(SolverConfig::paper_baxter());
  config.max_seconds = 0.02;
  const Solver solver(Robot::baxter_left_arm(), config);
  const SolveResult res = solver.solve(Eigen::Vector3d(0.6, 0.5, 0.2), 0);
  EXPECT_EQ(res.status, Status::TimeLimit);
  EXPECT_GE(res.seconds, 0.02);
  EXPECT_LT(res.episodes, 1000000);
}

TEST(Solver, TargetBeyondReachIsOutOfReachWithItsDistance) {
  SolverConfig config = SolverConfig::paper_planar();
  config.episodes = 3;
  const Solver solver(Robot::planar(6, 1.0), config);
  const SolveResult res = solver.solve(Eigen::Vector2d(0.0, 1.25), 0);
  EXPECT_EQ(res.status, Status::OutOfReach);
  EXPECT_NEAR(res.target_distance, 1.25, 1e-12);
  EXPECT_NEAR(res.reach, 1.0, 1e-12);
  EXPECT_EQ(to_string(res.status), "out_of_reach");
}

TEST(Robot, ReachBoundsEveryTipPosition) {
  const Robot baxter = Robot::baxter_left_arm();
  EXPECT_NEAR(Robot::planar(6, 1.0).reach(), 1.0, 1e-12);
  const Eigen::MatrixXd tips = [&] {
    Eigen::MatrixXd t(200, 3);
    marl_ik::Rng rng(7);
    for (int i = 0; i < 200; ++i) {
      Eigen::VectorXd q = baxter.rest();
      for (int j = 0; j < baxter.n_joints(); ++j)
        q[j] = baxter.lower()[j] + rng.uniform() * (baxter.upper()[j] - baxter.lower()[j]);
      t.row(i) = baxter.fk(q).transpose();
    }
    return t;
  }();
  for (int i = 0; i < tips.rows(); ++i) {
    EXPECT_LE((tips.row(i).transpose() - baxter.origin()).norm(), baxter.reach());
  }
}

TEST(SolverValidation, NegativeMaxSecondsIsRejectedByName) {
  SolverConfig config = SolverConfig::paper_planar();
  config.max_seconds = -1.0;
  try {
    config.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_seconds"), std::string::npos) << e.what();
  }
}

// --- attempts: fresh learners until one reaches the goal (beyond the paper) -------------

TEST(Solver, OneAttemptIsThePaperAndTheDefault) {
  EXPECT_EQ(SolverConfig::paper_planar().attempts, 1);
  EXPECT_EQ(SolverConfig::paper_baxter().attempts, 1);
}

TEST(Solver, FurtherAttemptsRunOnlyWhileTheGoalIsMissed) {
  // A budget too small for one attempt: every attempt runs, and their work adds up.
  SolverConfig config = SolverConfig::paper_planar();
  config.episodes = 2;
  config.steps = 5;
  config.attempts = 3;
  const Solver solver(Robot::planar(), config);
  const SolveResult res = solver.solve(Eigen::Vector2d(0.0, 0.6), 4);
  EXPECT_EQ(res.attempts, 3);
  EXPECT_EQ(res.episodes, 6);
  EXPECT_EQ(res.actions, 30);
  ASSERT_EQ(res.history.size(), 6u);
  EXPECT_EQ(res.history[0].attempt, 0);
  EXPECT_EQ(res.history[5].attempt, 2);
  // A target the first attempt reaches makes no second attempt, and equals one attempt.
  SolverConfig easy = SolverConfig::paper_planar();
  easy.attempts = 3;
  const Robot arm = Robot::planar();
  const Eigen::Vector3d target = arm.fk((Eigen::VectorXd(6) << 0.4, -0.3, 0.5, 0.2, -0.6, 0.3).finished());
  const SolveResult once = Solver(arm, SolverConfig::paper_planar()).solve(target, 1);
  const SolveResult up_to_three = Solver(arm, easy).solve(target, 1);
  ASSERT_TRUE(once.reached);
  EXPECT_EQ(up_to_three.attempts, 1);
  EXPECT_EQ(up_to_three.q, once.q);
  EXPECT_EQ(up_to_three.actions, once.actions);
}

TEST(Solver, AttemptsKeepTheClosestPoseAndStayDeterministic) {
  SolverConfig config = SolverConfig::paper_baxter();
  config.episodes = 3;
  config.attempts = 2;
  const Solver solver(Robot::baxter_left_arm(), config);
  const Robot& baxter = solver.robot();
  const Eigen::Vector3d target = baxter.fk(baxter_q());
  const SolveResult a = solver.solve(target, 9);
  const SolveResult b = solver.solve(target, 9);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.actions, b.actions);
  SolverConfig first_only = config;
  first_only.attempts = 1;
  const SolveResult first = Solver(baxter, first_only).solve(target, 9);
  EXPECT_LE(a.error, first.error);
  EXPECT_NEAR((baxter.fk(a.q) - target).norm(), a.error, 1e-12);
}

// --- precision: the precise pipeline below refine_below --------------------------------

SolverConfig precise(const Robot& robot, double radius) {
  SolverConfig c = SolverConfig::for_robot(robot);
  c.target_radius = radius;
  return c;
}

TEST(SolverPrecision, ReachesATenthOfAMillimetreOnThePlanarArmAndTheBaxter) {
  for (const Robot& robot : {Robot::planar(6, 1.0), Robot::baxter_left_arm()}) {
    const Solver solver(robot, precise(robot, 1e-4));
    const Eigen::Vector3d target = robot.is_planar() ? robot.fk(planar_q(1)) : robot.fk(baxter_q());
    const SolveResult r = solver.solve(target, 3);
    EXPECT_EQ(r.status, Status::Reached) << robot.name();
    EXPECT_TRUE(r.reached) << robot.name();
    EXPECT_LE(r.error, 1e-4) << robot.name();
    EXPECT_NEAR((robot.fk(r.q) - target).norm(), r.error, 1e-15) << robot.name();
    EXPECT_EQ(r.stages, 0) << robot.name();  // the controller alone: no learning stage by default
    EXPECT_EQ(r.episodes, 0) << robot.name();
    EXPECT_GT(r.joint_travel, 0.0) << robot.name();
    expect_within_limits(robot, r.q);
  }
}

TEST(SolverPrecision, IsDeterministicForASeed) {
  const Robot baxter = Robot::baxter_left_arm();
  const Solver solver(baxter, precise(baxter, 1e-3));
  const SolveResult a = solver.solve(baxter.fk(baxter_q()), 5);
  const SolveResult b = solver.solve(baxter.fk(baxter_q()), 5);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.fk_evaluations, b.fk_evaluations);
  EXPECT_EQ(a.joint_travel, b.joint_travel);
}

TEST(SolverPrecision, TheTargetRadiusDecidesThePipeline) {
  const Robot arm = Robot::planar(6, 1.0);
  const Eigen::Vector3d target = arm.fk(planar_q(0));
  SolverConfig paper = SolverConfig::paper_planar();  // 8 mm: the paper's single stage
  const SolveResult coarse = Solver(arm, paper).solve(target, 1);
  EXPECT_EQ(coarse.stages, 1);
  paper.refine_below = 0.0;  // never refine, even at 1 mm: the paper's learner alone
  paper.target_radius = 1e-3;
  paper.episodes = 5;
  const SolveResult unrefined = Solver(arm, paper).solve(target, 1);
  EXPECT_EQ(unrefined.stages, 1);
  EXPECT_EQ(unrefined.episodes, 5);
}

TEST(SolverPrecision, ModeAutoPicksThePipelineByRefineBelow) {
  const Robot arm = Robot::planar(6, 1.0);
  const Eigen::Vector3d target = arm.fk(planar_q(1));
  SolverConfig c = precise(arm, 1e-3);
  SolverConfig forced = c;
  forced.mode = SolveMode::Precise;
  expect_identical(Solver(arm, c).solve(target, 2), Solver(arm, forced).solve(target, 2));
  c = SolverConfig::paper_planar();  // 8 mm: the paper's single stage
  forced = c;
  forced.mode = SolveMode::Paper;
  expect_identical(Solver(arm, c).solve(target, 2), Solver(arm, forced).solve(target, 2));
}

TEST(SolverPrecision, ModePaperRunsThePapersStageAtAnyRadius) {
  const Robot arm = Robot::planar(6, 1.0);
  const Eigen::Vector3d target = arm.fk(planar_q(0));
  SolverConfig paper = precise(arm, 1e-3);
  paper.episodes = 5;
  paper.mode = SolveMode::Paper;
  SolverConfig never = paper;  // the older spelling: never refine
  never.mode = SolveMode::Auto;
  never.refine_below = 0.0;
  const SolveResult r = Solver(arm, paper).solve(target, 1);
  EXPECT_EQ(r.stages, 1);
  EXPECT_EQ(r.episodes, 5);
  expect_identical(r, Solver(arm, never).solve(target, 1));
}

TEST(SolverPrecision, ModePreciseRunsThePrecisePipelineAtThePapersRadius) {
  const Robot arm = Robot::planar(6, 1.0);
  const Eigen::Vector3d target = arm.fk(planar_q(2));
  SolverConfig c = SolverConfig::paper_planar();  // 8 mm
  c.mode = SolveMode::Precise;
  const SolveResult r = Solver(arm, c).solve(target, 4);
  EXPECT_EQ(r.status, Status::Reached);  // the precise pipeline's status: no convergence
  EXPECT_LE(r.error, c.target_radius);
  // The same pipeline as the first target of a sequence (which starts at rest, afresh).
  Eigen::MatrixXd one(1, 3);
  one.row(0) = target.transpose();
  const SolveResult first = Solver(arm, SolverConfig::paper_planar()).solve_sequence(one, 4)[0];
  expect_identical(r, first);
  EXPECT_EQ(r.stages, first.stages);
  EXPECT_EQ(r.joint_travel, first.joint_travel);
}

TEST(SolverPrecision, ModePreciseStartingInsideTheRadiusIsReachedNotConverged) {
  const Robot arm = Robot::planar(6, 1.0);
  SolverConfig c = SolverConfig::paper_planar();
  const Eigen::Vector3d at_rest = arm.fk(arm.rest());
  EXPECT_EQ(Solver(arm, c).solve(at_rest, 0).status, Status::Converged);  // the paper's stage
  c.mode = SolveMode::Precise;
  const SolveResult r = Solver(arm, c).solve(at_rest, 0);
  EXPECT_EQ(r.status, Status::Reached);
  EXPECT_EQ(r.episodes, 0);
  EXPECT_EQ(r.stages, 0);
}

TEST(SolverPrecision, JointTravelAddsUpEveryStepOfThePapersMode) {
  // The planar arm behind a function model that records every pose it is asked about:
  // the solve samples the rest pose, then one pose a step. With reward guidance off each
  // episode starts again at rest, and the solve ends at the best pose. The travel is the
  // sum of |dq|_1 over those motions, replayed here from the recorded poses.
  const Robot plain = Robot::planar(6, 1.0);
  auto seen = std::make_shared<std::vector<Eigen::VectorXd>>();
  marl_ik::ArmDescription desc;
  desc.joint_names = plain.joint_names();
  desc.lower = plain.lower();
  desc.upper = plain.upper();
  desc.rest = plain.rest();
  desc.dims = 2;
  desc.origin = plain.origin();
  desc.reach = plain.reach();
  const auto fk = [plain, seen](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    seen->push_back(q);
    return plain.fk(q);
  };
  const Robot arm = Robot::from_model(std::make_shared<marl_ik::FunctionModel>(6, fk, 2), desc);
  SolverConfig c = SolverConfig::paper_planar();
  c.episodes = 2;
  c.steps = 3;
  c.reward_guided = false;
  const Eigen::Vector3d target = plain.fk(planar_q(2));
  const SolveResult r = Solver(arm, c).solve(target, 4);
  const SolveResult on_the_planar_arm = Solver(plain, c).solve(target, 4);
  EXPECT_EQ(r.q, on_the_planar_arm.q);  // the recording changes nothing
  EXPECT_EQ(r.joint_travel, on_the_planar_arm.joint_travel);
  ASSERT_EQ(r.actions, 6);
  ASSERT_EQ(r.history.size(), 2u);
  ASSERT_EQ(seen->size(), 7u);  // the rest pose, then six steps
  ASSERT_EQ(seen->front(), plain.rest());
  double travel = 0.0;
  std::size_t k = 1;
  Eigen::VectorXd at = plain.rest();
  for (const marl_ik::EpisodeRecord& episode : r.history) {
    travel += (plain.rest() - at).lpNorm<1>();  // back to the episode's start
    at = plain.rest();
    for (int step = 0; step < episode.steps; ++step, ++k) {
      const double motion = ((*seen)[k] - at).lpNorm<1>();
      EXPECT_LE(motion, 6 * 0.087 + 1e-12) << "step " << k;  // at most the largest action on every joint
      travel += motion;
      at = (*seen)[k];
    }
  }
  EXPECT_NE(r.q, at);  // seed 4: the best pose is not the last, so the return to it counts too
  travel += (r.q - at).lpNorm<1>();
  // Measured: 2.3694 rad, the replay equal bit for bit (test_solver
  // --gtest_filter='SolverPrecision.JointTravel*' --gtest_output=json:/dev/stdout records it).
  RecordProperty("joint_travel", std::to_string(r.joint_travel));
  EXPECT_NEAR(r.joint_travel, travel, 1e-14);  // nine motions of at most 0.52 rad: rounding only
}

// --- sequences: learning carried from one target to the next -----------------------------

Eigen::MatrixXd baxter_circle(int n, double spacing) {
  Eigen::VectorXd q(7);
  q << 0.0, -0.3, 0.0, 1.2, 0.0, 0.8, 0.0;
  const Eigen::Vector3d centre = Robot::baxter_left_arm().fk(q);
  const double radius = n * spacing / (2.0 * M_PI);
  Eigen::MatrixXd path(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    path.row(i) = (centre + radius * Eigen::Vector3d(0.0, std::cos(t), std::sin(t))).transpose();
  }
  return path;
}

TEST(SolverSequence, FollowsAPathFiveMillimetresApartInAFewSamplesPerTarget) {
  const Robot baxter = Robot::baxter_left_arm();
  SolverConfig c = SolverConfig::for_robot(baxter);
  c.target_radius = 1e-3;
  Solver solver(baxter, c);
  const std::vector<SolveResult> results = solver.solve_sequence(baxter_circle(40, 0.005), 0);
  ASSERT_EQ(results.size(), 40u);
  long long after_ten = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    EXPECT_TRUE(results[i].reached) << i;
    if (i >= 10) {
      after_ten += results[i].fk_evaluations;
      EXPECT_LE(results[i].fk_evaluations, 2) << i;  // measured: 0 to 2 samples a target
    }
  }
  // Measured: 31 samples for the last 30 targets (test_solver
  // --gtest_filter='SolverSequence.FollowsAPath*' --gtest_output=json:/dev/stdout records it).
  RecordProperty("samples_after_ten", std::to_string(after_ten));
  EXPECT_LE(after_ten, 31);
  EXPECT_EQ(solver.experience().solved.size(), 40u);
  EXPECT_EQ(solver.experience().q, results.back().q);  // the arm stays where the last target left it
}

TEST(SolverSequence, ModePaperRunsThePapersStageForEveryTarget) {
  const Robot arm = Robot::planar(6, 1.0);
  Eigen::MatrixXd targets(3, 3);
  for (int i = 0; i < 3; ++i) targets.row(i) = arm.fk(planar_q(i)).transpose();
  SolverConfig c = SolverConfig::for_robot(arm);
  c.mode = SolveMode::Paper;
  c.episodes = 40;
  Solver solver(arm, c);
  for (const SolveResult& r : solver.solve_sequence(targets, 3)) {
    EXPECT_EQ(r.stages, 1);
    EXPECT_LE(r.episodes, 40);
    EXPECT_NE(r.status, Status::Diverged);
  }
}

TEST(SolverSequence, IsDeterministicAndForgetStartsAfresh) {
  const Robot arm = Robot::planar(6, 1.0);
  Eigen::MatrixXd targets(3, 3);
  targets.row(0) = arm.fk(planar_q(0)).transpose();
  targets.row(1) = arm.fk(planar_q(1)).transpose();
  targets.row(2) = arm.fk(planar_q(2)).transpose();
  Solver a(arm, SolverConfig::for_robot(arm));
  Solver b(arm, SolverConfig::for_robot(arm));
  const auto first = a.solve_sequence(targets, 7);
  const auto same = b.solve_sequence(targets, 7);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(first[i].q, same[i].q);
    EXPECT_EQ(first[i].fk_evaluations, same[i].fk_evaluations);
  }
  a.forget();
  EXPECT_TRUE(a.experience().solved.empty());
  const auto again = a.solve_sequence(targets, 7);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(again[i].q, first[i].q);
}

TEST(SolverSequence, ACopyCarriesOnFromACopyOfTheExperience) {
  const Robot arm = Robot::planar(6, 1.0);
  Eigen::MatrixXd first(1, 3), next(1, 3);
  first.row(0) = arm.fk(planar_q(0)).transpose();
  next.row(0) = arm.fk(planar_q(1)).transpose();
  Solver solver(arm, SolverConfig::for_robot(arm));
  solver.solve_sequence(first, 1);
  Solver copy = solver;
  const auto a = solver.solve_sequence(next, 2);
  const auto b = copy.solve_sequence(next, 2);
  EXPECT_EQ(a[0].q, b[0].q);
  EXPECT_EQ(solver.experience().solved.size(), 2u);
  EXPECT_EQ(copy.experience().solved.size(), 2u);
}

TEST(SolverSequence, SolveIsNotChangedByASequenceOnTheSameSolver) {
  const Robot arm = Robot::planar(6, 1.0);
  Solver solver(arm, SolverConfig::paper_planar());
  const Eigen::Vector3d target = arm.fk(planar_q(2));
  const SolveResult before = solver.solve(target, 3);
  Eigen::MatrixXd targets(1, 3);
  targets.row(0) = arm.fk(planar_q(0)).transpose();
  solver.solve_sequence(targets, 0);
  const SolveResult after = solver.solve(target, 3);
  EXPECT_EQ(before.q, after.q);
  EXPECT_EQ(before.episodes, after.episodes);
}

TEST(SolverSequence, NamesTheBadRow) {
  const Robot arm = Robot::planar(6, 1.0);
  Solver solver(arm, SolverConfig::for_robot(arm));
  Eigen::MatrixXd targets = Eigen::MatrixXd::Zero(2, 3);
  targets(1, 2) = 0.5;
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solver.solve_sequence(targets, 0); }),
                       "targets[1][2] must be 0 for a planar arm"));
}

// --- targets beyond a proven reach: refused before learning -----------------------------

namespace {

/// A planar two-link arm (links 0.6 and 0.4 m) written out by hand: a forward model
/// without a reach bound, so its robot's reach is estimated from FK samples.
class TwoLinkModel : public marl_ik::ForwardModel {
 public:
  class Workspace : public marl_ik::ForwardModelWorkspace {
   public:
    Eigen::Vector3d tip(const Eigen::VectorXd& q) override {
      return {0.6 * std::cos(q[0]) + 0.4 * std::cos(q[0] + q[1]), 0.6 * std::sin(q[0]) + 0.4 * std::sin(q[0] + q[1]),
              0.0};
    }
    Eigen::Matrix3Xd points(const Eigen::VectorXd& q, int) override {
      Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, 3);
      out.col(1) << 0.6 * std::cos(q[0]), 0.6 * std::sin(q[0]), 0.0;
      out.col(2) = tip(q);
      return out;
    }
  };
  int n_joints() const override { return 2; }
  std::unique_ptr<marl_ik::ForwardModelWorkspace> workspace() const override { return std::make_unique<Workspace>(); }
  std::string kind() const override { return "two_link"; }
};

Robot two_link_robot() {
  marl_ik::ArmDescription arm;
  arm.joint_names = {"shoulder", "elbow"};
  arm.lower = Eigen::Vector2d::Constant(-M_PI);
  arm.upper = Eigen::Vector2d::Constant(M_PI);
  arm.dims = 2;
  return Robot::from_model(std::make_shared<TwoLinkModel>(), arm);
}

}  // namespace

TEST(Solver, TargetAt1e300IsOutOfReachBeforeLearningWithFiniteFields) {
  // It used to learn until the TD error overflowed: diverged, error = inf.
  const Solver& solver = planar_solver();
  const SolveResult res = solver.solve(Eigen::Vector2d(1e300, 0.0), 0);
  EXPECT_EQ(res.status, Status::OutOfReach);
  EXPECT_EQ(res.episodes, 0);
  EXPECT_EQ(res.attempts, 0);
  EXPECT_EQ(res.actions, 0);
  EXPECT_TRUE(res.history.empty());
  EXPECT_EQ(res.q, solver.robot().rest());
  EXPECT_NEAR((res.position - Eigen::Vector3d(1.0, 0.0, 0.0)).norm(), 0.0, 1e-12);  // the rest pose's tip
  EXPECT_EQ(res.fk_evaluations, 1);
  EXPECT_DOUBLE_EQ(res.target_distance, 1e300);
  EXPECT_DOUBLE_EQ(res.error, 1e300);
  EXPECT_DOUBLE_EQ(res.reach, 1.0);
  EXPECT_FALSE(res.reached);
}

TEST(Solver, TargetWithinTheGoalRadiusBeyondTheReachIsStillLearned) {
  // 4 mm beyond the reach of 1 m, inside the 8 mm radius: a pose may reach it.
  SolverConfig config = SolverConfig::paper_planar();
  config.episodes = 5;
  const SolveResult res = Solver(Robot::planar(), config).solve(Eigen::Vector2d(0.0, 1.004), 0);
  EXPECT_GT(res.episodes, 0);
  EXPECT_EQ(res.attempts, 1);
}

TEST(Solver, EstimatedReachDecidesOutOfReachOnlyAfterLearning) {
  const Robot arm = two_link_robot();
  ASSERT_TRUE(arm.reach_estimated());
  SolverConfig config = SolverConfig::paper_planar();
  config.episodes = 3;
  const SolveResult res = Solver(arm, config).solve(Eigen::Vector2d(5.0, 0.0), 0);
  EXPECT_EQ(res.status, Status::OutOfReach);
  EXPECT_EQ(res.episodes, 3);
}

TEST(SolverValidation, TargetWhoseDistanceOverflowsIsRefusedByName) {
  EXPECT_TRUE(contains(error_message<std::invalid_argument>(
                           [] { baxter_solver().solve(Eigen::Vector3d(1.7e308, 1.7e308, 1.7e308)); }),
                       "target is too far from the origin of 'baxter_left_arm' for its distance to be a finite number"));
  Eigen::MatrixXd targets = Eigen::MatrixXd::Zero(2, 2);
  targets.row(1) << -1.7e308, 1.7e308;
  EXPECT_TRUE(contains(
      error_message<std::invalid_argument>([&] { planar_solver().solve_many(targets, 0, 1); }), "targets[1] is too far"));
}

// --- big and parallel runs: workers, pooled learners, threads that cannot start ---------

TEST(Solver, WorkersAreCappedAtTheCoresAndTheTargets) {
  const Solver& solver = planar_solver();
  const int cores = Solver::cores();
  ASSERT_GE(cores, 1);
  EXPECT_EQ(solver.workers(1000, 500), std::min(cores, 500));
  EXPECT_EQ(solver.workers(0, 1000), cores);
  EXPECT_EQ(solver.workers(1, 1000), 1);
  EXPECT_EQ(solver.workers(0, 1), 1);
  EXPECT_EQ(solver.workers(8, 0), 1);
  EXPECT_EQ(Solver::max_idle_learners(), static_cast<std::size_t>(cores));
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { solver.workers(-1, 5); }),
                       "threads must be >= 0, got -1"));
}

TEST(Solver, SolveManyOn500ThreadsKeepsAtMostCoresIdleLearners) {
  // 500 threads used to leave 500 learners (7 MB each on the Baxter) in the pool.
  SolverConfig config = SolverConfig::paper_planar();
  config.episodes = 1;
  const Solver solver(Robot::planar(), config);
  const Eigen::MatrixXd targets = solver.robot().fk(planar_q(0)).head<2>().transpose().replicate(500, 1);
  EXPECT_EQ(solver.solve_many(targets, 0, 500).size(), 500u);
  EXPECT_GE(solver.idle_learners(), 1u);
  EXPECT_LE(solver.idle_learners(), Solver::max_idle_learners());
}

TEST(Solver, ManyThreadsSolvingAtOnceLeaveAtMostCoresIdleLearners) {
  SolverConfig config = endless(SolverConfig::paper_planar());
  config.max_seconds = 0.02;  // each solve holds its learner this long, so that they overlap
  const Solver solver(Robot::planar(), config);
  std::vector<std::thread> callers;
  for (int t = 0; t < 16; ++t) callers.emplace_back([&] { solver.solve(Eigen::Vector2d(0.5, 0.3), 0); });
  for (auto& c : callers) c.join();
  EXPECT_GE(solver.idle_learners(), 1u);
  EXPECT_LE(solver.idle_learners(), Solver::max_idle_learners());
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MARL_IK_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define MARL_IK_SANITIZED 1
#endif
#endif

TEST(SolverStart, WorkerThatCannotStartRaisesNamingTheCountsAfterJoiningTheOthers) {
  // It used to abort the process (std::terminate, exit 134) with the started thread
  // still joinable. In a child process, the address space is limited so that the
  // first worker's stack fits and the second's does not.
#ifdef MARL_IK_SANITIZED
  GTEST_SKIP() << "sanitizers reserve their own address space and thread stacks";
#endif
  if (Solver::cores() < 2) GTEST_SKIP() << "one core: solve_many starts no thread";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  SolverConfig config = SolverConfig::paper_planar();
  config.episodes = 20;
  const Solver solver(Robot::planar(), config);
  const Eigen::MatrixXd targets = solver.robot().fk(planar_q(0)).head<2>().transpose().replicate(64, 1);
  const auto limited_solve_many = [&] {
    pthread_attr_t attr;
    std::size_t stack = 0;
    pthread_getattr_default_np(&attr);
    pthread_attr_getstacksize(&attr, &stack);
    long pages = 0;
    std::ifstream("/proc/self/statm") >> pages;
    const rlim_t used = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE));
    const rlimit limit{used + stack + stack / 2, used + stack + stack / 2};
    setrlimit(RLIMIT_AS, &limit);
    try {
      solver.solve_many(targets, 0, 64);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "%s\n", e.what());
      std::_Exit(0);
    }
    std::_Exit(1);
  };
  EXPECT_EXIT(limited_solve_many(), ::testing::ExitedWithCode(0),
              "solve_many could not start worker thread 2 of 2 \\(threads = 64\\): .*; use fewer threads");
}

// --- save and load ---------------------------------------------------------------------

TEST(SolverFile, ATrainedSolverRoundTripsToIdenticalResults) {
  const Robot baxter = Robot::baxter_left_arm();
  Solver trained(baxter, SolverConfig::for_robot(baxter));
  const Eigen::MatrixXd first = baxter_circle(12, 0.02);
  trained.solve_sequence(first, 0);
  const std::string path = ::testing::TempDir() + "/marl_ik_trained_solver.json";
  trained.save(path);
  Solver loaded = Solver::load(path);
  EXPECT_EQ(loaded.robot().fingerprint(), baxter.fingerprint());
  EXPECT_EQ(marl_ik::to_json(loaded.config()), marl_ik::to_json(trained.config()));
  EXPECT_EQ(loaded.experience().solved.size(), trained.experience().solved.size());
  Eigen::MatrixXd next(3, 3);
  next.row(0) = baxter.fk(baxter_q()).transpose();
  next.row(1) = baxter_circle(12, 0.03).row(5);
  next.row(2) = baxter_circle(12, 0.03).row(9);
  const auto a = trained.solve_sequence(next, 50);
  const auto b = loaded.solve_sequence(next, 50);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a[i].q, b[i].q) << i;
    EXPECT_EQ(a[i].fk_evaluations, b[i].fk_evaluations) << i;
    EXPECT_EQ(a[i].joint_travel, b[i].joint_travel) << i;
  }
  std::remove(path.c_str());
}

TEST(SolverFile, FromJsonNamesTheFieldOfAWrongValue) {
  const Robot arm = Robot::planar(3, 1.0);
  const std::string text = Solver(arm, SolverConfig::for_robot(arm)).to_json();
  const auto error = [&](const std::string& from, const std::string& to) {
    std::string bad = text;
    const std::size_t at = bad.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    bad.replace(at, from.size(), to);
    return error_message<std::invalid_argument>([&] { Solver::from_json(bad, "arm.json"); });
  };
  EXPECT_EQ(error("\"version\":2", "\"version\":\"2\""), "arm.json: version must be a number, got a string");
  EXPECT_EQ(error("\"name\":\"planar-3\"", "\"name\":3"), "arm.json: robot.name must be a string, got a number");
  EXPECT_EQ(error("\"locked\":[]", "\"locked\":[1]"), "arm.json: robot.locked must be a list of joint names");
  EXPECT_EQ(error("\"rest\":[0.0,0.0,0.0]", "\"rest\":[0.0,0.0]"), "arm.json: robot.rest must have 3 numbers, got 2");
  EXPECT_EQ(error("\"lower\":[", "\"lower\":{\"x\":1},\"was\":["), "arm.json: robot.lower must be a list, got an object");
  EXPECT_EQ(error("\"model_kind\":", "\"kind\":"), "arm.json: missing \"model_kind\"");
}

TEST(SolverFile, LoadNamesTheFileAndWhatIsWrong) {
  const std::string path = ::testing::TempDir() + "/marl_ik_not_a_solver.json";
  {
    std::ofstream out(path);
    out << "{\"format\": \"something else\"}";
  }
  EXPECT_TRUE(contains(error_message<std::invalid_argument>([&] { Solver::load(path); }),
                       path + ": not a solver saved by marl_ik_cpp"));
  EXPECT_THROW(Solver::load(path + ".missing"), marl_ik::FileNotFoundError);
  std::remove(path.c_str());
}
