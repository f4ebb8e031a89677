#!/usr/bin/env python3
"""Precision table: ours against the model-free peers at 8 mm, 1 mm and 0.1 mm.

On the same random reachable targets (``random_reachable(arm, n, seed)``) of the planar
6-DOF arm, the Baxter left arm, the 3-section 40 mm continuum arm and the STIFF-FLOP-like
arm, with the same FK (``Robot.fk``), from the rest pose, one target at a time on one
core, each solver stopping at its first observation within the radius, budget 3000
samples per target:

- ``ours``: ``SolverConfig.for_robot(arm)`` with ``target_radius`` set, seed = target
  index. At 8 mm that is the paper's mode; ``ours (precise)`` is the precise pipeline
  at 8 mm too (``mode = "precise"``).
- ``broyden``: the model-less Broyden controller with random restarts
  (``marl_ik_cpp.peers.broyden_solve``), the strongest peer.
- ``least_squares``: scipy's ``least_squares`` (TRF, 2-point Jacobian) with restarts.
- ``cmaes``: PyPI ``cmaes`` (sigma 0.3, bounded by the limits; ``marl_ik_cpp.peers``).
- ``nelder_mead``: scipy's Nelder-Mead with bounds (``marl_ik_cpp.peers``).
- ``kdl_lma``: KDL's LMA solver on the model (position only), the model-based reference
  (bench/kdl_ik.cpp; needs ``--build`` with the bench programs; planar and Baxter only).

Per cell: share of targets reached, the median FK samples over the reached ones (the
solver's and robot's set-up evaluations charged to the targets they served), the 90th
percentile of samples over all targets, median time and median joint travel (sum of
|dq|_1 over every motion; returns to a best pose included). At 1 mm and 0.1 mm the
script checks the acceptance levels of issue 17 against the Broyden peer, and solves
targets near the continuum arm's straight tip as their own row. Writes the "Precision"
section of docs/benchmarks.md (between its markers) and docs/figures/precision.png.

    python bench/precision.py [--n 200] [--seed 7] [--build build/bench] [--skip-slow-peers]
"""

from __future__ import annotations

import argparse
import csv
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.display import fmt
from marl_ik_cpp.peers import broyden_solve, cmaes_solve, least_squares_solve, nelder_mead_solve

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
RADII = (0.008, 0.001, 0.0001)
BEGIN, END = "<!-- precision:begin -->", "<!-- precision:end -->"


BUDGET = 3000


def arms() -> dict:
    return {"planar": mik.Robot.planar(n_joints=6, length=1.0), "baxter": mik.Robot.baxter_left_arm(),
            "continuum_3x40": mik.Robot.continuum_preset("3x40"),
            "stiff_flop": mik.Robot.continuum_preset("stiff_flop")}


def near_straight(robot, n: int, seed: int, within: float = 0.005) -> np.ndarray:
    """n tips of the continuum arm within `within` [m] of its straight tip (slightly bent
    sections, uniform bending planes), the targets its rest pose is singular for."""
    rng = np.random.default_rng(seed)
    straight = robot.fk(robot.rest)
    out = []
    while len(out) < n:
        q = rng.uniform(robot.lower, robot.upper)
        q[0::2] *= rng.uniform(0.0, 0.15)  # small bend angles
        p = robot.fk(q)
        if np.linalg.norm(p - straight) <= within:
            out.append(p)
    return np.array(out)


def run_ours(robot, targets, radius, precise_at_8mm=False) -> list[dict]:
    cfg = mik.SolverConfig.for_robot(robot).replace(target_radius=radius)
    if precise_at_8mm:
        cfg.mode = "precise"
    solver = mik.Solver(robot, cfg)
    setup = (solver.setup_evaluations + robot.setup_evaluations) / len(targets)  # charged to every target
    rows = []
    for i, t in enumerate(targets):
        t0 = time.perf_counter()
        r = solver.solve(t, seed=i)
        rows.append(dict(reached=bool(r.reached), fk=int(r.fk_evaluations) + setup, seconds=time.perf_counter() - t0,
                         travel=float(r.joint_travel)))
    return rows


def run_peer(fn, robot, targets, radius) -> list[dict]:
    rows = []
    for i, t in enumerate(targets):
        r = fn(robot, t, radius, seed=i, max_evaluations=BUDGET)
        rows.append(dict(reached=r.reached, fk=r.fk_evaluations, seconds=r.seconds, travel=r.joint_travel))
    return rows


def run_kdl(build: Path, name: str, targets: np.ndarray) -> list[dict] | None:
    import subprocess

    exe = build / "bench" / "marl_ik_kdl_ik"
    if name not in ("planar", "baxter") or not exe.is_file():
        return None
    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        np.savetxt(f, targets, delimiter=",")
    out = subprocess.run([str(exe), "--robot", name, "--targets", f.name], capture_output=True, text=True,
                         check=True).stdout
    Path(f.name).unlink()
    return [dict(error=float(r["error"]), seconds=float(r["seconds"]), fk=None, travel=None)
            for r in csv.DictReader(out.splitlines()) if r["solver"] == "kdl_lma"]


def cell(rows: list[dict], ours: list[dict] | None = None) -> dict:
    """Reached share and medians over the reached rows; with `ours` (the same targets), also
    ours against this solver on the targets that both reached: median samples and travel."""
    ok = [r for r in rows if r["reached"]]
    med = lambda rs, k: float(np.median([r[k] for r in rs])) if rs and rs[0][k] is not None else None  # noqa: E731
    p90 = None if rows[0]["fk"] is None else float(np.percentile([r["fk"] for r in rows], 90))
    out = dict(share=len(ok) / len(rows), fk=med(ok, "fk"), p90=p90,
               ms=None if med(ok, "seconds") is None else 1e3 * med(ok, "seconds"), travel=med(ok, "travel"),
               both=None)
    if ours is not None and rows[0]["fk"] is not None:
        both = [i for i, r in enumerate(rows) if r["reached"] and ours[i]["reached"]]
        pick = lambda rs: [rs[i] for i in both]  # noqa: E731
        out["both"] = dict(n=len(both), ours_fk=med(pick(ours), "fk"), fk=med(pick(rows), "fk"),
                           ours_travel=med(pick(ours), "travel"), travel=med(pick(rows), "travel"))
    return out


SLOW = ("cmaes", "nelder_mead")
PEERS = {"broyden": broyden_solve, "least_squares": least_squares_solve, "cmaes": cmaes_solve,
         "nelder_mead": nelder_mead_solve}


def acceptance(results: dict, near: dict) -> list[tuple[str, bool]]:
    """Issue 17, item 3: at 1 mm and 0.1 mm ours reaches >= 99.5 % and needs no more median
    samples, 90th-percentile samples and median travel than the Broyden peer."""
    checks = []
    for (name, radius), res in results.items():
        if radius == 0.008:
            continue
        o, b = res["ours"], res["broyden"]
        tag = f"{name} {radius * 1000:g} mm"
        checks.append((f"{tag}: reached {100 * o['share']:.1f} % >= 99.5 %", o["share"] >= 0.995))
        checks.append((f"{tag}: median samples {o['fk']:.1f} <= broyden's {b['fk']:.1f}", o["fk"] <= b["fk"]))
        checks.append((f"{tag}: 90th percentile {o['p90']:.1f} <= broyden's {b['p90']:.1f}", o["p90"] <= b["p90"]))
        checks.append((f"{tag}: median travel {o['travel']:.3f} <= broyden's {b['travel']:.3f}",
                       o["travel"] <= b["travel"]))
    for radius, res in near.items():
        o = res["ours"]
        checks.append((f"continuum_3x40 {radius * 1000:g} mm, targets within 5 mm of the straight tip: reached "
                       f"{100 * o['share']:.1f} % >= 99.5 %", o["share"] >= 0.995))
    return checks


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200, help="targets per arm")
    ap.add_argument("--seed", type=int, default=7, help="target seed")
    ap.add_argument("--build", type=Path, default=ROOT / "build" / "bench", help="CMake build dir with bench/")
    ap.add_argument("--skip-slow-peers", action="store_true", help="leave out CMA-ES and Nelder-Mead")
    ap.add_argument("--slow-peers-n", type=int, default=None,
                    help="CMA-ES and Nelder-Mead solve only the first K targets (their rows say so)")
    ap.add_argument("--out", type=Path, default=DOCS / "benchmarks.md")
    args = ap.parse_args()
    peers = {k: v for k, v in PEERS.items() if not (args.skip_slow_peers and k in SLOW)}

    results: dict = {}
    t_start = time.perf_counter()
    for name, robot in arms().items():
        targets = mik.targets.random_reachable(robot, args.n, seed=args.seed)
        for radius in RADII:
            ours = run_ours(robot, targets, radius)
            res = {"ours": cell(ours)}
            if radius == 0.008:  # the paper's mode at 8 mm; the peers are compared with the precise pipeline
                ours = run_ours(robot, targets, radius, precise_at_8mm=True)
                res["ours (precise)"] = cell(ours)
            for peer, fn in peers.items():
                k = len(targets) if peer not in SLOW or args.slow_peers_n is None else min(args.slow_peers_n,
                                                                                             len(targets))
                label = peer if k == len(targets) else f"{peer} (first {k} targets)"
                res[label] = cell(run_peer(fn, robot, targets[:k], radius), ours[:k])
            kdl = run_kdl(args.build, name, targets)
            if kdl is not None:
                for r in kdl:
                    r["reached"] = r["error"] <= radius
                res["kdl_lma (model)"] = cell(kdl)
            results[(name, radius)] = res
            print(name, radius, {k: (round(v["share"], 3), v["fk"], v["p90"]) for k, v in res.items()}, flush=True)
    cont = arms()["continuum_3x40"]
    near_targets = near_straight(cont, 50, args.seed)
    near = {}
    for radius in RADII[1:]:
        ours = run_ours(cont, near_targets, radius)
        near[radius] = {"ours": cell(ours), "broyden": cell(run_peer(broyden_solve, cont, near_targets, radius), ours)}
    total = time.perf_counter() - t_start
    checks = acceptance(results, near)

    command = f"python bench/precision.py --n {args.n} --seed {args.seed}" + (
        " --skip-slow-peers" if args.skip_slow_peers else "") + (
        f" --slow-peers-n {args.slow_peers_n}" if args.slow_peers_n is not None else "")
    lines = [BEGIN, "## Precision: 8 mm, 1 mm and 0.1 mm", "",
             f"`{command}` ({total:.0f} s). {args.n} random reachable "
             "targets per arm, the same for every solver, from the rest pose, one core, each solver stopping at its "
             f"first observation within the radius, at most {BUDGET} samples a target. Samples are FK evaluations "
             "(on a real arm, a motion and a measurement each), with the solver's and robot's set-up evaluations "
             "charged to the targets; median over the reached targets, 90th percentile over all. Travel is the "
             "sum of |dq|_1 over every motion [rad; m for tendon lengths]. Times of the peers include their Python "
             "loop around the same C++ FK.", "",
             "The last column compares ours with a peer on the targets that both reached: a peer that reaches "
             "only the easy targets near the rest pose has a low median of its own.",
             "",
             "| arm | radius | solver | reached | median samples | 90th pct samples | median ms | median travel | "
             "targets both reached: samples, travel (ours / peer) |",
             "|---|---|---|---|---|---|---|---|---|"]

    def row(name, radius, solver, c):
        b = c.get("both")
        both = "-" if not b else (f"{b['n']}: {fmt(b['ours_fk'], '.0f')} / {fmt(b['fk'], '.0f')}, "
                                  f"{fmt(b['ours_travel'], '.1f')} / {fmt(b['travel'], '.1f')}")
        return (f"| {name} | {radius * 1000:g} mm | {solver} | {100 * c['share']:.1f} % | {fmt(c['fk'], '.0f')} "
                f"| {fmt(c['p90'], '.0f')} | {fmt(c['ms'], '.2f')} | {fmt(c['travel'], '.2f')} | {both} |")

    for (name, radius), res in results.items():
        lines += [row(name, radius, solver, c) for solver, c in res.items()]
    lines += ["", f"{len(near_targets)} targets of the 3 x 40 mm continuum arm within 5 mm of its straight tip, "
              "where the rest pose's bending planes do not move the tip:", "",
              "| arm | radius | solver | reached | median samples | 90th pct samples | median ms | median travel | "
              "targets both reached: samples, travel (ours / peer) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for radius, res in near.items():
        lines += [row("continuum_3x40, near straight", radius, solver, c) for solver, c in res.items()]
    lines += ["", "Acceptance (issue 17, item 3: against the Broyden peer):", ""]
    lines += [f"- {'holds' if ok else 'FAILS'}: {text}" for text, ok in checks]
    lines += ["", "![precision](figures/precision.png)", "", END]
    section = "\n".join(lines)
    text = args.out.read_text() if args.out.is_file() else ""
    if BEGIN in text and END in text:
        text = text[: text.index(BEGIN)] + section + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    args.out.write_text(text)
    plot(results, DOCS / "figures" / "precision.png")
    for text_, ok in checks:
        print(("holds: " if ok else "FAILS: ") + text_)
    print(f"wrote {args.out} and docs/figures/precision.png", file=sys.stderr)


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = sorted({n for n, _ in results}, key=list(arms()).index)
    xs = [r * 1000 for r in RADII]
    fig, axes = plt.subplots(2, len(names), figsize=(4.2 * len(names), 6.5), squeeze=False)
    for col, name in enumerate(names):
        # "ours" is the precise pipeline at every radius (at 8 mm: "ours (precise)"); the paper's
        # mode at 8 mm is its own marker.
        series = {"ours (precise pipeline)": ["ours (precise)"] + ["ours"] * (len(RADII) - 1)}
        for solver in results[(name, RADII[-1])]:
            if solver != "ours":
                series[solver] = [solver] * len(RADII)
        for label, keys in series.items():
            cells = [results[(name, r)][k] for r, k in zip(RADII, keys)]
            line, = axes[0][col].plot(xs, [100 * c["share"] for c in cells], "o-", label=label)
            fk = [c["fk"] for c in cells]
            if all(v is not None for v in fk):
                axes[1][col].plot(xs, fk, "o-", color=line.get_color(), label=label)
        paper = results[(name, RADII[0])]["ours"]
        axes[0][col].plot([xs[0]], [100 * paper["share"]], "x", color="k", ms=9, label="ours, paper's mode")
        axes[1][col].plot([xs[0]], [paper["fk"]], "x", color="k", ms=9, label="ours, paper's mode")
        for ax in axes[:, col]:
            ax.set_xscale("log")
            ax.set_xticks(xs)
            ax.set_xticklabels([f"{x:g}" for x in xs])
            ax.minorticks_off()
            ax.invert_xaxis()
            ax.set_xlabel("target radius [mm]")
        axes[0][col].set_title(name)
        axes[0][col].set_ylabel("reached [%]")
        axes[1][col].set_yscale("log")
        axes[1][col].set_ylabel("median FK samples per reached target")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
