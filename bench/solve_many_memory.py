#!/usr/bin/env python3
"""Memory that Solver.solve_many keeps after the call, and its wall time (issue 9).

Each run is a fresh child process (``--worker``) that builds the robot and solver,
solves N random reachable targets with ``solve_many(threads=T)``, and reports from
/proc/self/status: VmRSS before the call, VmRSS after it (what the process keeps,
the learners in the solver's pool included), and VmHWM (its peak), with the call's
wall and CPU time (user + system: on a shared machine more threads take a larger
share of the cores from other processes, so the CPU time is the cost to compare).
The table gives the median of the runs for each thread count, and the ratio of RSS
kept after the call to the RSS before it.

Usage (see bench/README.md and docs/reliability.md for the numbers):
    python bench/solve_many_memory.py [--robot baxter] [--targets 500] [--threads 500 0]
           [--episodes 0 (the preset's)] [--runs 3]
Run it with the Python of another build (a venv of main, say) to compare builds.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time


def status_kb(field: str) -> int:
    """A field of /proc/self/status in kB (VmRSS, VmHWM)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"{field} not in /proc/self/status")


def worker(robot_name: str, n_targets: int, threads: int, episodes: int) -> dict[str, float]:
    import marl_ik_cpp as mik

    robot = mik.Robot.baxter_left_arm() if robot_name == "baxter" else mik.Robot.planar()
    preset = mik.SolverConfig.paper_baxter() if robot_name == "baxter" else mik.SolverConfig.paper_planar()
    solver = mik.Solver(robot, preset.replace(episodes=episodes) if episodes > 0 else preset)
    targets = mik.targets.random_reachable(robot, n_targets, seed=0)
    before = status_kb("VmRSS")
    start, cpu_start = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF)
    results = solver.solve_many(targets, seed=0, threads=threads)
    seconds, cpu_end = time.perf_counter() - start, resource.getrusage(resource.RUSAGE_SELF)
    cpu = (cpu_end.ru_utime - cpu_start.ru_utime) + (cpu_end.ru_stime - cpu_start.ru_stime)
    assert len(results) == n_targets
    return {"rss_before_mb": before / 1024, "rss_after_mb": status_kb("VmRSS") / 1024,
            "peak_mb": status_kb("VmHWM") / 1024, "seconds": seconds, "cpu_seconds": cpu,
            "learner_mb": solver.learner_bytes / 2**20,
            "idle_learners": getattr(solver, "idle_learners", float("nan")),
            "workers": solver.workers(threads, n_targets) if hasattr(solver, "workers") else float("nan")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--robot", choices=["baxter", "planar"], default="baxter")
    parser.add_argument("--targets", type=int, default=500)
    parser.add_argument("--threads", type=int, nargs="+", default=[500, 0])
    parser.add_argument("--episodes", type=int, default=0, help="0: the paper preset's")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(worker(args.robot, args.targets, args.threads[0], args.episodes)))
        return
    import marl_ik_cpp as mik

    print(f"marl_ik_cpp {mik.__version__} at {mik.__file__}; {args.robot}, {args.targets} targets, "
          f"episodes={args.episodes or 'preset'}, median of {args.runs} runs")
    print("| threads | workers | idle learners after | learner [MB] | RSS before [MB] | RSS after [MB] "
          "| after / before | peak RSS [MB] | wall time [s] | CPU time [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for threads in args.threads:
        runs = []
        for _ in range(args.runs):
            out = subprocess.run([sys.executable, __file__, "--worker", "--robot", args.robot, "--targets",
                                  str(args.targets), "--threads", str(threads), "--episodes", str(args.episodes)],
                                 capture_output=True, text=True, check=True)
            runs.append(json.loads(out.stdout))
        med = {key: statistics.median(r[key] for r in runs) for key in runs[0]}
        print(f"| {threads} | {med['workers']:g} | {med['idle_learners']:g} | {med['learner_mb']:.1f} "
              f"| {med['rss_before_mb']:.0f} | {med['rss_after_mb']:.0f} "
              f"| {med['rss_after_mb'] / med['rss_before_mb']:.2f} | {med['peak_mb']:.0f} | {med['seconds']:.2f} "
              f"| {med['cpu_seconds']:.2f} |")


if __name__ == "__main__":
    main()
