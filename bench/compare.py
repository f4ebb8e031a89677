#!/usr/bin/env python3
"""Compare marl_ik_cpp with peer IK solvers on the same targets; write docs/benchmarks.md.

Solvers, on 100 planar + 100 Baxter random reachable targets (fixed seed):

- ``ours``: marl_ik_cpp with ``SolverConfig.paper_planar()`` / ``paper_baxter()``,
  one target at a time on one thread, seed = target index.
- ``nelder_mead``: ``marl_ik_cpp.peers.nelder_mead_solve`` (scipy's Nelder-Mead) on the
  tip distance, from the rest pose, within the joint limits, FK evaluations counted, run
  to scipy's convergence (xatol = fatol = 1e-6, maxiter = 200 * n_active, scipy's default).
- ``kdl_lma`` / ``kdl_nr_jl``: the C++ program ``marl_ik_kdl_ik`` (bench/kdl_ik.cpp).
- ``trac_ik``: PyPI ``pytracik`` (6-D, epsilon 1e-5, timeout 5 ms, Speed), goal =
  target position + rest-pose orientation, seeded at the rest pose.

Every solver runs in its own child process (``--worker``); peak memory is the rise of
that process's peak RSS from just before the first solve to the end, above the set-up
of imports and robot: VmHWM is reset through /proc/self/clear_refs, then
peak = VmHWM - VmRSS(before), both from /proc/self/status. For the
KDL program it is its peak RSS minus the peak RSS of the same program given no targets.

With ``--precision`` it also runs bench/precision.py, the precision table (8, 1 and
0.1 mm against CMA-ES and Nelder-Mead), whose section of docs/benchmarks.md is kept
when the rest is rewritten.

Usage (see bench/README.md):
    python bench/compare.py --build build/bench [--n 100] [--seed 2024] [--no-micro] [--precision]
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import platform
import resource
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
BAXTER_URDF = ROOT / "cpp" / "data" / "baxter_left_arm.urdf"
ROBOTS = ("planar", "baxter")
SOLVERS = ("ours", "ours_attempts3", "nelder_mead", "kdl_lma", "kdl_nr_jl", "trac_ik")
MICRO_ARGS = ["--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"]


def make_robot(name: str):
    import marl_ik_cpp as mik

    return mik.Robot.planar() if name == "planar" else mik.Robot.baxter_left_arm()


def make_targets(name: str, n: int, seed: int) -> np.ndarray:
    from marl_ik_cpp.targets import random_reachable

    return random_reachable(make_robot(name), n, seed=seed)


def maxrss_bytes(who=resource.RUSAGE_SELF) -> int:
    return resource.getrusage(who).ru_maxrss * 1024  # Linux reports KiB


def proc_status_bytes(field: str) -> int:
    """VmRSS / VmHWM of this process [bytes], from /proc/self/status."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024
    raise KeyError(field)


def reset_peak_rss() -> bool:
    """Resets VmHWM (the peak RSS) to the current RSS (Linux >= 4.0); False if not allowed."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return True
    except OSError:
        return False


# --------------------------------------------------------------------------- workers
# Each returns a list of rows: dict(index, error [m], seconds, fk), fk None when unknown.


def run_ours(robot_name: str, targets: np.ndarray, attempts: int = 1) -> list[dict]:
    import marl_ik_cpp as mik

    robot = make_robot(robot_name)
    cfg = mik.SolverConfig.paper_planar() if robot_name == "planar" else mik.SolverConfig.paper_baxter()
    solver = mik.Solver(robot, cfg.replace(attempts=attempts))
    rows = []
    for i, t in enumerate(targets):
        start = time.perf_counter()
        r = solver.solve(t, seed=i)
        seconds = time.perf_counter() - start
        rows.append(dict(index=i, error=float(r.error), seconds=seconds, fk=int(r.fk_evaluations)))
    return rows


def run_nelder_mead(robot_name: str, targets: np.ndarray) -> list[dict]:
    """marl_ik_cpp.peers.nelder_mead_solve with the benchmark's rule: to scipy's convergence
    (xatol = fatol = 1e-6, maxiter = 200 x active joints), not stopping within a radius."""
    from marl_ik_cpp.peers import nelder_mead_solve

    robot = make_robot(robot_name)
    rows = []
    for i, t in enumerate(targets):
        start = time.perf_counter()
        r = nelder_mead_solve(robot, t, 0.0, stop_within_radius=False, tolerance=1e-6, max_evaluations=None,
                              max_iterations=200 * robot.n_active)
        seconds = time.perf_counter() - start
        rows.append(dict(index=i, error=float(r.error), seconds=seconds, fk=r.fk_evaluations))
    return rows


PLANAR_URDF_JOINT = """  <joint name="joint{k}" type="revolute">
    <parent link="{parent}"/><child link="link{k}"/>
    <origin xyz="{x} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/>
  </joint>
  <link name="link{k}"/>
"""


def planar_urdf(n: int = 6, length: float = 1.0) -> str:
    """URDF of Robot.planar(n, length): joint k sits one link length after joint k-1."""
    link = length / n
    parts = ['<?xml version="1.0"?>\n<robot name="planar">\n  <link name="base"/>\n']
    for k in range(1, n + 1):
        parts.append(PLANAR_URDF_JOINT.format(k=k, parent="base" if k == 1 else f"link{k - 1}",
                                              x=0.0 if k == 1 else link, lo=-np.pi, hi=np.pi))
    parts.append(f'  <joint name="tip_joint" type="fixed">\n    <parent link="link{n}"/><child link="tip"/>\n'
                 f'    <origin xyz="{link} 0 0" rpy="0 0 0"/>\n  </joint>\n  <link name="tip"/>\n</robot>\n')
    return "".join(parts)


def run_trac_ik(robot_name: str, targets: np.ndarray) -> list[dict]:
    from trac_ik import TracIK

    robot = make_robot(robot_name)
    with tempfile.TemporaryDirectory() as tmp:
        if robot_name == "planar":
            path = Path(tmp) / "planar.urdf"
            path.write_text(planar_urdf())
        else:
            path = BAXTER_URDF
        ik = TracIK(robot.base_link, robot.tip_link, str(path), timeout=0.005, epsilon=1e-5, solver_type="Speed")
    rest = np.asarray(robot.rest, dtype=float)
    pos, rot = ik.fk(rest)
    assert np.allclose(pos, robot.fk(rest), atol=1e-9), "TRAC-IK's chain differs from marl_ik's"
    q_probe = np.asarray(robot.lower) * 0.3 + np.asarray(robot.upper) * 0.7
    assert np.allclose(ik.fk(q_probe)[0], robot.fk(q_probe), atol=1e-9), "TRAC-IK's chain differs from marl_ik's"
    rows = []
    for i, t in enumerate(targets):
        start = time.perf_counter()
        q = ik.ik(np.asarray(t, dtype=float), rot, rest)
        seconds = time.perf_counter() - start
        q = rest if q is None else np.asarray(q, dtype=float)  # failure: the arm stays at rest
        rows.append(dict(index=i, error=float(np.linalg.norm(robot.fk(q) - t)), seconds=seconds, fk=None))
    return rows


def run_kdl(build: Path, robot_name: str, targets_csv: Path) -> tuple[dict[str, list[dict]], int]:
    """Runs marl_ik_kdl_ik; returns rows per solver and its peak-RSS rise [bytes]."""
    exe = build / "bench" / "marl_ik_kdl_ik"

    def peak_rss(args, stdin_text=None):
        # A fresh intermediate process, so RUSAGE_CHILDREN holds this one program only.
        code = ("import resource,subprocess,sys;"
                "p=subprocess.run(sys.argv[1:],input=sys.stdin.read(),capture_output=True,text=True,check=True);"
                "sys.stdout.write(p.stdout);"
                "sys.stderr.write(str(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss*1024))")
        p = subprocess.run([sys.executable, "-c", code, *args], input=stdin_text or "",
                           capture_output=True, text=True, check=True)
        return p.stdout, int(p.stderr.strip().splitlines()[-1])

    _, base = peak_rss([str(exe), "--robot", robot_name], stdin_text="")
    out, peak = peak_rss([str(exe), "--robot", robot_name, "--targets", str(targets_csv)])
    rows: dict[str, list[dict]] = {"kdl_lma": [], "kdl_nr_jl": []}
    for rec in csv.DictReader(io.StringIO(out)):
        rows[rec["solver"]].append(dict(index=int(rec["index"]), error=float(rec["error"]),
                                        seconds=float(rec["seconds"]), fk=int(rec["iterations_or_fk"])))
    return rows, max(peak - base, 0)


def worker(solver: str, robot_name: str, targets_csv: Path) -> None:
    targets = np.loadtxt(targets_csv, delimiter=",", ndmin=2)
    fn = dict(ours=run_ours, ours_attempts3=lambda r, t: run_ours(r, t, attempts=3),
              nelder_mead=run_nelder_mead, trac_ik=run_trac_ik)[solver]
    # Imports and set-up happen before the baseline: warm the modules with one target's set-up.
    if solver in ("ours", "ours_attempts3"):
        import marl_ik_cpp  # noqa: F401
    elif solver == "nelder_mead":
        import marl_ik_cpp.peers  # noqa: F401
        import scipy.optimize  # noqa: F401
    else:
        import trac_ik  # noqa: F401
    make_robot(robot_name)
    if reset_peak_rss():  # peak RSS during the solves minus the RSS before them
        before = proc_status_bytes("VmRSS")
        rows = fn(robot_name, targets)
        rise = proc_status_bytes("VmHWM") - before
    else:  # fallback: rise of ru_maxrss, blind to anything below the import-time peak
        before = maxrss_bytes()
        rows = fn(robot_name, targets)
        rise = maxrss_bytes() - before
    json.dump(dict(rows=rows, peak_rss_rise=rise), sys.stdout)


# --------------------------------------------------------------------------- reporting


def summarise(rows: list[dict], rss: int | None) -> dict:
    err = np.array([r["error"] for r in rows])
    sec = np.array([r["seconds"] for r in rows])
    fk = [r["fk"] for r in rows if r["fk"] is not None]
    return dict(n=len(rows), ok8=float(np.mean(err <= 0.008)), ok1=float(np.mean(err <= 0.001)),
                mean_err_mm=1e3 * float(np.mean(err)), median_ms=1e3 * float(np.median(sec)),
                p90_ms=1e3 * float(np.percentile(sec, 90)),
                fk_mean=float(np.mean(fk)) if fk else None, fk_median=float(np.median(fk)) if fk else None,
                rss_mb=None if rss is None else rss / 2**20)


def machine() -> dict:
    lscpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    model = next((l.split(":", 1)[1].strip() for l in lscpu.splitlines() if l.startswith("Model name")), "?")
    return dict(nproc=os.cpu_count(), cpu=model, load=" ".join(f"{x:.2f}" for x in os.getloadavg()),
                python=platform.python_version(), kernel=platform.release())


def run_micro(build: Path) -> tuple[list[dict], str, str]:
    exe = build / "bench" / "marl_ik_micro"
    load_before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    p = subprocess.run([str(exe), *MICRO_ARGS, "--benchmark_format=json"], capture_output=True, text=True, check=True)
    load_after = " ".join(f"{x:.2f}" for x in os.getloadavg())
    data = json.loads(p.stdout)
    return [b for b in data["benchmarks"] if b.get("aggregate_name") == "median"], load_before, load_after


def plot(results: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, robot_name in zip(axes, ROBOTS):
        for solver, rows in results[robot_name].items():
            sec = np.array([r["seconds"] for r in rows]) * 1e3
            ok = np.array([r["error"] <= 0.008 for r in rows])
            grid = np.logspace(-3, 4, 400)
            ax.step(grid, [np.mean(ok & (sec <= g)) for g in grid], where="post", label=solver)
        ax.set_xscale("log")
        ax.set_xlabel("time per target [ms]")
        ax.set_title(f"{robot_name}: fraction of {len(rows)} targets within 8 mm by time t")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("fraction solved (error <= 8 mm)")
    axes[1].legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def micro_table(micro: list[dict]) -> list[str]:
    lines = ["| benchmark | median time | counters (medians) |", "|---|---|---|"]
    skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "aggregate_name",
            "aggregate_unit", "iterations", "real_time", "cpu_time", "time_unit", "family_index",
            "per_family_instance_index", "label"}
    for b in micro:
        counters = ", ".join(f"{k}={b[k]:.4g}" for k in sorted(b) if k not in skip and isinstance(b[k], (int, float)))
        lines.append(f"| `{b['run_name']}` ({b.get('label', '')}) | {b['real_time']:.4g} {b['time_unit']} | {counters} |")
    return lines


def targets_section(micro: list[dict], summaries: dict) -> list[str]:
    by = {b["run_name"]: b for b in micro}

    def get(name, key):
        b = by.get(name)
        return None if b is None else b.get(key)

    lines = ["| issue-4 target | measured (median of 5 repetitions) | met? |", "|---|---|---|"]
    for ep in (20, 300):
        r = get(f"BM_StepOverFk/robot:1/episodes:{ep}", "step_over_fk")
        fk = get(f"BM_StepOverFk/robot:1/episodes:{ep}", "fk_ns")
        st = get(f"BM_StepOverFk/robot:1/episodes:{ep}", "step_ns")
        if r is not None:
            lines.append(f"| step/FK <= 2 on Baxter (episodes={ep}) | {r:.2f} (step {st:.0f} ns, FK {fk:.0f} ns, "
                         f"{1e3 / st:.2f} M steps/s) | {'met' if r <= 2 else '**not met**'} |")
    for robot_name, idx, limit in (("planar", 0, 5.0), ("baxter", 1, 20.0)):
        t = get(f"BM_Solve/robot:{idx}", "real_time")
        if t is not None:
            lines.append(f"| median solve <= {limit:g} ms, {robot_name}, micro (one fixed target) | {t:.2f} ms | "
                         f"{'met' if t <= limit else '**not met**'} |")
        s = summaries.get(robot_name, {}).get("ours")
        if s:
            lines.append(f"| median solve <= {limit:g} ms, {robot_name}, compare.py ({s['n']} targets) | "
                         f"{s['median_ms']:.2f} ms | {'met' if s['median_ms'] <= limit else '**not met**'} |")
    for robot_name, idx in (("planar", 0), ("baxter", 1)):
        sp = get(f"BM_SolveManySpeedup/robot:{idx}/real_time", "speedup_2_over_1")
        if sp is not None:
            lines.append(f"| solve_many 2 threads >= 1.8x 1 thread, {robot_name}, 64 targets | {sp:.2f}x | "
                         f"{'met' if sp >= 1.8 else '**not met**'} |")
    mb = get("BM_LearnerBytes/robot:1/iterations:1", "learner_MB")
    if mb is not None:
        lines.append(f"| learner state <= 16 MB on Baxter | {mb:.2f} MiB "
                     f"({get('BM_LearnerBytes/robot:1/iterations:1', 'learner_bytes'):.0f} bytes) | "
                     f"{'met' if mb <= 16 else '**not met**'} |")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", type=Path, default=Path("build/bench"), help="CMake build dir with bench/")
    ap.add_argument("--n", type=int, default=100, help="targets per robot")
    ap.add_argument("--seed", type=int, default=2024, help="target seed")
    ap.add_argument("--no-micro", action="store_true", help="skip the Google Benchmark run")
    ap.add_argument("--out", type=Path, default=DOCS / "benchmarks.md")
    ap.add_argument("--precision", action="store_true",
                    help="also write the precision table (bench/precision.py: ours, CMA-ES, Nelder-Mead and KDL LMA "
                         "at 8, 1 and 0.1 mm on 200 targets per arm; the peers extra)")
    ap.add_argument("--worker", nargs=3, metavar=("SOLVER", "ROBOT", "CSV"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.worker[0], args.worker[1], Path(args.worker[2]))
        return

    command = "python " + " ".join(shlex.quote(a) for a in sys.argv)
    info = machine()
    micro, micro_load = [], None
    if not args.no_micro:
        print("micro-benchmarks ...", file=sys.stderr)
        micro, lb, la = run_micro(args.build)
        micro_load = (lb, la)

    try:
        import trac_ik  # noqa: F401
        trac_note = "pytracik " + subprocess.run([sys.executable, "-m", "pip", "show", "pytracik"],
                                                 capture_output=True, text=True).stdout.split("Version:")[1].split()[0]
        solvers = SOLVERS
    except Exception as exc:  # recorded in the doc
        trac_note = f"not available: {exc!r}"
        solvers = tuple(s for s in SOLVERS if s != "trac_ik")

    results: dict = {r: {} for r in ROBOTS}
    summaries: dict = {r: {} for r in ROBOTS}
    compare_load_before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    with tempfile.TemporaryDirectory() as tmp:
        for robot_name in ROBOTS:
            targets = make_targets(robot_name, args.n, args.seed)
            path = Path(tmp) / f"{robot_name}.csv"
            np.savetxt(path, targets, delimiter=",", fmt="%.12g")
            rss = {}
            for solver in solvers:
                if solver in ("kdl_lma", "kdl_nr_jl"):
                    if "kdl_lma" not in results[robot_name]:
                        print(f"{robot_name}: kdl ...", file=sys.stderr)
                        rows, rise = run_kdl(args.build, robot_name, path)
                        for k, v in rows.items():
                            results[robot_name][k] = v
                            rss[k] = rise  # one process runs both KDL solvers
                    continue
                print(f"{robot_name}: {solver} ...", file=sys.stderr)
                p = subprocess.run([sys.executable, __file__, "--worker", solver, robot_name, str(path)],
                                   capture_output=True, text=True, check=True)
                data = json.loads(p.stdout)
                results[robot_name][solver] = data["rows"]
                rss[solver] = data["peak_rss_rise"]
            for solver, rows in results[robot_name].items():
                summaries[robot_name][solver] = summarise(rows, rss.get(solver))
    compare_load_after = " ".join(f"{x:.2f}" for x in os.getloadavg())

    args.out.parent.mkdir(parents=True, exist_ok=True)
    png = args.out.parent / "benchmarks_success_vs_time.png"
    plot(results, png)
    write_doc(args, command, info, micro, micro_load, summaries, trac_note,
              (compare_load_before, compare_load_after), png)
    print(f"wrote {args.out} and {png}", file=sys.stderr)
    if args.precision:
        subprocess.run([sys.executable, str(Path(__file__).with_name("precision.py")), "--build", str(args.build),
                        "--out", str(args.out)], check=True)


def write_doc(args, command, info, micro, micro_load, summaries, trac_note, compare_load, png) -> None:
    from marl_ik_cpp.display import fmt

    L = ["# Benchmarks", "",
         "Generated by `bench/compare.py`; do not edit by hand. How to run: `bench/README.md`.", "",
         "## Commands", "", "```sh",
         "cmake -S . -B build/bench -G Ninja -DMARL_IK_BUILD_BENCH=ON "
         "-DMARL_IK_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=Release",
         "ninja -C build/bench",
         f"{args.build}/bench/marl_ik_micro {' '.join(MICRO_ARGS)}   # run by compare.py, JSON",
         command, "```", "",
         "## Machine", "",
         f"- nproc: {info['nproc']}; CPU: {info['cpu']}; kernel {info['kernel']}; Python {info['python']}",
         "- shared machine (other sessions compile on it): 1/5/15-min load averages "
         + (f"{micro_load[0]} before and {micro_load[1]} after the micro-benchmarks, " if micro_load else "")
         + f"{compare_load[0]} before and {compare_load[1]} after the comparison.",
         *(["- **The load was above 1 during this run** (other processes on the 2 cores): absolute times are "
             "inflated and the 2-thread speed-up cannot reach 2x while another process holds a core. Re-run when "
             "`uptime` shows a load well below 1 before reading the thread ratio as a property of the code."]
           if max(float(x.split()[0]) for x in ([*micro_load] if micro_load else []) + [*compare_load]) > 1.0
           else []),
         "- Debian's libbenchmark prints \"Library was built as DEBUG\": that is the Google Benchmark "
         "library itself; marl_ik and the benchmarks are built Release (-O3).", ""]
    if micro:
        L += ["## Issue-4 targets", "",
              "Ratios are measured inside one benchmark iteration, both sides back to back, and reported as the "
              "median of 5 repetitions.", ""]
        L += targets_section(micro, summaries)
        L += ["", "## Micro-benchmarks (`bench/micro.cpp`, medians of 5 repetitions)", "",
              "- `BM_ForwardKinematics`: `ForwardKinematics::position`, one joint nudged per call (robot 0 = planar, "
              "1 = Baxter).",
              "- `BM_TileCoder`: `TileCoder::active_features` of the paper preset, over 256 reachable points.",
              "- `BM_LearningStep`: a whole solve with `stop_on_convergence=false` and a fixed episode budget, "
              "per action (`ns_per_action`); the per-solve set-up is amortised into it. Episodes still end when "
              "the tip reaches the goal, so a budget of 300 episodes is not 30000 actions.",
              "- `BM_StepOverFk`: 20000 FK calls and one such solve, timed back to back in each iteration; "
              "`step_over_fk` = (solve time / actions) / (FK time / FK calls). A step includes its own FK call, "
              "so the ratio cannot go below 1.",
              "- `BM_Solve`: paper preset, one fixed reachable target, seed 1, default early stop.",
              "- `BM_LearnerBytes`: `Solver::learner_bytes()` of the paper preset.",
              "- `BM_SolveMany` / `BM_SolveManySpeedup`: `solve_many` on 64 fixed targets with 1 and 2 threads "
              "(wall time); the speed-up benchmark times both in the same iteration.", ""]
        L += micro_table(micro)
        L += [""]
    L += ["## Comparison with peer solvers (`bench/compare.py`)", "",
          f"{args.n} planar + {args.n} Baxter targets from `marl_ik_cpp.targets.random_reachable(robot, {args.n}, "
          f"seed={args.seed})`; every solver gets the same targets, one at a time, on one thread.", "",
          "- **ours**: `Solver(robot, SolverConfig.paper_planar() / paper_baxter()).solve(target, seed=i)`, timed "
          "in Python around the call.",
          "- **ours_attempts3**: the same with `attempts=3` (beyond the paper): a fresh learner with a new seed, "
          "up to three in all, while the goal is missed.",
          "- **nelder_mead**: `marl_ik_cpp.peers.nelder_mead_solve` (`scipy.optimize.minimize(method=\"Nelder-Mead\")`) "
          "on |fk(q) - target| from the rest pose, joint-limit bounds, run to scipy's convergence "
          "(`stop_within_radius=False`): xatol = fatol = 1e-6, maxiter = 200 x active joints; FK calls counted "
          "around `Robot.fk` (Python).",
          "- **kdl_lma**: KDL `ChainIkSolverPos_LMA`, weights L = [1,1,1,0,0,0] (position only), eps 1e-5, "
          "500 iterations, from the rest pose, in C++ (`bench/kdl_ik.cpp`). It ignores joint limits. "
          "\"FK evals\" is its iteration count.",
          "- **kdl_nr_jl**: KDL `ChainIkSolverPos_NR_JL` + `ChainFkSolverPos_recursive` + `ChainIkSolverVel_pinv`, "
          "eps 1e-6, 100 iterations, joint limits, from the rest pose, in C++. NR_JL solves a 6-D pose, so its "
          "goal is the target position **with the rest pose's orientation**: a harder problem than position-only "
          "IK (on the planar arm it fixes the sum of the joint angles). \"FK evals\" are counted by a wrapper.",
          f"- **trac_ik**: TRAC-IK via PyPI `pytracik` ({trac_note}); 6-D goal = target position + rest-pose "
          "orientation (the bindings expose no tolerance bounds), epsilon 1e-5, timeout 5 ms, `Speed`, seeded "
          "at the rest pose. The planar arm gets a generated URDF that matches `Robot.planar()` (checked by FK). "
          "On the Baxter, TRAC-IK also moves `left_w2`, which marl_ik locks (it does not move the tip). A failed "
          "solve counts with the rest pose's error. FK evaluations are not exposed.",
          "- Success = position error of the returned q (by marl_ik's FK) <= 8 mm / <= 1 mm. Times are per target.",
          "- Peak memory: rise of the child process's peak RSS over its RSS after set-up (imports, robot): "
          "the peak (VmHWM) is reset by writing 5 to /proc/self/clear_refs before the first solve, and the "
          "rise is VmHWM at the end minus VmRSS before (/proc/self/status; not tracemalloc, which cannot see "
          "C++ allocations). Solver construction (ours: tile coder; TRAC-IK: URDF parse) falls inside it. "
          "For the KDL program, its peak RSS minus that of the "
          "same program run on no targets, from `resource.getrusage(RUSAGE_CHILDREN).ru_maxrss` (both KDL "
          "solvers share one process). Page-granular and coarse: "
          "small values mean \"below the noise\".", ""]
    for robot_name in ("planar", "baxter"):
        L += [f"### {robot_name}", "",
              "| solver | success <= 8 mm | success <= 1 mm | mean error [mm] | median time [ms] | p90 time [ms] "
              "| FK evals / target (mean, median) | peak RSS rise [MiB] |", "|---|---|---|---|---|---|---|---|"]
        for solver, s in summaries[robot_name].items():
            fk = "n/a" if s["fk_mean"] is None else f"{s['fk_mean']:.0f}, {s['fk_median']:.0f}"
            L.append(f"| {solver} | {100 * s['ok8']:.0f} % | {100 * s['ok1']:.0f} % | {s['mean_err_mm']:.3g} | "
                     f"{s['median_ms']:.3g} | {s['p90_ms']:.3g} | {fk} | {fmt(s['rss_mb'], '.2f', none='n/a')} |")
        L += [""]
    L += [f"![success within 8 mm against time per target]({png.name})", "",
          "The curves: fraction of the targets solved within 8 mm in at most t per target.", ""]
    # The precision section (bench/precision.py) is kept from the file it replaces.
    from precision import BEGIN, END

    old = args.out.read_text() if args.out.is_file() else ""
    if BEGIN in old and END in old:
        L += [old[old.index(BEGIN): old.index(END) + len(END)], ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(L))


if __name__ == "__main__":
    main()
