/// \file micro.cpp
/// Google Benchmark micro-benchmarks of the marl_ik core: forward kinematics,
/// tile coding, the learning step, whole solves, learner memory and threads.
///
/// Timings on a shared machine are noisy; run with
///   --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
/// and read the medians. The ratio benchmarks (StepOverFk, SolveManySpeedup)
/// time both sides back to back inside one iteration, so the ratio they report
/// is measured under the same load.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "marl_ik/config.hpp"
#include "marl_ik/models/continuum.hpp"
#include "marl_ik/robot.hpp"
#include "marl_ik/solver.hpp"
#include "marl_ik/tile_coder.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Robot 0: the planar 6-DOF arm; 1: the Baxter left arm; 2: the 3 x 40 mm continuum
/// arm; 3: the STIFF-FLOP-like continuum arm (9 chamber lengths).
const marl_ik::Robot& robot(int which) {
  static const marl_ik::Robot arms[] = {
      marl_ik::Robot::planar(), marl_ik::Robot::baxter_left_arm(),
      marl_ik::Robot::continuum(marl_ik::ContinuumParams::preset("3x40")),
      marl_ik::Robot::continuum(marl_ik::ContinuumParams::preset("stiff_flop"))};
  return arms[which];
}

/// The paper presets for robots 0 and 1; SolverConfig::for_robot for the continuum arms.
marl_ik::SolverConfig preset(int which) {
  if (which >= 2) return marl_ik::SolverConfig::for_robot(robot(which));
  return which == 0 ? marl_ik::SolverConfig::paper_planar() : marl_ik::SolverConfig::paper_baxter();
}

const char* robot_name(int which) {
  static const char* const names[] = {"planar", "baxter", "continuum_3x40", "stiff_flop"};
  return names[which];
}

/// `n` reachable targets [m]: tips of random in-limit joint vectors (fixed seed;
/// locked joints at rest), the same construction as marl_ik_cpp.targets.random_reachable.
Eigen::MatrixXd reachable_targets(const marl_ik::Robot& r, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd targets(n, 3);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q = r.rest();
    for (int j = 0; j < r.n_joints(); ++j) {
      if (!r.locked()[j]) q[j] = r.lower()[j] + unit(rng) * (r.upper()[j] - r.lower()[j]);
    }
    targets.row(i) = r.fk(q).transpose();
  }
  return targets;
}

/// The fixed target of the single-target benchmarks.
Eigen::Vector3d fixed_target(int which) { return reachable_targets(robot(which), 1, 7).row(0).transpose(); }

/// Runs `count` FK evaluations on a q near the rest pose that changes at every call
/// (one joint nudged by up to 15 mrad), so KDL cannot reuse the last pose.
/// Returns the last tip so the work is not optimised away.
Eigen::Vector3d fk_loop(marl_ik::ForwardKinematics& fk, const marl_ik::Robot& r, long long count) {
  const Eigen::VectorXd& rest = r.rest();
  Eigen::VectorXd q = rest;
  const int n = r.n_joints();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (long long k = 0; k < count; ++k) {
    const int j = static_cast<int>(k % n);
    q[j] = rest[j] + 1e-3 * static_cast<double>(k & 15);
    p = fk.position(q);
    benchmark::DoNotOptimize(p.data());
  }
  return p;
}

// --- forward kinematics -------------------------------------------------------

/// One evaluation per iteration, the joint values changing: the tip position (kFrame
/// false) or the whole tip frame (ForwardKinematics::pose).
template <bool kFrame>
void forward_kinematics_loop(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const marl_ik::Robot& r = robot(which);
  marl_ik::ForwardKinematics fk(r);
  const Eigen::VectorXd& rest = r.rest();
  Eigen::VectorXd q = rest;
  const int n = r.n_joints();
  long long k = 0;
  for (auto _ : state) {
    const int j = static_cast<int>(k % n);
    q[j] = rest[j] + 1e-3 * static_cast<double>(k & 15);
    if constexpr (kFrame) {
      Eigen::Isometry3d f = fk.pose(q);
      benchmark::DoNotOptimize(f.data());
    } else {
      Eigen::Vector3d p = fk.position(q);
      benchmark::DoNotOptimize(p.data());
    }
    ++k;
  }
  state.SetLabel(robot_name(which));
  state.SetItemsProcessed(state.iterations());
}

void BM_ForwardKinematics(benchmark::State& state) { forward_kinematics_loop<false>(state); }
void BM_ForwardKinematicsPose(benchmark::State& state) { forward_kinematics_loop<true>(state); }
BENCHMARK(BM_ForwardKinematics)->ArgName("robot")->Arg(0)->Arg(1)->Arg(2)->Arg(3);
BENCHMARK(BM_ForwardKinematicsPose)->ArgName("robot")->Arg(0)->Arg(1)->Arg(2)->Arg(3);

// --- tile coding --------------------------------------------------------------

void BM_TileCoder(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const marl_ik::Solver solver(robot(which), preset(which));
  const marl_ik::TileCoder& coder = solver.tile_coder();
  const Eigen::MatrixXd points = reachable_targets(robot(which), 256, 11);
  std::vector<int32_t> features(static_cast<std::size_t>(coder.tilings()));
  long long k = 0;
  for (auto _ : state) {
    const Eigen::Vector3d p = points.row(k & 255).transpose();
    coder.active_features(p, features.data());
    benchmark::DoNotOptimize(features.data());
    benchmark::ClobberMemory();
    ++k;
  }
  state.SetLabel(robot_name(which));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TileCoder)->ArgName("robot")->Arg(0)->Arg(1);

// --- one learning step ----------------------------------------------------------

/// A whole solve with a fixed budget (no early stop), reported per action: one
/// action is one learning step of every agent (choose, FK, reward, update, traces).
/// The per-solve set-up (zeroed weights) is included, amortised over the actions.
void BM_LearningStep(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  marl_ik::SolverConfig config = preset(which);
  config.stop_on_convergence = false;
  config.episodes = static_cast<int>(state.range(1));
  const marl_ik::Solver solver(robot(which), config);
  const Eigen::Vector3d target = fixed_target(which);
  long long actions = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto start = Clock::now();
    marl_ik::SolveResult result = solver.solve(target, 1);
    seconds += seconds_since(start);
    actions += result.actions;
    benchmark::DoNotOptimize(result.error);
  }
  state.SetLabel(robot_name(which));
  state.SetItemsProcessed(actions);
  state.counters["ns_per_action"] = 1e9 * seconds / static_cast<double>(actions);
}
BENCHMARK(BM_LearningStep)->ArgNames({"robot", "episodes"})
    ->Args({0, 20})->Args({1, 20})->Args({0, 300})->Args({1, 300})->Unit(benchmark::kMillisecond);

/// The issue-4 ratio: cost of one learning step / cost of one FK evaluation of the
/// same robot, both timed inside the same iteration, back to back.
void BM_StepOverFk(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const marl_ik::Robot& r = robot(which);
  marl_ik::SolverConfig config = preset(which);
  config.stop_on_convergence = false;
  config.episodes = static_cast<int>(state.range(1));
  const marl_ik::Solver solver(r, config);
  const Eigen::Vector3d target = fixed_target(which);
  marl_ik::ForwardKinematics fk(r);
  const long long fk_count = 20000;
  double fk_seconds = 0.0, step_seconds = 0.0;
  long long fk_done = 0, actions = 0;
  for (auto _ : state) {
    auto start = Clock::now();
    Eigen::Vector3d p = fk_loop(fk, r, fk_count);
    fk_seconds += seconds_since(start);
    fk_done += fk_count;
    benchmark::DoNotOptimize(p.data());

    start = Clock::now();
    marl_ik::SolveResult result = solver.solve(target, 1);
    step_seconds += seconds_since(start);
    actions += result.actions;
    benchmark::DoNotOptimize(result.error);
  }
  const double fk_ns = 1e9 * fk_seconds / static_cast<double>(fk_done);
  const double step_ns = 1e9 * step_seconds / static_cast<double>(actions);
  state.SetLabel(robot_name(which));
  state.counters["fk_ns"] = fk_ns;
  state.counters["step_ns"] = step_ns;
  state.counters["step_over_fk"] = step_ns / fk_ns;
  state.counters["steps_per_s"] = 1e9 / step_ns;
}
BENCHMARK(BM_StepOverFk)->ArgNames({"robot", "episodes"})
    ->Args({0, 20})->Args({1, 20})->Args({0, 300})->Args({1, 300})->Unit(benchmark::kMillisecond);

// --- whole solves ---------------------------------------------------------------

/// One whole solve with the paper preset and the default early stop, on a fixed
/// reachable target and a fixed seed (the same work every iteration).
void BM_Solve(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const marl_ik::Solver solver(robot(which), preset(which));
  const Eigen::Vector3d target = fixed_target(which);
  marl_ik::SolveResult result;
  for (auto _ : state) {
    result = solver.solve(target, 1);
    benchmark::DoNotOptimize(result.error);
  }
  state.SetLabel(robot_name(which));
  state.counters["actions"] = static_cast<double>(result.actions);
  state.counters["episodes"] = result.episodes;
  state.counters["reached"] = result.reached ? 1.0 : 0.0;
  state.counters["error_mm"] = 1e3 * result.error;
}
BENCHMARK(BM_Solve)->ArgName("robot")->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

/// Learner state of one solve (weights and trace slots of every agent), in bytes.
void BM_LearnerBytes(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const marl_ik::Solver solver(robot(which), preset(which));
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = solver.learner_bytes();
    benchmark::DoNotOptimize(bytes);
  }
  state.SetLabel(robot_name(which));
  state.counters["learner_bytes"] = static_cast<double>(bytes);
  state.counters["learner_MB"] = static_cast<double>(bytes) / (1024.0 * 1024.0);
}
BENCHMARK(BM_LearnerBytes)->ArgName("robot")->Arg(0)->Arg(1)->Iterations(1);

// --- threads --------------------------------------------------------------------

/// Targets of the thread benchmarks: enough that the longest solve (the Baxter's
/// run up to 300 episodes, several times the median) does not decide the wall time.
constexpr int kThreadTargets = 64;

/// solve_many on kThreadTargets fixed targets with `threads` threads (wall time).
void BM_SolveMany(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const marl_ik::Solver solver(robot(which), preset(which));
  const Eigen::MatrixXd targets = reachable_targets(robot(which), kThreadTargets, 3);
  for (auto _ : state) {
    auto results = solver.solve_many(targets, 1, threads);
    benchmark::DoNotOptimize(results.data());
  }
  state.SetLabel(robot_name(which));
  state.SetItemsProcessed(state.iterations() * targets.rows());
}
BENCHMARK(BM_SolveMany)->ArgNames({"robot", "threads"})
    ->Args({0, 1})->Args({0, 2})->Args({1, 1})->Args({1, 2})
    ->UseRealTime()->Unit(benchmark::kMillisecond);

/// The issue-4 ratio: wall time of solve_many on 1 thread / on 2 threads, the two
/// runs back to back inside one iteration.
void BM_SolveManySpeedup(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const marl_ik::Solver solver(robot(which), preset(which));
  const Eigen::MatrixXd targets = reachable_targets(robot(which), kThreadTargets, 3);
  double one = 0.0, two = 0.0;
  for (auto _ : state) {
    auto start = Clock::now();
    auto a = solver.solve_many(targets, 1, 1);
    one += seconds_since(start);
    benchmark::DoNotOptimize(a.data());
    start = Clock::now();
    auto b = solver.solve_many(targets, 1, 2);
    two += seconds_since(start);
    benchmark::DoNotOptimize(b.data());
  }
  const double n = static_cast<double>(state.iterations());
  state.SetLabel(robot_name(which));
  state.counters["ms_1_thread"] = 1e3 * one / n;
  state.counters["ms_2_threads"] = 1e3 * two / n;
  state.counters["speedup_2_over_1"] = one / two;
}
BENCHMARK(BM_SolveManySpeedup)->ArgName("robot")->Arg(0)->Arg(1)
    ->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
