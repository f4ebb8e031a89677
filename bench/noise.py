"""The acceptance checks of issue 18 (real sensing), measured: prints a Markdown table.

It runs the noise experiment (``python -m marl_ik_cpp experiment noise``,
:func:`marl_ik_cpp.experiment.noise.noise_experiment`) and prints its summary and checks
(:func:`~marl_ik_cpp.experiment.noise.checks`): one code path. On N random reachable targets
per arm (planar 6-DOF, Baxter left arm, 3 x 40 mm continuum; default 200), 1 mm goal, every
solver told sensor_noise = the true sigma (the noise is the arm's: NoisyArm wraps the real fk):

- sigma = 0.5 mm: truly within 1 mm >= 97 %, false reached <= 1 %, median samples <= 3 x
  the same solver's noise-free median;
- sigma = 1 mm: truly within >= 90 %, false reached <= 1 %;
- 2 % glitches (+20 mm or NaN) at sigma = 0.1 mm: truly within >= 97 %, false reached <= 1 %;
- a 0.1 mm goal at sigma = 0.5 mm: false reached <= 1 %;
- drift (ours): after a 5 mm shift, no target of a sequence reached without an observation,
  none falsely reached.

    python bench/noise.py [--n 200] [--solvers ours,broyden,cmaes] [--arms planar,baxter,continuum_3x40]
                          [--cases sigma_0,sigma_0.5,...] [--cmaes-n 20] [--drift-n 20] [--threads N] [--out DIR]
"""

from __future__ import annotations

import argparse

from marl_ik_cpp.experiment.noise import ARMS, CASES, FULL, noise_experiment


def table(summary: dict) -> list[str]:
    """The Markdown table of a noise experiment's summary, a row per (arm, case, solver) with its check."""
    check = {(c["arm"], c["case"], c["solver"]): c["check"] for c in summary["checks"]}
    out = ["| arm | case | sigma [mm] | glitch | goal [mm] | solver | reported reached | truly within | false reached "
           "| true error median / max [mm] | median samples | check |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in summary["cells"]:
        n = c["n"]
        out.append(f"| {c['arm']} | {c['case']} | {c['sigma'] * 1e3:g} | {c['glitch']:g} | {c['radius'] * 1e3:g} | "
                   f"{c['solver']} | {c['reported_reached']}/{n} | {c['truly_within']}/{n} | {c['false_reached']}/{n} | "
                   f"{c['true_median_mm']:.2f} / {c['true_max_mm']:.2f} | {c['median_samples']:g} | "
                   f"{check[(c['arm'], c['case'], c['solver'])]} |")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=FULL["n"], help=f"targets per arm (default {FULL['n']})")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--arms", default=",".join(ARMS))
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--solvers", default="ours", help="comma-separated: ours, broyden, cmaes")
    ap.add_argument("--cmaes-n", type=int, default=FULL["cmaes_n"], help="CMA-ES on the first N targets")
    ap.add_argument("--drift-n", type=int, default=FULL["drift_n"], help="targets of the drift sequence")
    ap.add_argument("--threads", type=int, default=None, help="of the run (the fk is Python: one is used)")
    ap.add_argument("--out", default=None, help="also write noise.csv / noise.json there")
    args = ap.parse_args()
    try:
        r = noise_experiment(args.arms.split(","), cases=args.cases.split(","), solvers=args.solvers.split(","),
                             n=args.n, cmaes_n=args.cmaes_n, drift_n=args.drift_n, seed=args.seed,
                             out_dir=args.out, threads=args.threads, keep_rows=False)
    except ValueError as e:
        ap.error(str(e))
    s = r.summary
    print(f"{s['n']} targets per arm (CMA-ES {s['cmaes_n']}, drift sequence {s['drift_n']}), seed {s['seed']}, "
          f"{r.wall_time:.0f} s\n")
    print("\n".join(table(s)))


if __name__ == "__main__":
    main()
