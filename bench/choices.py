#!/usr/bin/env python3
"""The measurements behind the presets' choices: each table is one of the library's own
experiments run over config variants on the same targets and seeds, printed as Markdown.

- ``baxter``: the vague points of the Baxter preset (docs/algorithm.md, "Choosing the
  preset's vague points"): ``experiment.ablation`` of ``paper_baxter()`` over
  ``BAXTER_CHOICES`` on n random reachable targets per target set, one set per seed
  (``goal_seed = seed``, solve i with seed + i).
- ``continuum``: ``SolverConfig.for_robot`` on continuum arms (docs/arms.md): an ablation
  of candidate action sets, tiles, offsets and attempts, n random reachable targets
  (``random_reachable(arm, n, seed=target_seed)``), solves seeded 0 + i.

    nice python bench/choices.py baxter [--n 100] [--seeds 0 1 2] [--threads 2]
    nice python bench/choices.py continuum [--n 200] [--arms stiff_flop,3x40,2x40] [--only-default] [--target-seed S]
"""

from __future__ import annotations

import argparse

import numpy as np

import marl_ik_cpp as mik
from marl_ik_cpp import experiment as ex


def _median(values) -> float:
    return float(np.median(values)) if len(values) else float("nan")


def baxter(args) -> None:
    """The Baxter preset with one vague point read otherwise, per target set."""
    print(f"| variant | reached of {args.n}, per target set (seeds {', '.join(map(str, args.seeds))}) | diverged | "
          "median episodes |")
    print("|---|---|---|---|")
    runs = {s: ex.ablation("baxter", goals=args.n, goal_seed=s, seed=s, runs=1, variants=ex.BAXTER_CHOICES,
                           config=mik.SolverConfig.paper_baxter(), threads=args.threads, progress=False)
            for s in args.seeds}
    for name in ex.BAXTER_CHOICES:
        rows = [r for res in runs.values() for r in res.rows if r["variant"] == name]
        reached = [runs[s].variants[name]["reached_per_run"][0] for s in args.seeds]
        diverged = sum(r["status"] == "diverged" for r in rows)
        print(f"| {name} | {', '.join(map(str, reached))} (mean {np.mean(reached):.1f}) | {diverged} | "
              f"{_median([r['episodes'] for r in rows]):.0f} |", flush=True)


#: Table 3's increments relative to its largest one.
_STEPS = np.array([-1.0, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1, 0.2, 1.0])


def continuum_variants(arm: mik.Robot) -> dict[str, dict]:
    """The candidate changes of SolverConfig.for_robot for a continuum arm, by label."""
    span = min(arm.upper[j] - arm.lower[j] for j in arm.active_joints)
    out: dict[str, dict] = {"for_robot (default)": {}}
    for frac in (0.025, 0.05, 0.1, 0.2):
        out[f"largest step {frac:g} x span ({1000 * frac * span:.3g} m-units/1000)"] = {
            "actions": [float(v) for v in _STEPS * frac * span]}
    out["paper_baxter actions (rad)"] = {"actions": list(mik.SolverConfig.paper_baxter().actions)}
    out["tiles 20x6x10"] = {"tiles": [20, 6, 10]}
    out["tiles 40x12x20"] = {"tiles": [40, 12, 20]}
    out["offsets uniform"] = {"offsets": "uniform"}
    out["attempts 3"] = {"attempts": 3}
    return out


def continuum(args) -> None:
    print("| arm | variant | reached | converged | median episodes | median actions |")
    print("|---|---|---|---|---|---|")
    for name in args.arms.split(","):
        spec = {"kind": "continuum", "preset": name}
        variants = continuum_variants(mik.Robot.continuum_preset(name))
        if args.only_default:
            variants = dict(list(variants.items())[:1])
        res = ex.ablation(spec, goals=args.n, goal_seed=args.target_seed, seed=0, runs=1, variants=variants,
                          threads=args.threads, progress=False)
        for label in variants:
            rows = [r for r in res.rows if r["variant"] == label]
            reached = sum(r["reached"] for r in rows)
            print(f"| {name} | {label} | {reached}/{args.n} ({100 * reached / args.n:.1f} %) | "
                  f"{sum(r['converged'] for r in rows)} | {_median([r['episodes'] for r in rows]):g} | "
                  f"{_median([r['actions'] for r in rows]):g} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="table", required=True)
    p = sub.add_parser("baxter", help="the vague points of the Baxter preset")
    p.add_argument("--n", type=int, default=100)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.set_defaults(run=baxter)
    p = sub.add_parser("continuum", help="SolverConfig.for_robot on continuum arms")
    p.add_argument("--n", type=int, default=200)
    p.add_argument("--arms", default="stiff_flop,3x40,2x40")
    p.add_argument("--only-default", action="store_true", help="measure the for_robot default alone")
    p.add_argument("--target-seed", type=int, default=0, help="seed of random_reachable (default 0)")
    p.set_defaults(run=continuum)
    for p in sub.choices.values():
        p.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    args.run(args)


if __name__ == "__main__":
    main()
