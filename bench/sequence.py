#!/usr/bin/env python3
"""Experience that pays: targets in a row, and what each part of the solver adds.

1. **Sequences.** 300 random reachable targets in a row (``random_reachable(arm, 300,
   seed)``) at 1 mm, on the planar 6-DOF arm, the Baxter left arm, the 3 x 40 mm
   continuum arm and the STIFF-FLOP-like arm: ``Solver.solve_sequence`` with
   ``SolverConfig.for_robot(arm)`` against the memory peer
   (``marl_ik_cpp.peers.broyden_sequence``: start from the solved pose whose tip is
   nearest the new target, reuse its Jacobian, Broyden steps, random restarts). Per row:
   targets reached, total samples (the solver's set-up charged), mean over all 300, and
   the median and mean of the last 100.
2. **Ablation.** The learners, the memory, the surrogate and the restarts, each switched
   on and off on top of the default, cold (200 random targets, one at a time from the
   rest pose) and in sequence (the 300 above), at 1 mm, on the planar arm, the Baxter and
   the 3 x 40 mm continuum arm.

Samples are FK evaluations: on a real arm, a motion and a measurement each. Writes the
"Experience" section of docs/benchmarks.md (between its markers) and prints whether the
acceptance levels of docs/benchmarks.md hold.

    python bench/sequence.py [--n 300] [--cold 200] [--seed 3] [--skip-ablation]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp.peers import broyden_sequence

sys.path.insert(0, str(Path(__file__).resolve().parent))
from doc_section import write_section  # noqa: E402  (the one writer of a doc section)

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
BEGIN, END = "<!-- experience:begin -->", "<!-- experience:end -->"
RADIUS = 0.001


def arms() -> dict:
    return {
        "planar": mik.Robot.planar(n_joints=6, length=1.0),
        "baxter": mik.Robot.baxter_left_arm(),
        "continuum_3x40": mik.Robot.continuum_preset("3x40"),
        "stiff_flop": mik.Robot.continuum_preset("stiff_flop"),
    }


def config(robot, **fields):
    return mik.SolverConfig.for_robot(robot).replace(target_radius=RADIUS, **fields)


def sequence_row(samples: np.ndarray, reached: int, setup: int = 0) -> dict:
    """Totals of one sequence; `setup` (the solver's and robot's set-up evaluations) is
    charged to the first target."""
    s = samples.astype(float).copy()
    s[0] += setup
    last = s[-100:]
    return dict(reached=reached, n=len(s), total=int(s.sum()), mean=float(s.mean()),
                last_median=float(np.median(last)), last_mean=float(last.mean()))


def run_sequence(robot, targets, **fields) -> dict:
    solver = mik.Solver(robot, config(robot, **fields))
    res = solver.solve_sequence(targets, seed=0)
    fk = np.array([r.fk_evaluations for r in res])
    return sequence_row(fk, sum(r.reached for r in res), solver.setup_evaluations + robot.setup_evaluations)


def run_memory_peer(robot, targets) -> dict:
    res = broyden_sequence(robot, targets, RADIUS, seed=0)
    return sequence_row(np.array([r.fk_evaluations for r in res]), sum(r.reached for r in res))


def run_cold(robot, targets, **fields) -> dict:
    solver = mik.Solver(robot, config(robot, **fields))
    res = solver.solve_many(targets, seed=0, threads=1)
    setup = (solver.setup_evaluations + robot.setup_evaluations) / len(targets)
    fk = np.array([r.fk_evaluations for r in res], dtype=float) + setup
    ok = np.array([r.reached for r in res])
    travel = np.array([r.joint_travel for r in res])
    return dict(reached=int(ok.sum()), n=len(ok), median=float(np.median(fk[ok])) if ok.any() else None,
                p90=float(np.percentile(fk, 90)), travel=float(np.median(travel[ok])) if ok.any() else None)


#: The ablation's variants: each switches one part on or off on top of the default.
VARIANTS = {
    "default": {},
    "learners on (precise_learners)": dict(precise_learners=True),
    "no memory": dict(memory=False),
    "no surrogate": dict(surrogate=False),
    "no memory, no surrogate": dict(memory=False, surrogate=False),
    "no restarts (controller_restarts off)": dict(controller_restarts=False),
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=300, help="targets of each sequence")
    ap.add_argument("--cold", type=int, default=200, help="targets of each cold ablation row")
    ap.add_argument("--seed", type=int, default=3, help="target seed")
    ap.add_argument("--skip-ablation", action="store_true", help="only the sequences")
    ap.add_argument("--out", type=Path, default=DOCS / "benchmarks.md")
    args = ap.parse_args()
    t0 = time.perf_counter()
    robots = arms()
    sequences = {}
    for name, robot in robots.items():
        targets = mik.targets.random_reachable(robot, args.n, seed=args.seed)
        sequences[name] = {"ours": run_sequence(robot, targets), "memory peer": run_memory_peer(robot, targets)}
        print(name, sequences[name], flush=True)
    ablation = {}
    if not args.skip_ablation:
        for name in ("planar", "baxter", "continuum_3x40"):
            robot = robots[name]
            seq_targets = mik.targets.random_reachable(robot, args.n, seed=args.seed)
            cold_targets = mik.targets.random_reachable(robot, args.cold, seed=args.seed + 1)
            for variant, fields in VARIANTS.items():
                ablation[(name, variant)] = (run_cold(robot, cold_targets, **fields),
                                             run_sequence(robot, seq_targets, **fields))
                print(name, variant, ablation[(name, variant)], flush=True)
    seconds = time.perf_counter() - t0

    lines = [BEGIN, "## Experience: targets in a row, and what each part adds", "",
             f"`python bench/sequence.py --n {args.n} --cold {args.cold} --seed {args.seed}` ({seconds:.0f} s, one "
             f"core). Samples are FK evaluations; the solver's set-up evaluations are charged (to the first target of "
             f"a sequence, spread over the targets of a cold row).", "",
             f"### {args.n} random reachable targets in a row, 1 mm", "",
             "| arm | solver | reached | total samples | mean | last 100: median | last 100: mean |",
             "|---|---|---|---|---|---|---|"]
    for name, rows in sequences.items():
        for solver, r in rows.items():
            lines.append(f"| {name} | {solver} | {r['reached']}/{r['n']} | {r['total']} | {r['mean']:.2f} | "
                         f"{r['last_median']:g} | {r['last_mean']:.2f} |")
    checks = []
    for name in ("planar", "baxter", "continuum_3x40"):
        ours, peer = sequences[name]["ours"], sequences[name]["memory peer"]
        checks.append((f"{name}: last-100 median {ours['last_median']:g} <= 2", ours["last_median"] <= 2))
        checks.append((f"{name}: last-100 mean {ours['last_mean']:.2f} <= 4", ours["last_mean"] <= 4))
        checks.append((f"{name}: last-100 mean {ours['last_mean']:.2f} <= a third of the memory peer's "
                       f"{peer['last_mean']:.2f}", ours["last_mean"] <= peer["last_mean"] / 3))
        checks.append((f"{name}: mean over all {ours['mean']:.2f} <= a third of the memory peer's {peer['mean']:.2f}",
                       ours["mean"] <= peer["mean"] / 3))
    lines += ["", "Acceptance (issue 17, item 4):", ""]
    lines += [f"- {'holds' if ok else 'FAILS'}: {text}" for text, ok in checks]
    if ablation:
        lines += ["", f"### Ablation at 1 mm: cold ({args.cold} targets, one at a time) and in sequence ({args.n})", "",
                  "| arm | variant | cold: reached | cold: median samples | cold: 90th pct | cold: median travel | "
                  "sequence: reached | sequence: mean | sequence: last-100 mean |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for (name, variant), (cold, seq) in ablation.items():
            med = "-" if cold["median"] is None else f"{cold['median']:.0f}"
            trav = "-" if cold["travel"] is None else f"{cold['travel']:.2f}"
            lines.append(f"| {name} | {variant} | {cold['reached']}/{cold['n']} | {med} | {cold['p90']:.0f} | {trav} | "
                         f"{seq['reached']}/{seq['n']} | {seq['mean']:.2f} | {seq['last_mean']:.2f} |")
    lines += ["", END]
    section = "\n".join(lines)
    write_section(args.out, section, BEGIN, END)
    for text_, ok in checks:
        print(("holds: " if ok else "FAILS: ") + text_)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
