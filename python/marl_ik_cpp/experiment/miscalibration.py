"""Why model-free: miscalibrated arms against model-based IK (issue 13).

A model-free solver earns its place where the model is wrong. Each "true" arm is a
nominal arm with its geometry off by a relative error e (:func:`marl_ik_cpp.perturbed_robot`;
robot spec ``{"kind": "perturbed", "nominal": ..., "perturbation": e, "seed": d}``): the
Baxter (joint origins and link lengths, axis directions, zero offsets) and the
STIFF-FLOP-like continuum arm (section lengths, tendon radius, bending-plane offsets).
On N random reachable targets of each true arm (uniform actuator values within the limits
-> the true arm's FK), four solvers:

- ``marl_ik``: ours, learning on the true arm (it only sees tip positions), with
  ``SolverConfig.for_robot(nominal)`` and a 1 mm goal (the precise pipeline), the tile
  coder's ranges taken from the nominal model (so the true arm is never sampled
  outside the solves);
- ``model_based``: solves on the nominal model (:func:`marl_ik_cpp.model_ik_solve`: KDL
  LMA for the Baxter, damped least squares for the continuum arm, random restarts on the
  model) and applies its answer to the true arm without looking: 0 samples of it;
- ``model_based_corrected``: the strongest fair peer (:func:`marl_ik_cpp.model_ik_corrected`):
  the same answer, then observes the true tip and steps with the nominal Jacobian until
  within 1 mm; its samples are its observations;
- ``broyden``, ``least_squares``: the model-less Broyden controller with restarts and
  scipy's ``least_squares`` with restarts (:mod:`marl_ik_cpp.peers`) on the true arm, the
  strongest model-free peers;
- ``cmaes``: CMA-ES (PyPI ``cmaes``, :func:`marl_ik_cpp.peers.cmaes_solve`) on the true arm: sigma 0.3 rad on the Baxter, 0.1 x the actuator range on the
  continuum arm (tendon lengths in metres).

One row per (arm, perturbation, draw, solver, target, run): ``error`` is the tip error on
the TRUE arm [m], ``within_8mm`` / ``within_1mm``, ``fk_evaluations`` the samples of the
true arm, ``model_evaluations`` the nominal model's, ``joint_travel`` the true arm's motion.
The rows are written like every other experiment's (CSV and journal row by row, the JSON at
the end, ``resume=True``), and are the same on the thread and the Ray backends: every solver
is seeded by the row's seed. ``draw`` d is a different true arm (perturbation seed
seed + d) with its own targets (``random_reachable(true_arm, n, seed=seed + d)``); the same
d draws the same errors at every e, scaled by e, so the curves over e are smooth.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from .._core import CorrectionSettings, ModelIkSettings, model_ik_corrected, model_ik_solve, status_name
from ..backends import cached_solver
from ..rows import RowSchema
from ..specs import config_dict, robot_from_spec, robot_spec, solver_config
from ..targets import random_reachable
from .arguments import comma_list
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import Execution, ExperimentResult, RunOptions, resumed_note, wrote_line
from .tasks import TaskBlock, TaskList

__all__ = ["ARMS", "EXPERIMENT", "FIELDS", "FULL", "MiscalibrationResult", "PERTURBATIONS", "QUICK", "RADIUS",
           "ROWS", "SOLVERS", "STEP", "miscalibration", "reproduce_miscalibration", "solve_rows", "solver_configs",
           "summary_lines", "true_arm_spec"]

#: The nominal arms, by the row's ``arm`` label.
ARMS = {"baxter": {"kind": "baxter_left_arm"}, "continuum": {"kind": "continuum", "preset": "stiff_flop"}}
#: The relative errors e: the issue's 1 %, 5 %, 10 %, 20 %, and 0.1 % below them.
PERTURBATIONS = (0.001, 0.01, 0.05, 0.1, 0.2)
SOLVERS = ("marl_ik", "model_based", "model_based_corrected", "broyden", "least_squares", "cmaes")
#: The result fields of a row.
FIELDS = ("status", "reached", "error", "within_8mm", "within_1mm", "fk_evaluations", "model_evaluations",
          "joint_travel", "q")
#: The rows of the experiment.
ROWS = RowSchema(FIELDS)
#: The goal radius [m] of ours, the corrected model-based peer and CMA-ES.
RADIUS = 0.001
#: The sizes of the full run and of ``quick`` (reproduce --quick, CI): targets per true arm, true arms.
FULL = {"n": 25, "draws": 4}
QUICK = {"n": 3, "draws": 1}
_CMAES_BUDGET = 20000  # FK evaluations CMA-ES may spend on one target
_RADIANS_SIGMA = 0.3  # CMA-ES step on revolute joints [rad] (issue 11)
_RANGE_SIGMA = 0.1  # CMA-ES step of other actuators, x their narrowest range (measured best of 0.05 .. 0.5)


@dataclass
class MiscalibrationResult(ExperimentResult):
    """One summary per (arm, perturbation, solver) in ``cases``."""

    cases: list[dict] = field(default_factory=list)


# --------------------------------------------------------------------------- arms and solvers


def true_arm_spec(arm: str | Mapping, perturbation: float, seed: int) -> dict:
    """The robot spec of a true arm: `arm` (a name of :data:`ARMS`, or any robot spec) with
    its geometry off by the relative error `perturbation`, drawn from `seed`."""
    nominal = ARMS[arm] if isinstance(arm, str) and arm in ARMS else robot_spec(arm)
    return robot_spec({"kind": "perturbed", "nominal": dict(nominal), "perturbation": float(perturbation),
                       "seed": int(seed)})


def solver_configs(nominal_spec: Mapping, radius: float = RADIUS, solvers: Sequence[str] = SOLVERS) -> dict:
    """The row config of each solver for arms of this nominal spec: {"solver": name, ...its
    settings}, all plain JSON (the rows record them; :func:`solve_rows` runs them)."""
    unknown = [s for s in solvers if s not in SOLVERS]
    if unknown or not solvers:
        raise ValueError(f"solvers must be some of {', '.join(SOLVERS)}, got {list(solvers)!r}")
    nominal = robot_from_spec(dict(nominal_spec))
    model = ModelIkSettings().to_dict()
    if nominal.model_kind == "kdl_chain":
        sigma = _RADIANS_SIGMA
    else:
        sigma = _RANGE_SIGMA * float(np.min(nominal.upper - nominal.lower))
    every = {
        # for_robot(nominal), its tile-coder ranges estimated on the nominal model once and given (the
        # solver then never samples the true arm to find them)
        "marl_ik": {"solver": "marl_ik",
                    "settings": config_dict(solver_config(nominal, radius=radius, given_ranges=True))},
        "model_based": {"solver": "model_based", "settings": model, "radius": float(radius)},
        "model_based_corrected": {"solver": "model_based_corrected", "settings": model,
                                  "correction": CorrectionSettings(radius=radius).to_dict(), "radius": float(radius)},
        "broyden": {"solver": "broyden", "radius": float(radius), "max_evaluations": _CMAES_BUDGET},
        "least_squares": {"solver": "least_squares", "radius": float(radius), "max_evaluations": _CMAES_BUDGET},
        "cmaes": {"solver": "cmaes", "sigma": sigma, "radius": float(radius), "max_evaluations": _CMAES_BUDGET},
    }
    return {s: every[s] for s in solvers}


def _fields(status: str, error: float, radius: float, fk: int, model: int, travel: float, q) -> dict:
    return {"status": status, "reached": bool(error <= radius), "error": float(error),
            "within_8mm": bool(error <= 0.008), "within_1mm": bool(error <= 0.001), "fk_evaluations": int(fk),
            "model_evaluations": int(model), "joint_travel": float(travel), "q": [float(v) for v in q]}


def solve_rows(robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
               history: bool = False) -> list[dict]:
    """The unit of work of a batch (a Ray task runs exactly this): targets[i] [m] on the true
    arm `robot` (a perturbed spec) with seed + i, by the solver of `config`
    (:func:`solver_configs`); one dict of :data:`FIELDS` per target. `history` is unused."""
    del history
    name = config["solver"]
    arm = robot_from_spec(robot)
    if name == "marl_ik":
        radius = config["settings"]["target_radius"]
        results = cached_solver(robot, config["settings"]).solve_many(np.asarray(targets, dtype=float), seed=int(seed),
                                                                threads=int(threads))
        return [_fields(status_name(r.status), r.error, radius, r.fk_evaluations, 0, r.joint_travel, r.q)
                for r in results]
    nominal = robot_from_spec(robot["nominal"])
    out = []
    for i, target in enumerate(targets):
        t = np.asarray(target, dtype=float)
        if name in ("broyden", "least_squares", "cmaes"):  # model-free peers on the true arm
            from ..peers import PEERS

            extra = {"sigma": config["sigma"]} if name == "cmaes" else {}
            with np.errstate(over="ignore"):  # cmaes' step-size update may overflow where the search stalls
                r = PEERS[name](arm, t, config["radius"], seed=int(seed) + i, max_evaluations=config["max_evaluations"],
                                **extra)
            out.append(_fields("reached" if r.reached else "not_reached", r.error, config["radius"],
                               r.fk_evaluations, 0, r.joint_travel, r.q))
            continue
        settings = ModelIkSettings(**config["settings"])
        if name == "model_based":  # solved on the model, applied to the true arm unseen
            r = model_ik_solve(nominal, t, settings)
            error = float(np.linalg.norm(arm.fk(r.q) - t))
            out.append(_fields(r.status.name, error, config["radius"], 0, r.model_evaluations, r.joint_travel, r.q))
        elif name == "model_based_corrected":
            correction = CorrectionSettings(**config["correction"])
            r = model_ik_corrected(nominal, arm, t, settings, correction)
            out.append(_fields(r.status.name, r.error, config["radius"], r.observations, r.model_evaluations,
                               r.joint_travel, r.q))
        else:
            raise ValueError(f"config: unknown solver {name!r}; solvers: {', '.join(SOLVERS)}")
    return out


# --------------------------------------------------------------------------- statistics


class _Case:
    """The numbers of one (arm, perturbation, solver), row by row."""

    def __init__(self) -> None:
        self.error: list[float] = []
        self.samples: list[int] = []
        self.samples_1mm: list[int] = []
        self.travel: list[float] = []
        self.model: list[int] = []

    def add(self, row: Mapping) -> None:
        self.error.append(1000.0 * row["error"])
        self.samples.append(row["fk_evaluations"])
        if row["within_1mm"]:
            self.samples_1mm.append(row["fk_evaluations"])
        self.travel.append(row["joint_travel"])
        self.model.append(row["model_evaluations"])

    def result(self) -> dict:
        def med(xs):
            return float(np.median(xs)) if len(xs) else None

        e = np.asarray(self.error)
        return {"n": len(e), "within_8mm": int(np.sum(e <= 8.0)), "within_1mm": int(np.sum(e <= 1.0)),
                "error_mm_median": med(e), "error_mm_p90": float(np.percentile(e, 90)) if len(e) else None,
                "error_mm_max": float(e.max()) if len(e) else None, "samples_median": med(self.samples),
                "samples_median_within_1mm": med(self.samples_1mm), "travel_median": med(self.travel),
                "model_evaluations_median": med(self.model)}


# --------------------------------------------------------------------------- the experiment


def miscalibration(
    arms: Sequence[str] = tuple(ARMS),
    *,
    perturbations: Sequence[float] = PERTURBATIONS,
    n: int = FULL["n"],
    draws: int = FULL["draws"],
    runs: int = 1,
    radius: float = RADIUS,
    solvers: Sequence[str] = SOLVERS,
    seed: int = 0,
    name: str = "miscalibration",
    options: RunOptions | None = None,
    **run,
) -> MiscalibrationResult:
    """Every solver on `n` random reachable targets of `draws` true arms per (arm, e), `runs`
    seeds each (see the module's docstring). `arms`: names of :data:`ARMS`; `run`: the fields
    of :class:`RunOptions`, or `options`. Returns the rows
    and a summary with one case per (arm, perturbation, solver): targets within 8 mm and
    1 mm, the median and 90th percentile of the error on the true arm, the median samples
    (all, and of the targets within 1 mm), joint travel and model evaluations."""
    opts = RunOptions.build(options, run, "miscalibration")
    unknown = [a for a in arms if a not in ARMS]
    if unknown or not arms:
        raise ValueError(f"arms must be some of {', '.join(ARMS)}, got {list(arms)!r}")
    perturbations = [float(e) for e in perturbations]
    if not perturbations or any(not (0.0 <= e <= 0.5) for e in perturbations):
        raise ValueError(f"perturbations must be relative errors in [0, 0.5], got {perturbations!r}")
    for key, value in (("n", n), ("draws", draws), ("runs", runs)):
        if int(value) < 1:
            raise ValueError(f"{key} must be >= 1, got {value}")
    if not (np.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be > 0, got {radius}")
    blocks = []
    for a in arms:
        configs = solver_configs(ARMS[a], radius, solvers)
        for e in perturbations:
            for d in range(draws):
                spec = true_arm_spec(a, e, seed + d)
                targets = random_reachable(robot_from_spec(spec), n, seed=seed + d)
                for s, cfg in configs.items():
                    blocks.append(TaskBlock(name, spec, cfg, targets, runs, seed,
                                            {"arm": a, "perturbation": e, "draw": d, "solver": s}, ROWS))
    execution = Execution(TaskList(blocks), opts, name, "miscalibration", history=False, work=solve_rows)
    cases = {(a, e, s): _Case() for a in arms for e in perturbations for s in solvers}
    execution.run(lambda r: cases[(r["arm"], r["perturbation"], r["solver"])].add(r))
    out = [{"arm": a, "perturbation": e, "solver": s, **c.result()} for (a, e, s), c in cases.items()]
    summary = {"arms": {a: ARMS[a] for a in arms}, "perturbations": perturbations, "solvers": list(solvers),
               "n": n, "draws": draws, "runs": runs, "radius": radius, "seed": seed, "cases": out}
    return execution.finish(MiscalibrationResult(name, "miscalibration", None, summary, cases=out))


def summary_lines(res: MiscalibrationResult) -> list[str]:
    """One line per (arm, e): each solver's targets within 1 mm, median error and samples."""
    lines = []
    for a in res.summary["arms"]:
        for e in res.summary["perturbations"]:
            parts = [f"{c['solver']} {c['within_1mm']}/{c['n']} within 1 mm, median {c['error_mm_median']:.2f} mm, "
                     f"{c['samples_median']:.0f} samples"
                     for c in res.cases if c["arm"] == a and c["perturbation"] == e]
            lines.append(f"{res.name} {a} e={e:g}: " + "; ".join(parts))
    lines.append(f"{res.name}: {res.solves} solves  [{res.wall_time:.1f} s]{resumed_note(res)}")
    return lines


def reproduce_miscalibration(out, *, quick: bool, seed: int, run: RunOptions | Mapping,
                             say: Callable[[str], None]) -> MiscalibrationResult:
    """The reproduction's part: the full run, or QUICK's (a few seconds) with quick=True, into
    `out`; `run`: run options (their out_dir is `out`)."""
    opts = run if isinstance(run, RunOptions) else RunOptions.build(None, run, "reproduce_miscalibration")
    res = miscalibration(**(QUICK if quick else FULL), seed=seed, options=opts.replace(out_dir=Path(out)))
    for line in summary_lines(res):
        say(line)
    return res


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    p.add_argument("--quick", action="store_true", help=f"a small run ({QUICK['n']} targets, {QUICK['draws']} true "
                                                        "arm per arm and error): a few seconds")
    p.add_argument("--arms", type=comma_list(str), default=list(ARMS), help="baxter,continuum (default: both)")
    p.add_argument("--perturbations", type=comma_list(float), default=list(PERTURBATIONS),
                   help="relative errors e (default: " + ",".join(f"{e:g}" for e in PERTURBATIONS) + ")")
    p.add_argument("--solvers", type=comma_list(str), default=list(SOLVERS),
                   help=",".join(SOLVERS) + " (default: all)")
    p.add_argument("--n", type=int, default=None, help=f"targets per true arm (default {FULL['n']}, quick "
                                                       f"{QUICK['n']})")
    p.add_argument("--draws", type=int, default=None, help=f"true arms per arm and error (default {FULL['draws']}, "
                                                           f"quick {QUICK['draws']})")
    p.add_argument("--runs", type=int, default=1, help="seeds per target (default 1)")
    p.add_argument("--name", default="miscalibration", help="base name of the output files")


def _command(args, cli) -> MiscalibrationResult:
    size = QUICK if args.quick else FULL
    return miscalibration(args.arms, perturbations=args.perturbations, solvers=args.solvers,
                          n=size["n"] if args.n is None else args.n,
                          draws=size["draws"] if args.draws is None else args.draws, runs=args.runs, seed=args.seed,
                          name=args.name, options=cli.options)


def _lines(r: MiscalibrationResult, args) -> list[str]:
    return summary_lines(r) + [wrote_line(r, timed=False)]


def _reproduce(plan: Plan) -> MiscalibrationResult:
    return reproduce_miscalibration(plan.out, quick=plan.quick, seed=plan.seed, run=plan.options, say=plan.say)


#: The reproduction's run (miscalibration.csv / .json).
STEP = Step("miscalibration", _reproduce, order=90)

EXPERIMENT = register(Experiment(
    name="miscalibration",
    kind="miscalibration",
    rows=ROWS,
    section="miscalibration",
    figures=(Figure("error", "miscalibration"),),
    commands=(Command("miscalibration", "why model-free: miscalibrated Baxter and continuum arms against model-based "
                      "IK (issue 13)", _arguments, _command, _lines),),
    steps=(STEP,),
    order=60,
))
