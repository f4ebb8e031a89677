"""Steps per second of the environments of marl_ik_cpp.envs, side by side in one run.

For the planar arm and the Baxter: the binding alone (ReachTask.step from Python),
Gymnasium's ReachEnv, PettingZoo's MultiJointReachEnv, and N environments per call:
ReachVectorEnv (one C++ call per step, 1 and 2 threads) next to Gymnasium's
SyncVectorEnv over N ReachEnvs (a Python loop), ReachBatch.step on 1024 tasks (the
C++ step with the call's cost spread thin), and the solver's own actions per second
(Solver.solve: the step plus learning) for scale. Random actions drawn
beforehand, so that only the step is timed; episodes run to their end and are reset
(config.steps = 100 steps, resets included). Every case runs once per repetition,
in turn, so that all see the same load; the table gives the median over repetitions
of steps per second (environment steps: N per call for the batched ones).

    python bench/envs.py                      # 7 repetitions, N = 64, table on stdout
    python bench/envs.py --reps 3 --n 256 --out /tmp/envs.md

Needs the envs extra (pip install 'marl_ik_cpp[envs]').
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from typing import Callable

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.envs import MultiJointReachEnv, ReachEnv, ReachVectorEnv

ARMS = {"planar": mik.Robot.planar, "baxter": mik.Robot.baxter_left_arm}


def single_env(env, actions: np.ndarray, as_dict: bool = False) -> Callable[[], int]:
    """A run of len(actions) steps of one env (resetting at the end of each episode)."""
    agents = getattr(env, "possible_agents", None)
    if as_dict:
        actions = [dict(zip(agents, a)) for a in actions]

    def run() -> int:
        env.reset(seed=0)
        for a in actions:
            out = env.step(a)
            if as_dict:
                if not env.agents:
                    env.reset()
            elif out[2] or out[3]:
                env.reset()
        return len(actions)

    return run


def raw_task(robot: mik.Robot, actions: np.ndarray) -> Callable[[], int]:
    task = mik.ReachTask(robot)
    target = mik.targets.random_reachable(robot, 1, seed=0)[0]

    def run() -> int:
        task.reset(target)
        for a in actions:
            out = task.step(a)
            if out[2] or out[3]:
                task.reset(target)
        return len(actions)

    return run


def vector_env(env, actions: np.ndarray) -> Callable[[], int]:
    """len(actions) calls of env.step on a batch of N (autoreset inside)."""

    def run() -> int:
        env.reset(seed=0)
        for a in actions:
            env.step(a)
        return len(actions) * env.num_envs

    return run


def raw_batch(robot: mik.Robot, actions: np.ndarray, threads: int) -> Callable[[], int]:
    """ReachBatch.step alone: no autoreset (a goal radius no random walk meets, no step limit)."""
    n = actions.shape[1]
    config = mik.SolverConfig.for_robot(robot).replace(target_radius=1e-12, steps=10**9)
    targets = mik.targets.random_reachable(robot, n, seed=0)

    def run() -> int:
        batch = mik.ReachBatch(robot, n, config)
        for i, t in enumerate(targets):
            batch.reset(i, t)
        for a in actions:
            batch.step(a, threads=threads)
        return actions.shape[0] * n

    return run


def solver_actions(robot: mik.Robot, n_targets: int) -> Callable[[], int]:
    solver = mik.Solver(robot, mik.SolverConfig.for_robot(robot))
    targets = mik.targets.random_reachable(robot, n_targets, seed=0)

    def run() -> int:
        return sum(solver.solve(t, seed=i).actions for i, t in enumerate(targets))

    return run


def cases(arm: str, n: int, steps: int, calls: int) -> dict[str, Callable[[], int]]:
    import gymnasium

    robot = ARMS[arm]()
    n_actions = len(mik.SolverConfig.for_robot(robot).actions)
    rng = np.random.default_rng(0)
    single = rng.integers(0, n_actions, size=(steps, robot.n_active))
    batched = rng.integers(0, n_actions, size=(calls, n, robot.n_active))
    big = rng.integers(0, n_actions, size=(max(1, calls // 16), 1024, robot.n_active))
    return {
        "ReachTask.step (the binding alone)": raw_task(robot, single),
        "ReachEnv (Gymnasium)": single_env(ReachEnv(robot), single),
        "MultiJointReachEnv (PettingZoo)": single_env(MultiJointReachEnv(robot), single, as_dict=True),
        f"ReachVectorEnv, N = {n}, 1 thread": vector_env(ReachVectorEnv(robot, n, threads=1), batched),
        f"ReachVectorEnv, N = {n}, 2 threads": vector_env(ReachVectorEnv(robot, n, threads=2), batched),
        f"SyncVectorEnv of {n} ReachEnvs": vector_env(
            gymnasium.vector.SyncVectorEnv([lambda: ReachEnv(robot) for _ in range(n)]), batched[: max(1, calls // 8)]),
        "ReachBatch.step, N = 1024, 1 thread": raw_batch(robot, big, 1),
        "ReachBatch.step, N = 1024, 2 threads": raw_batch(robot, big, 2),
        "Solver.solve (step + learning)": solver_actions(robot, 10),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=7, help="repetitions (median taken)")
    parser.add_argument("--n", type=int, default=64, help="environments per batched call")
    parser.add_argument("--steps", type=int, default=20000, help="steps per single-env run")
    parser.add_argument("--calls", type=int, default=400, help="batched calls per run")
    parser.add_argument("--out", help="also write the table to this file")
    args = parser.parse_args()

    table = {arm: cases(arm, args.n, args.steps, args.calls) for arm in ARMS}
    rates: dict[tuple[str, str], list[float]] = {}
    for name_cases in table.values():  # warm-up
        for run in name_cases.values():
            run()
    for _ in range(args.reps):
        for arm, name_cases in table.items():
            for name, run in name_cases.items():
                began = time.perf_counter()
                steps = run()
                rates.setdefault((arm, name), []).append(steps / (time.perf_counter() - began))

    names = list(next(iter(table.values())))
    ref = {arm: statistics.median(rates[(arm, "ReachEnv (Gymnasium)")]) for arm in ARMS}
    lines = [
        f"Steps per second, median of {args.reps} repetitions (`python bench/envs.py --reps {args.reps} "
        f"--n {args.n}`); {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f} at the start, "
        f"{platform.python_implementation()} {platform.python_version()}.",
        "",
        "| case | planar steps/s | vs ReachEnv | Baxter steps/s | vs ReachEnv |",
        "|---|---|---|---|---|",
    ]
    for name in names:
        row = [name]
        for arm in ARMS:
            med = statistics.median(rates[(arm, name)])
            row += [f"{med:,.0f}", f"{med / ref[arm]:.2f} x"]
        lines.append("| " + " | ".join(row) + " |")
    text = "\n".join(lines)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
