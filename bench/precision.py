#!/usr/bin/env python3
"""Precision table: ours against CMA-ES and Nelder-Mead at 8 mm, 1 mm and 0.1 mm.

On the same random reachable targets (``random_reachable(arm, n, seed)``) of the planar
6-DOF arm, the Baxter left arm and the 3-section 40 mm continuum arm, with the same FK
(``Robot.fk``), from the rest pose, one target at a time on one core:

- ``ours``: ``SolverConfig.for_robot(arm)`` with ``target_radius`` set, seed = target
  index. At 8 mm that is the paper's mode; ``ours (precise)`` is the precise pipeline
  at 8 mm too (``mode = "precise"``).
- ``cmaes``: PyPI ``cmaes`` (sigma 0.3, bounded by the limits; ``marl_ik_cpp.peers``).
- ``nelder_mead``: scipy's Nelder-Mead with bounds (``marl_ik_cpp.peers``).
- ``kdl_lma``: KDL's LMA solver on the model (position only), the model-based reference
  (bench/kdl_ik.cpp; needs ``--build`` with the bench programs; planar and Baxter only).

Per cell: share of targets reached, and over the reached ones the median FK samples,
median time and median joint travel (sum of |dq|_1 between consecutive evaluated poses;
for ours also the returns to the best pose). Writes the "Precision" section of
docs/benchmarks.md (between its markers) and docs/figures/precision.png.

    python bench/precision.py [--n 200] [--seed 7] [--build build/bench]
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
from marl_ik_cpp.peers import cmaes_solve, nelder_mead_solve

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
RADII = (0.008, 0.001, 0.0001)
BEGIN, END = "<!-- precision:begin -->", "<!-- precision:end -->"


def arms() -> dict:
    out = {"planar": mik.Robot.planar(n_joints=6, length=1.0), "baxter": mik.Robot.baxter_left_arm()}
    if hasattr(mik.Robot, "continuum_preset"):
        out["continuum_3x40"] = mik.Robot.continuum_preset("3x40")
    return out


def run_ours(robot, targets, radius, precise_at_8mm=False) -> list[dict]:
    cfg = mik.SolverConfig.for_robot(robot).replace(target_radius=radius)
    if precise_at_8mm:
        cfg.mode = "precise"
    solver = mik.Solver(robot, cfg)
    rows = []
    for i, t in enumerate(targets):
        t0 = time.perf_counter()
        r = solver.solve(t, seed=i)
        rows.append(dict(reached=bool(r.reached), fk=int(r.fk_evaluations), seconds=time.perf_counter() - t0,
                         travel=float(r.joint_travel)))
    return rows


def run_peer(fn, robot, targets, radius) -> list[dict]:
    rows = []
    for i, t in enumerate(targets):
        r = fn(robot, t, radius, seed=i)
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
    out = dict(share=len(ok) / len(rows), fk=med(ok, "fk"),
               ms=None if med(ok, "seconds") is None else 1e3 * med(ok, "seconds"), travel=med(ok, "travel"),
               both=None)
    if ours is not None and rows[0]["fk"] is not None:
        both = [i for i, r in enumerate(rows) if r["reached"] and ours[i]["reached"]]
        pick = lambda rs: [rs[i] for i in both]  # noqa: E731
        out["both"] = dict(n=len(both), ours_fk=med(pick(ours), "fk"), fk=med(pick(rows), "fk"),
                           ours_travel=med(pick(ours), "travel"), travel=med(pick(rows), "travel"))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=200, help="targets per arm")
    ap.add_argument("--seed", type=int, default=7, help="target seed")
    ap.add_argument("--build", type=Path, default=ROOT / "build" / "bench", help="CMake build dir with bench/")
    ap.add_argument("--out", type=Path, default=DOCS / "benchmarks.md")
    args = ap.parse_args()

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
            res["cmaes"] = cell(run_peer(cmaes_solve, robot, targets, radius), ours)
            res["nelder_mead"] = cell(run_peer(nelder_mead_solve, robot, targets, radius), ours)
            kdl = run_kdl(args.build, name, targets)
            if kdl is not None:
                for r in kdl:
                    r["reached"] = r["error"] <= radius
                res["kdl_lma (model)"] = cell(kdl)
            results[(name, radius)] = res
            print(name, radius, {k: (round(v["share"], 3), v["fk"]) for k, v in res.items()}, flush=True)
    total = time.perf_counter() - t_start

    lines = [BEGIN, "## Precision: 8 mm, 1 mm and 0.1 mm", "",
             f"`python bench/precision.py --n {args.n} --seed {args.seed}` ({total:.0f} s). {args.n} random reachable "
             "targets per arm, the same for every solver, from the rest pose, one core. Medians over the reached "
             "targets. Samples are FK evaluations (on a real arm, a motion and a measurement each); travel is the "
             "sum of |dq|_1 over every motion [rad; m for tendon lengths]. Times of CMA-ES and Nelder-Mead include "
             "their Python loop around the same C++ FK.", "",
             "The last column compares ours (the precise pipeline) with a peer on the targets that both "
             "reached: a peer that reaches only the easy targets near the rest pose has a low median of its own.",
             "",
             "| arm | radius | solver | reached | median samples | median ms | median travel | "
             "targets both reached: samples, travel (ours / peer) |",
             "|---|---|---|---|---|---|---|---|"]
    for (name, radius), res in results.items():
        for solver, c in res.items():
            b = c.get("both")
            both = "-" if not b else (f"{b['n']}: {fmt(b['ours_fk'], '.0f')} / {fmt(b['fk'], '.0f')}, "
                                      f"{fmt(b['ours_travel'], '.1f')} / {fmt(b['travel'], '.1f')}")
            lines.append(f"| {name} | {radius * 1000:g} mm | {solver} | {100 * c['share']:.1f} % | {fmt(c['fk'], '.0f')} "
                         f"| {fmt(c['ms'], '.2f')} | {fmt(c['travel'], '.1f')} | {both} |")
    lines += ["", "![precision](figures/precision.png)", "", END]
    section = "\n".join(lines)
    text = args.out.read_text() if args.out.is_file() else ""
    if BEGIN in text and END in text:
        text = text[: text.index(BEGIN)] + section + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    args.out.write_text(text)
    plot(results, DOCS / "figures" / "precision.png")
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
