"""The noise experiment (issue 18, ``python -m marl_ik_cpp experiment noise``): solves on arms
whose tip is measured with noise, ours beside the Broyden controller with restarts and CMA-ES.

An arm's real forward kinematics is wrapped in ``Robot.from_function`` with seeded Gaussian
noise of ``sigma`` [m] per measured coordinate (:class:`NoisyArm`), optionally glitches (with
probability ``glitch``: half of them +20 mm on one coordinate, half a NaN, the tracker losing
the marker) and a drift (a constant shift of the tip). The noise is the arm's: every solver is
only told ``sensor_noise = sigma`` and stops by the same confirmation rule (docs/sensing.md).
"True" errors are the noise-free fk of the returned pose (with the drift).

Arms (:data:`ARMS`): the planar 6-DOF arm, the Baxter left arm, the 3 x 40 mm continuum arm;
targets ``random_reachable(arm, n, seed)`` (planar: x, y). Cases (:data:`CASES`): sigma 0,
0.1, 0.5, 1 mm at a 1 mm goal; 2 % glitches at 0.1 mm; a 0.1 mm goal at 0.5 mm; and drift:
ours solves a sequence (``solve_sequence``) of the first targets, the tip shifts by 5 mm in x,
and the same sequence again gives the rows (the Broyden peer's memory variant takes no noise
model, so drift is ours only). Solvers: ``ours`` (``SolverConfig.for_robot(noisy arm)``,
``target_radius``, ``sensor_noise``), ``broyden`` and ``cmaes`` (``marl_ik_cpp.peers``, 3000
samples a target; CMA-ES on the first ``cmaes_n`` targets, being slow).

A row's robot is the real arm's spec; its config names the solver, the noise (sigma, glitch,
shift) and the solver's settings, so that the rows, files, resume and both backends are those of
every experiment (:class:`~.tasks.TaskBlock`, :class:`~.run.Execution`). Target i of a block
uses seed + i for the solver and for the arm's noise (a drift sequence: its first seed), so rows
do not depend on the batching. The unit of work runs one target after the other (a Python fk
holds the GIL, so more threads would not help; Ray spreads the batches over processes).
:func:`checks` holds the issue's acceptance checks (bench/noise.py prints them).
"""

from __future__ import annotations

import json
from typing import Callable, Mapping, Sequence

import numpy as np

from .. import Robot, Solver, SolverConfig
from ..peers import missing_extra
from ..rows import RowSchema
from ..specs import config_dict, config_from_dict, robot_from_spec, robot_spec
from ..targets import random_reachable
from .arguments import comma_list, positive_int
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import Execution, ExperimentResult, RunOptions, resumed_note, wrote_line
from .tasks import TaskBlock, TaskList

__all__ = ["ARMS", "CASES", "EXPERIMENT", "FULL", "GLITCH", "NoisyArm", "QUICK", "REPRODUCE", "ROWS", "SOLVERS",
           "checks", "noise_arm", "noise_experiment", "solve_rows", "summary_lines"]

#: The arms, by the row's ``arm`` label: their robot specs.
ARMS = {"planar": "planar", "baxter": "baxter", "continuum_3x40": "continuum:3x40"}
SOLVERS = ("ours", "broyden", "cmaes")
#: The cases, by the row's ``case`` label: sigma [m], glitch probability, goal radius [m], drift [m].
CASES = {
    "sigma_0": (0.0, 0.0, 1e-3, 0.0),
    "sigma_0.1": (1e-4, 0.0, 1e-3, 0.0),
    "sigma_0.5": (5e-4, 0.0, 1e-3, 0.0),
    "sigma_1": (1e-3, 0.0, 1e-3, 0.0),
    "glitch": (1e-4, 0.02, 1e-3, 0.0),
    "goal_0.1": (5e-4, 0.0, 1e-4, 0.0),
    "drift": (1e-4, 0.0, 1e-3, 5e-3),
}
#: The size of a glitch [m] (one coordinate off by it).
GLITCH = 0.02
#: FK samples a peer may spend on one target.
BUDGET = 3000
#: The sizes: targets per arm, CMA-ES's targets per arm, the drift sequence's length.
FULL = {"n": 200, "cmaes_n": 20, "drift_n": 20}
QUICK = {"n": 3, "cmaes_n": 1, "drift_n": 3}
#: The full reproduction's size (reproduce without --quick; the full size is the command's).
REPRODUCE = {"n": 20, "cmaes_n": 3, "drift_n": 10}
FIELDS = ("status", "reported_reached", "true_error", "reported_error", "error_sd", "observations_of_final",
          "fk_evaluations", "lost_measurements", "joint_travel", "reason", "q")
ROWS = RowSchema(FIELDS, place=(None, "target_index"))


def noise_arm(name: str) -> Robot:
    """The real arm behind `name` (:data:`ARMS`)."""
    if name not in ARMS:
        raise ValueError(f"arm must be one of {', '.join(ARMS)}, got {name!r}")
    return robot_from_spec(robot_spec(ARMS[name]))


class NoisyArm:
    """A real arm's fk with seeded measurement noise, glitches and an optional drift.

    ``sigma`` [m] per coordinate; ``glitch`` in [0, 1): the probability that a measurement
    is a glitch (half +GLITCH on one coordinate, half NaN); ``shift`` [m], shape (3,): a
    drift added to every measurement (change it with :attr:`shift` between calls).
    :meth:`reseed` restarts the noise; ``calls`` and ``lost`` count fk calls and NaNs given.
    The wrapped arm's reach is the real arm's plus ``margin`` [m] (the experiment gives the
    drift: a drifted arm's tips move by it). The noise needs no margin: under sensor_noise the
    solver allows 6 sigma beyond the reach at the rest pose, and looks again at a tip beyond
    that (a glitch)."""

    def __init__(self, robot: Robot, sigma: float, *, seed: int = 0, glitch: float = 0.0, shift=None,
                 margin: float = 0.0):
        if not (np.isfinite(sigma) and sigma >= 0.0):
            raise ValueError(f"sigma must be a finite number >= 0, got {sigma}")
        if not 0.0 <= glitch < 1.0:
            raise ValueError(f"glitch must be in [0, 1), got {glitch}")
        if not (np.isfinite(margin) and margin >= 0.0):
            raise ValueError(f"margin must be a finite number >= 0, got {margin}")
        self.true = robot
        self.sigma, self.glitch = float(sigma), float(glitch)
        self.reseed(seed)
        self.shift = np.zeros(3) if shift is None else np.asarray(shift, dtype=float)
        self.dims = 2 if robot.is_planar else 3
        self.robot = Robot.from_function(self._fk, robot.lower, robot.upper, rest=robot.rest,
                                         names=robot.joint_names, origin=robot.origin, reach=robot.reach + margin,
                                         dims=self.dims, name=f"noisy {robot.name}")
        locked = [robot.joint_names[j] for j in range(robot.n_joints) if j not in set(robot.active_joints)]
        if locked:  # the real arm's locks (the Baxter's left_w2)
            self.robot = self.robot.with_locked(locked)

    def reseed(self, seed) -> None:
        """Restarts the noise from `seed` (an int or a sequence of ints) and the counters at 0."""
        self.rng = np.random.default_rng(seed)
        self.calls = self.lost = 0

    def _fk(self, q: np.ndarray) -> np.ndarray:
        self.calls += 1
        p = np.asarray(self.true.fk(q), dtype=float) + self.shift
        p[: self.dims] += self.rng.normal(0.0, self.sigma, self.dims) if self.sigma > 0.0 else 0.0
        if self.glitch > 0.0 and self.rng.random() < self.glitch:
            if self.rng.random() < 0.5:
                p[0] = np.nan
                self.lost += 1
            else:
                p[int(self.rng.integers(self.dims))] += GLITCH
        return p[: self.dims]

    def true_error(self, q, target) -> float:
        """[m] the noise-free distance of pose q's tip (with the drift) from target."""
        p = np.asarray(self.true.fk(q), dtype=float) + self.shift
        t = np.asarray(target, dtype=float)
        return float(np.linalg.norm(p[: self.dims] - t[: self.dims]))


# --------------------------------------------------------------------------- the units of work

_ARMS: dict = {}


def _setup(robot: dict, config: dict) -> tuple[NoisyArm, Solver | None]:
    """The noisy arm of a row (and ours' solver on it), built once per process and config."""
    key = json.dumps([robot, config], sort_keys=True)
    if key not in _ARMS:
        if len(_ARMS) > 64:
            _ARMS.clear()
        arm = NoisyArm(robot_from_spec(robot), config["sigma"], glitch=config["glitch"],
                       margin=config["shift"])
        solver = Solver(arm.robot, config_from_dict(config["settings"])) if config["solver"] == "ours" else None
        _ARMS[key] = (arm, solver)
    return _ARMS[key]


def _fields(arm: NoisyArm, target, r, status: str, reason: str) -> dict:
    return {"status": status, "reported_reached": bool(r.reached), "true_error": arm.true_error(r.q, target),
            "reported_error": float(r.error), "error_sd": float(r.error_sd),
            "observations_of_final": int(r.observations_of_final), "fk_evaluations": int(r.fk_evaluations),
            "lost_measurements": int(arm.lost), "joint_travel": float(r.joint_travel), "reason": reason,
            "q": [float(v) for v in np.asarray(r.q)]}


def _ours(arm: NoisyArm, solver: Solver, target, seed: int) -> dict:
    r = solver.solve(np.asarray(target, dtype=float), seed=seed)
    return _fields(arm, target, r, r.status.name, r.reason)


def _peer(arm: NoisyArm, config: Mapping, target, seed: int) -> dict:
    from ..peers import PEERS

    with np.errstate(over="ignore"):  # cmaes' step-size update may overflow where the search stalls
        r = PEERS[config["solver"]](arm.robot, np.asarray(target, dtype=float), config["radius"], seed=seed,
                                    max_evaluations=config["max_evaluations"], sensor_noise=config["sigma"])
    return _fields(arm, target, r, "reached" if r.reached else "not_reached", "")


def _drift(arm: NoisyArm, config: Mapping, targets: list, seed: int) -> list[dict]:
    """Ours on a sequence: learnt once on the arm as it is, then solved again after the tip shifts
    by config["shift"] [m] in x; the rows are the second pass (each target's own samples)."""
    solver = Solver(arm.robot, config_from_dict(config["settings"]))  # a fresh experience per sequence
    t = np.asarray(targets, dtype=float)
    arm.shift = np.zeros(3)
    solver.solve_sequence(t, seed=seed)
    arm.shift = np.array([config["shift"], 0.0, 0.0])
    try:
        return [_fields(arm, t[i], r, r.status.name, r.reason)  # no glitches here: lost stays 0
                for i, r in enumerate(solver.solve_sequence(t, seed=seed))]
    finally:
        arm.shift = np.zeros(3)


def solve_rows(robot: dict, config: dict, targets: list, seed: int, threads: int = 1,
               history: bool = False) -> list[dict]:
    """The unit of work of a batch (a Ray task runs exactly this): targets[i] [m] on the noisy
    arm of the real arm `robot` and config["sigma"], ["glitch"], by config["solver"], the arm's
    noise and the solver seeded by seed + i; a drift block (config["shift"] > 0) is one
    sequence. One dict of :data:`FIELDS` per target; `threads` and `history` are unused."""
    del threads, history
    arm, solver = _setup(robot, config)
    if config["shift"] > 0.0:
        arm.reseed([int(seed), 18])
        return _drift(arm, config, targets, int(seed))
    out = []
    for i, t in enumerate(targets):
        arm.reseed([int(seed) + i, 18])  # the noise of target i, whatever the batch
        out.append(_ours(arm, solver, t, int(seed) + i) if solver is not None else _peer(arm, config, t, int(seed) + i))
    return out


# --------------------------------------------------------------------------- tasks and statistics


def _configs(real: Robot, case: str, solvers: Sequence[str]) -> dict[str, dict]:
    """The row config of each solver in a case: the noise, the goal and the solver's settings."""
    sigma, glitch, radius, shift = CASES[case]
    noise = {"sigma": sigma, "glitch": glitch, "shift": shift, "radius": radius}
    ours = SolverConfig.for_robot(NoisyArm(real, 0.0).robot).replace(target_radius=radius, sensor_noise=sigma)
    out = {}
    for s in solvers:
        if shift > 0.0 and s != "ours":
            continue  # the peers' memory variant takes no noise model: drift is ours only
        extra = {"settings": config_dict(ours)} if s == "ours" else {"max_evaluations": BUDGET}
        out[s] = {"solver": s, **noise, **extra}
    return out


def _blocks(name: str, arm: str, cases: Sequence[str], solvers: Sequence[str], n: int, cmaes_n: int, drift_n: int,
            seed: int) -> list[TaskBlock]:
    spec = robot_spec(ARMS[arm])
    real = robot_from_spec(spec)
    targets = random_reachable(real, max(n, drift_n), seed=seed)
    if real.is_planar:
        targets = targets[:, :2]
    blocks = []
    for case in cases:
        sigma, glitch, radius, shift = CASES[case]
        for s, cfg in _configs(real, case, solvers).items():
            k = drift_n if shift > 0.0 else min(n, cmaes_n) if s == "cmaes" else n
            labels = {"arm": arm, "case": case, "sigma": sigma, "glitch": glitch, "radius": radius, "drift": shift,
                      "solver": s}
            blocks.append(TaskBlock(name, spec, cfg, targets[:k], 1, seed, labels, ROWS, solve_rows,
                                    sequence=shift > 0.0))
    return blocks


class _Cells:
    """Per (arm, case, solver), row by row: the numbers of the summary."""

    def __init__(self) -> None:
        self.cells: dict[tuple, dict] = {}

    def add(self, r: Mapping) -> None:
        c = self.cells.setdefault((r["arm"], r["case"], r["solver"]), {
            "labels": {k: r[k] for k in ("arm", "case", "sigma", "glitch", "radius", "drift", "solver")},
            "reached": [], "true": [], "fk": []})
        c["reached"].append(bool(r["reported_reached"]))
        c["true"].append(float(r["true_error"]))
        c["fk"].append(int(r["fk_evaluations"]))

    def result(self) -> list[dict]:
        out = []
        for c in self.cells.values():
            reached, true, fk = np.array(c["reached"]), np.array(c["true"]), np.array(c["fk"])
            radius = c["labels"]["radius"]
            out.append({**c["labels"], "n": len(true), "reported_reached": int(reached.sum()),
                        "truly_within": int(np.sum(true <= radius)),
                        "false_reached": int(np.sum(reached & (true > radius))),
                        "unobserved_reached": int(np.sum(reached & (fk == 0))),
                        "true_median_mm": float(1e3 * np.median(true)), "true_max_mm": float(1e3 * true.max()),
                        "median_samples": float(np.median(fk))})
        return out


def checks(cells: Sequence[Mapping]) -> dict[tuple, str]:
    """The issue's acceptance check of each cell, by (arm, case, solver): "pass", "FAIL" (with
    the samples' ratio to the same solver's noise-free median at 0.5 mm), or "" (no check)."""
    free = {(c["arm"], c["solver"]): c["median_samples"] for c in cells if c["case"] == "sigma_0"}
    out = {}
    for c in cells:
        within, false = c["truly_within"] / c["n"], c["false_reached"] / c["n"]
        text = ""
        if c["case"] == "sigma_0.5":
            ratio = c["median_samples"] / max(free.get((c["arm"], c["solver"]), 1.0), 1.0)
            ok = within >= 0.97 and false <= 0.01 and ratio <= 3.0
            text = f"{'pass' if ok else 'FAIL'} (samples x{ratio:.1f})"
        elif c["case"] == "sigma_1":
            text = "pass" if within >= 0.90 and false <= 0.01 else "FAIL"
        elif c["case"] == "glitch":
            text = "pass" if within >= 0.97 and false <= 0.01 else "FAIL"
        elif c["case"] == "goal_0.1":
            text = "pass" if false <= 0.01 else "FAIL"
        elif c["case"] == "drift":
            text = "pass" if c["unobserved_reached"] == 0 and c["false_reached"] == 0 else "FAIL"
        out[(c["arm"], c["case"], c["solver"])] = text
    return out


# --------------------------------------------------------------------------- the experiment


def _check_names(what: str, given: Sequence[str], known) -> list[str]:
    given = list(given)
    unknown = [g for g in given if g not in known]
    if unknown or not given:
        raise ValueError(f"{what}: unknown {what[:-1]} {unknown[0]!r}; known: {', '.join(known)}" if unknown else
                         f"{what}: none given; known: {', '.join(known)}")
    return given


def noise_experiment(arms: Sequence[str] = tuple(ARMS), *, cases: Sequence[str] = tuple(CASES),
                     solvers: Sequence[str] = SOLVERS, n: int = FULL["n"], cmaes_n: int = FULL["cmaes_n"],
                     drift_n: int = FULL["drift_n"], seed: int = 0, name: str = "noise",
                     options: RunOptions | None = None, **run) -> ExperimentResult:
    """Every solver of `solvers` in every case of `cases` (:data:`CASES`) on `n` random reachable
    targets per arm of `arms` (CMA-ES on the first `cmaes_n`; the drift sequence: the first
    `drift_n`, ours only); `seed`: of the targets and of target i's solve and noise (seed + i);
    `run`: the fields of :class:`RunOptions`, or `options`. ValueError naming a bad argument."""
    opts = RunOptions.build(options, run, "noise_experiment")
    arms, cases = _check_names("arms", arms, ARMS), _check_names("cases", cases, CASES)
    solvers = _check_names("solvers", solvers, SOLVERS)
    for key, value in (("n", n), ("cmaes_n", cmaes_n), ("drift_n", drift_n)):
        if int(value) < 1:
            raise ValueError(f"{key} must be >= 1, got {value}")
    missing = missing_extra(solvers, noisy=True)  # Broyden too: the rule's quantiles are scipy's
    if missing:
        raise ValueError(f"solvers: {missing[0]} needs the peers extra: pip install 'marl_ik_cpp[peers]'")
    blocks = [b for a in arms for b in _blocks(name, a, cases, solvers, n, cmaes_n, drift_n, seed)]
    cells = _Cells()
    execution = Execution(TaskList(blocks, ROWS), opts, name, "noise", history=False)
    execution.run(cells.add)
    out = cells.result()
    summary = {"arms": {a: ARMS[a] for a in arms}, "cases": {c: list(CASES[c]) for c in cases},
               "solvers": list(solvers), "n": n, "cmaes_n": min(n, cmaes_n), "drift_n": drift_n,
               "budget": BUDGET, "glitch_size": GLITCH, "seed": seed, "cells": out,
               "checks": [{"arm": a, "case": c, "solver": s, "check": v} for (a, c, s), v in checks(out).items()]}
    return execution.finish(ExperimentResult(name, "noise", None, summary))


def summary_lines(r: ExperimentResult) -> list[str]:
    """A line per (arm, case, solver): truly within, false reached, median samples, the check."""
    check = {(c["arm"], c["case"], c["solver"]): c["check"] for c in r.summary["checks"]}
    return [f"{r.name} {c['arm']} {c['case']} {c['solver']}: reported reached {c['reported_reached']}/{c['n']}, "
            f"truly within {c['truly_within']}, false reached {c['false_reached']}, true error median "
            f"{c['true_median_mm']:.2f} mm, median samples {c['median_samples']:g}"
            + (f"  [{check[(c['arm'], c['case'], c['solver'])]}]" if check[(c['arm'], c['case'], c['solver'])]
               else "")
            for c in r.summary["cells"]]


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    p.add_argument("--quick", action="store_true",
                   help=f"{QUICK['n']} targets per arm, CMA-ES on {QUICK['cmaes_n']}, a drift sequence of "
                        f"{QUICK['drift_n']} (a minute or two)")
    p.add_argument("--n", type=positive_int, default=None, help=f"targets per arm (default {FULL['n']})")
    p.add_argument("--cmaes-n", type=positive_int, default=None,
                   help=f"CMA-ES on the first N targets (default {FULL['cmaes_n']})")
    p.add_argument("--drift-n", type=positive_int, default=None,
                   help=f"targets of the drift sequence (default {FULL['drift_n']})")
    p.add_argument("--arms", type=comma_list(str), default=None, help=f"comma-separated of {', '.join(ARMS)}")
    p.add_argument("--cases", type=comma_list(str), default=None, help=f"comma-separated of {', '.join(CASES)}")
    p.add_argument("--solvers", type=comma_list(str), default=None,
                   help=f"comma-separated of {', '.join(SOLVERS)} (default: all)")
    p.add_argument("--name", default="noise", help="base name of the output files")


def _command(args, cli) -> ExperimentResult:
    size = QUICK if args.quick else FULL
    kw = {k: getattr(args, k) if getattr(args, k) is not None else size[k] for k in ("n", "cmaes_n", "drift_n")}
    given = {"arms": args.arms, "cases": args.cases, "solvers": args.solvers}
    for flag, value in given.items():
        if value is not None and not value:
            cli.error(f"--{flag}: none given")
    try:
        return noise_experiment(args.arms or tuple(ARMS), cases=args.cases or tuple(CASES),
                                solvers=args.solvers or SOLVERS, seed=args.seed, name=args.name,
                                options=cli.options, **kw)
    except ValueError as e:
        text = str(e)
        flag = next((f for f in ("arms", "cases", "solvers") if text.startswith(f + ":")), None)
        cli.error(f"--{text}" if flag else text)


def _lines(r: ExperimentResult, args) -> list[str]:
    return summary_lines(r) + [wrote_line(r)]


def _reproduce(plan: Plan) -> ExperimentResult:
    solvers = [s for s in SOLVERS if s not in missing_extra(SOLVERS, noisy=True)]
    r = noise_experiment(solvers=solvers, seed=plan.seed, options=plan.options, **(QUICK if plan.quick else REPRODUCE))
    for line in summary_lines(r):
        plan.say(line)
    plan.say(f"{r.name}: {r.solves} solves  [{r.wall_time:.1f} s]{resumed_note(r)}")
    return r


EXPERIMENT = register(Experiment(
    name="noise",
    kind="noise",
    rows=ROWS,
    section="noise",
    figures=(Figure("error", "noise"),),
    commands=(Command("noise", "real sensing (issue 18): noisy, glitching and drifting tip measurements; ours "
                      "against Broyden and CMA-ES under the same noise and stopping rule", _arguments, _command,
                      _lines),),
    steps=(Step("noise", _reproduce, order=120),),
    order=70,
))
