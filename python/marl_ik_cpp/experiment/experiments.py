"""The paper's experiments, thin over the C++ solver.

Each function returns a result object and, given ``out_dir``, writes
``<out_dir>/<name>.csv`` and ``<out_dir>/<name>.json`` with one row per
(target, run) (see :mod:`.resultfile`). A row holds the robot spec, the full config
dict, the target and the seed, so :func:`rerun_row` can re-solve any row alone and get
it back exactly.

- :func:`model_selection`: Table 1, the T x alpha grid on 20 random goals.
- :func:`workspace_sweep`: the 142 planar workspace points, 150 Baxter targets,
  or any target file.
- :func:`repeatability`: the same targets over 5 seeds.
- :func:`ablation`: with and without the reward-guided mechanism (Table 2).

The statistics are computed row by row (:mod:`.stats`) and the rows go to the files
as they come, so with ``keep_rows=False`` (the command line's choice) an experiment
runs in memory that does not grow with its number of solves; by default the result
also holds every row (``result.rows``).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .._core import SolverConfig
from ..backends import (
    check_run_arguments,
    config_dict,
    config_from_dict,
    result_fields,
    robot_from_spec,
    robot_spec,
    run_tasks,
)
from ..targets import load_targets, planar_workspace, random_reachable
from .output import OutputDir
from .resultfile import ResultFile, parse_value
from .stats import BudgetCurve, Series, Summary
from .tasks import TaskBlock, TaskList

__all__ = [
    "AblationResult",
    "BUDGETS",
    "DEFAULT_VARIANTS",
    "ExperimentResult",
    "ModelSelectionResult",
    "PAPER_ALPHAS",
    "PAPER_TILINGS",
    "RESULT_KEYS",
    "RepeatabilityResult",
    "SweepResult",
    "ablation",
    "default_config",
    "model_selection",
    "repeatability",
    "rerun_row",
    "rows_match",
    "workspace_sweep",
]

PAPER_TILINGS = (2, 4, 8, 16, 32)
PAPER_ALPHAS = (0.25, 0.16, 0.08, 0.05, 0.025)
DEFAULT_VARIANTS = {"reward_guided": {"reward_guided": True}, "no_reward_guided": {"reward_guided": False}}
BUDGETS = (10, 25, 50, 75, 100, 150, 200, 250, 300)

#: Row fields that a re-run must reproduce exactly.
RESULT_KEYS = ("status", "reached", "converged", "error", "episodes", "actions", "fk_evaluations",
               "goal_hits", "accumulated_abs_reward", "q", "position", "history")


def default_config(spec: dict) -> SolverConfig:
    """The default config of a robot spec's robot: ``SolverConfig.for_robot`` (the paper's
    presets for its two arms), as every surface uses when no preset is named."""
    return SolverConfig.for_robot(robot_from_spec(spec))


# --------------------------------------------------------------------------- results


@dataclass
class ExperimentResult:
    """Rows (one per (target, run); None with keep_rows=False), a JSON-able summary, the
    files written, wall time [s] (of this call), how many rows were taken from an earlier
    run (resume=True), and the number of solves."""

    name: str
    kind: str
    rows: list[dict] | None
    summary: dict
    paths: dict[str, str] = field(default_factory=dict)
    wall_time: float = 0.0
    resumed: int = 0
    solves: int = 0


@dataclass
class ModelSelectionResult(ExperimentResult):
    """Table 1: one entry per (tilings, alpha) cell and the best cell."""

    cells: list[dict] = field(default_factory=list)
    best: dict = field(default_factory=dict)


@dataclass
class SweepResult(ExperimentResult):
    """One run over a target set."""

    targets: np.ndarray | None = None


@dataclass
class RepeatabilityResult(ExperimentResult):
    """The same targets over several seeds: per-target reached counts."""

    per_target: list[dict] = field(default_factory=list)
    per_run: list[dict] = field(default_factory=list)


@dataclass
class AblationResult(ExperimentResult):
    """Table 2: one summary per variant (e.g. with and without the reward-guided mechanism)."""

    variants: dict[str, dict] = field(default_factory=dict)


# --------------------------------------------------------------------------- running


@dataclass
class _Run:
    backend: str = "threads"
    threads: int | None = None
    ray_address: str | None = None
    progress: bool | None = None
    out_dir: Any = None
    resume: bool = False
    keep_rows: bool = True


class _Execution:
    """Solves an experiment's tasks: feeds every row, in task order, to `add` (and keeps
    it if opts.keep_rows); with opts.out_dir, the result files are written as the rows
    come (a resumed run first feeds the rows an earlier run left), and the directory
    stays locked until finish(). `work` and `fields`: an experiment's own unit of work and
    result fields (run_tasks, ResultFile); by default the solver's."""

    def __init__(self, tasks: TaskList, opts: _Run, name: str, kind: str, history: bool = True,
                 work: Callable[..., list[dict]] | None = None, fields: Sequence[str] | None = None):
        check_run_arguments(opts.backend, opts.threads, opts.ray_address)
        if opts.out_dir is None and opts.resume:
            raise ValueError("resume=True needs out_dir (the directory of the run to carry on)")
        if not name or os.sep in name or "\n" in name or name in (".", ".."):
            raise ValueError(f"name must be a file name (no path separator), got {name!r}")
        self.tasks, self.opts, self.name, self.kind, self.history = tasks, opts, name, kind, history
        self.work, self.fields = work, fields
        self.rows: list[dict] | None = [] if opts.keep_rows else None
        self.resumed = 0
        self.wall = 0.0
        self._out: OutputDir | None = None
        self._file: ResultFile | None = None

    def run(self, add: Callable[[dict], None]) -> None:
        def take(row: dict) -> None:
            add(row)
            if self.rows is not None:
                self.rows.append(row)

        t0 = time.perf_counter()
        opts = self.opts
        kw: dict[str, Any] = {"backend": opts.backend, "threads": opts.threads, "ray_address": opts.ray_address,
                              "progress": opts.progress, "desc": self.name, "history": self.history,
                              "keep_rows": False, "work": self.work}
        if opts.out_dir is None:
            run_tasks(self.tasks, on_row=lambda i, row: take(row), **kw)
            self.wall = time.perf_counter() - t0
            return
        self._out = OutputDir(opts.out_dir).__enter__()
        try:
            self._out.check(["timings.json"])  # a user's timings.json is refused before anything runs
            extra = {"fields": self.fields} if self.fields is not None else {}
            self._file = ResultFile(self._out, self.name, self.kind, self.tasks, self.history, opts.resume, take,
                                    **extra)
            self.resumed = self._file.done
            if self.resumed < len(self.tasks):
                def write(i: int, row: dict) -> None:
                    self._file.append(row)
                    take(row)

                run_tasks(self.tasks.after(self.resumed), on_row=write, **kw)
        except BaseException:
            self.close()
            raise
        self.wall = time.perf_counter() - t0

    def finish(self, result: ExperimentResult) -> ExperimentResult:
        result.rows, result.wall_time, result.resumed, result.solves = (self.rows, self.wall, self.resumed,
                                                                       len(self.tasks))
        if self._file is None:
            return result
        try:
            result.paths = self._file.finish(result.summary)
            out = self._out
            if self.resumed < len(self.tasks) or not out.has_time(self.name):
                extra = {"resumed_rows": self.resumed} if self.resumed else {}
                out.record_time(self.name, self.wall, solves=len(self.tasks), **extra)
        finally:
            self.close()
        return result

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
        if self._out is not None:
            self._out.__exit__()
            self._out = None


def _targets_for(spec: dict, targets, n: int | None, target_seed: int, default_n_random: int) -> np.ndarray:
    if targets is None:
        if spec.get("kind") == "planar":
            return planar_workspace(n or 142, length=float(spec.get("length", 1.0)))
        return random_reachable(robot_from_spec(spec), n or default_n_random, seed=target_seed)
    if isinstance(targets, (str, os.PathLike)):
        return load_targets(targets)
    t = np.asarray(targets, dtype=float)
    if t.ndim != 2 or t.shape[1] not in (2, 3) or len(t) == 0:
        raise ValueError(f"targets must have shape (N, 2) or (N, 3) with N >= 1, got {t.shape}")
    if t.shape[1] == 2:
        t = np.column_stack([t, np.zeros(len(t))])
    return t


def _goals(spec: dict, goals: int, targets, goal_seed: int) -> np.ndarray:
    if targets is not None:
        return _targets_for(spec, targets, None, goal_seed, goals)
    if goals < 1:
        raise ValueError(f"goals must be >= 1, got {goals}")
    return random_reachable(robot_from_spec(spec), goals, seed=goal_seed)


def _base(robot, config, base_link=None, tip_link=None) -> tuple[dict, dict]:
    spec = robot_spec(robot, base_link=base_link, tip_link=tip_link)
    if config is None:
        config = default_config(spec)
    elif isinstance(config, Mapping):
        config = config_from_dict(config)
    config.validate()
    return spec, config_dict(config)


# --------------------------------------------------------------------------- experiments


def model_selection(
    robot: str | dict = "planar",
    *,
    config: SolverConfig | Mapping | None = None,
    tilings: Sequence[int] = PAPER_TILINGS,
    alphas: Sequence[float] = PAPER_ALPHAS,
    goals: int = 20,
    targets=None,
    runs: int = 1,
    seed: int = 0,
    goal_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "model_selection",
    history: bool = True,
    resume: bool = False,
    keep_rows: bool = True,
) -> ModelSelectionResult:
    """Table 1: every (T, alpha) of the grid on `goals` random reachable goals
    (``random_reachable(robot, goals, seed=goal_seed)``, goal_seed defaults to
    seed + 1), `runs` seeds each, the other fields from `config` (default: the
    robot's paper preset).

    The best cell has the most goals reached, then the most converged, then the
    fewest mean episodes, then the lowest mean error (the paper's two criteria,
    error and episodes, once every goal is reached). history=False leaves the
    per-episode histories out of the rows (the grid's figure does not need them)."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    tilings, alphas = [int(t) for t in tilings], [float(a) for a in alphas]
    if not tilings or not alphas:
        raise ValueError("tilings and alphas must not be empty")
    g = _goals(spec, goals, targets, seed + 1 if goal_seed is None else goal_seed)
    blocks = []
    for t in tilings:
        for a in alphas:
            cell_cfg = config_dict(config_from_dict({**cfg, "tilings": t, "alpha": a}))
            blocks.append(TaskBlock(name, spec, cell_cfg, g, runs, seed, {"tilings": t, "alpha": a}))
    run = _Execution(TaskList(blocks), _Run(backend, threads, ray_address, progress, out_dir, resume, keep_rows),
                     name, "model_selection", history)
    cell_sums = {(t, a): Summary() for t in tilings for a in alphas}
    run.run(lambda r: cell_sums[(r["tilings"], r["alpha"])].add(r))
    cells = [{"tilings": t, "alpha": a, **cell_sums[(t, a)].result()} for t in tilings for a in alphas]

    def rank(c):
        ep = c["episodes_mean"] if c["episodes_mean"] is not None else float("inf")
        err = c["error_mm_mean"] if c["error_mm_mean"] is not None else float("inf")
        return (-c["reached"], -c["converged"], ep, err)

    best = dict(min(cells, key=rank))
    summary = {
        "robot": spec, "config": cfg, "tilings": tilings, "alphas": alphas, "goals": len(g), "runs": runs,
        "seed": seed, "goal_targets": g.tolist(), "cells": cells, "best": best,
        "selection_rule": "most reached, then most converged, then fewest mean episodes, then lowest mean error",
    }
    return run.finish(ModelSelectionResult(name, "model_selection", None, summary, cells=cells, best=best))


def workspace_sweep(
    robot: str | dict = "planar",
    *,
    targets=None,
    n: int | None = None,
    config: SolverConfig | Mapping | None = None,
    seed: int = 0,
    target_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "workspace_sweep",
    resume: bool = False,
    keep_rows: bool = True,
) -> SweepResult:
    """One run over a target set.

    targets: None (a planar arm: ``planar_workspace(n or 142)``, the sunflower
    spiral over the reachable disk; any other robot:
    ``random_reachable(robot, n or 150, seed=target_seed)``, target_seed
    defaulting to seed), an array (N, 2|3) [m], or the path of a target file
    (see :func:`marl_ik_cpp.targets.load_targets`)."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    t = _targets_for(spec, targets, n, seed if target_seed is None else target_seed, 150)
    run = _Execution(TaskList([TaskBlock(name, spec, cfg, t, 1, seed)]),
                     _Run(backend, threads, ray_address, progress, out_dir, resume, keep_rows), name,
                     "workspace_sweep")
    total = Summary()
    run.run(total.add)
    summary = {"robot": spec, "config": cfg, "seed": seed, **total.result()}
    return run.finish(SweepResult(name, "workspace_sweep", None, summary, targets=t))


class _PerTarget:
    """Per target of a repeated run: the runs that reached it / converged, the error of the reached."""

    def __init__(self) -> None:
        self.reached = self.converged = 0
        self.error = Series()

    def add(self, row: Mapping) -> None:
        self.reached += bool(row["reached"])
        self.converged += bool(row["converged"])
        if row["reached"]:
            self.error.add(1000.0 * row["error"])


def repeatability(
    robot: str | dict = "planar",
    *,
    targets=None,
    n: int | None = None,
    runs: int = 5,
    config: SolverConfig | Mapping | None = None,
    seed: int = 0,
    target_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "repeatability",
    resume: bool = False,
    keep_rows: bool = True,
) -> RepeatabilityResult:
    """The targets of :func:`workspace_sweep` over `runs` seeds (run 0 is the sweep
    itself). Reports the targets reached in every run, whether every run reached
    the same set, and the mean +- sd error over all reached rows."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    t = _targets_for(spec, targets, n, seed if target_seed is None else target_seed, 150)
    run = _Execution(TaskList([TaskBlock(name, spec, cfg, t, runs, seed)]),
                     _Run(backend, threads, ray_address, progress, out_dir, resume, keep_rows), name,
                     "repeatability")
    targets_acc = [_PerTarget() for _ in range(len(t))]
    runs_acc = [Summary() for _ in range(runs)]
    total = Summary()

    def add(r: Mapping) -> None:
        targets_acc[r["target_index"]].add(r)
        runs_acc[r["run"]].add(r)
        total.add(r)

    run.run(add)
    per_target = [{"target_index": i, "reached_runs": p.reached, "converged_runs": p.converged,
                   "error_mm_mean": p.error.mean(), "error_mm_sd": p.error.sd()} for i, p in enumerate(targets_acc)]
    per_run = [{"run": k, **s.result()} for k, s in enumerate(runs_acc)]
    summary = {
        "robot": spec, "config": cfg, "seed": seed, "runs": runs, "targets": len(t),
        "reached_all_runs": sum(p["reached_runs"] == runs for p in per_target),
        "reached_some_run": sum(p["reached_runs"] > 0 for p in per_target),
        # every run reached the same set: each target was reached in all runs or in none
        "same_targets_every_run": all(p["reached_runs"] in (0, runs) for p in per_target),
        "reached_per_run": [p["reached"] for p in per_run],
        **total.result(),
    }
    return run.finish(RepeatabilityResult(name, "repeatability", None, summary, per_target=per_target,
                                          per_run=per_run))


class _Variant:
    """The statistics of one ablation variant, row by row."""

    def __init__(self, goals: int, runs: int, budgets: Sequence[int]) -> None:
        self.runs = runs
        self.reached = [[0] * runs for _ in range(goals)]  # per goal: reached in run r (0 or 1)
        self.converged = [[0] * runs for _ in range(goals)]
        self.accumulated = [Series() for _ in range(goals)]
        self.curves = [BudgetCurve(budgets) for _ in range(runs)]
        self.total = Summary()

    def add(self, r: Mapping) -> None:
        i, k = r["target_index"], r["run"]
        self.reached[i][k] = int(bool(r["reached"]))
        self.converged[i][k] = int(bool(r["converged"]))
        self.accumulated[i].add(r["accumulated_abs_reward"])
        self.curves[k].add(r)
        self.total.add(r)

    def result(self, overrides: Mapping, budgets: Sequence[int]) -> dict:
        acc = [s.mean() for s in self.accumulated]
        curves = [c.result() for c in self.curves]

        def mean_over_runs(key: str, k: int) -> float:
            return Series(c[key][k] for c in curves).mean()

        return {
            "overrides": dict(overrides),
            "reached_per_run": [sum(g[k] for g in self.reached) for k in range(self.runs)],
            "converged_per_run": [sum(g[k] for g in self.converged) for k in range(self.runs)],
            "reached_all_runs": sum(all(g) for g in self.reached),
            "converged_all_runs": sum(all(g) for g in self.converged),
            # the same goals in every run: each goal reached in all runs or in none
            "repeatable": all(len(set(g)) == 1 for g in self.reached),
            "repeatable_converged": all(len(set(g)) == 1 for g in self.converged),
            "accumulated_abs_reward_per_goal": acc,
            "accumulated_abs_reward_min": min(acc),
            "accumulated_abs_reward_median": float(np.median(acc)),
            "accumulated_abs_reward_max": max(acc),
            "budget_curve": {"budgets": list(budgets),
                             "converged_mean": [mean_over_runs("converged", k) for k in range(len(budgets))],
                             "reached_goal_mean": [mean_over_runs("reached_goal", k) for k in range(len(budgets))]},
            **self.total.result(),
        }


def ablation(
    robot: str | dict = "planar",
    *,
    goals: int = 20,
    targets=None,
    runs: int = 5,
    variants: Mapping[str, Mapping] | None = None,
    config: SolverConfig | Mapping | None = None,
    seed: int = 0,
    goal_seed: int | None = None,
    base_link: str | None = None,
    tip_link: str | None = None,
    backend: str = "threads",
    threads: int | None = None,
    ray_address: str | None = None,
    progress: bool | None = None,
    out_dir=None,
    name: str = "ablation",
    resume: bool = False,
    keep_rows: bool = True,
) -> AblationResult:
    """Table 2: each variant (a dict of config overrides; default: reward_guided
    True and False) on the same goals (as :func:`model_selection`: goal_seed
    defaults to seed + 1) and the same seeds, `runs` times.

    Per variant: goals reached in each run, goals reached in every run,
    repeatable (every run reached the same goals), error of the reached, mean
    episodes, the accumulated |reward| per goal (sum over the episodes of
    |sum of the rewards of the episode|, mean over the runs), and the goals
    converged / reached within each episode budget (:func:`budget_curve`)."""
    spec, cfg = _base(robot, config, base_link, tip_link)
    variants = dict(DEFAULT_VARIANTS if variants is None else variants)
    if not variants:
        raise ValueError("variants must not be empty")
    g = _goals(spec, goals, targets, seed + 1 if goal_seed is None else goal_seed)
    blocks = []
    for vname, over in variants.items():
        vcfg = config_dict(config_from_dict({**cfg, **dict(over)}))
        blocks.append(TaskBlock(name, spec, vcfg, g, runs, seed, {"variant": vname}))
    run = _Execution(TaskList(blocks), _Run(backend, threads, ray_address, progress, out_dir, resume, keep_rows),
                     name, "ablation")
    budgets = [b for b in BUDGETS if b < cfg["episodes"]] + [cfg["episodes"]]
    acc = {vname: _Variant(len(g), runs, budgets) for vname in variants}
    run.run(lambda r: acc[r["variant"]].add(r))
    out = {vname: acc[vname].result(over, budgets) for vname, over in variants.items()}
    summary = {"robot": spec, "config": cfg, "goals": len(g), "runs": runs, "seed": seed,
               "goal_targets": g.tolist(), "variants": out}
    return run.finish(AblationResult(name, "ablation", None, summary, variants=out))


# --------------------------------------------------------------------------- re-running


def _as_obj(v):
    return parse_value(v) if isinstance(v, str) else v


def rerun_row(row: Mapping) -> dict:
    """Re-solves one row (from the rows of a result, or read from its CSV or JSON)
    with its robot, config, target and seed; returns the new row."""
    robot = _as_obj(row["robot"])
    config = _as_obj(row["config"])
    target = [float(v) for v in _as_obj(row["target"])]
    seed = int(_as_obj(row["seed"]))
    from ..backends import _solver  # the same cached construction the backends use

    res = _solver(robot, config).solve(np.asarray(target), seed=seed)
    out = {k: _as_obj(v) for k, v in row.items() if k not in RESULT_KEYS}
    out.update(result_fields(res))
    return out


def rows_match(a: Mapping, b: Mapping, *, history: bool = True) -> bool:
    """Whether two rows hold the same results (exactly; history too, if both have it)."""
    for k in RESULT_KEYS:
        if k == "history" and (not history or k not in a or k not in b):
            continue
        if _as_obj(a[k]) != _as_obj(b[k]):
            return False
    return True
