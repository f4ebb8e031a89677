"""Table 1: model selection, the T x alpha grid on random goals (``experiment grid``).

One row per (cell, goal, run); the summary has one entry per (tilings, alpha) cell and
the best cell. The reproduction runs it on the planar arm (``planar_grid``) and, in the
full mode, on the Baxter (``baxter_grid``, Table 3's T and alpha).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

from .._core import SolverConfig
from ..display import fmt
from ..rows import SOLVER_ROWS
from ..specs import config_dict, config_from_dict, spec_and_config
from .arguments import float_list, int_list, positive_int
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import Execution, ExperimentResult, RunOptions, goal_targets, resumed_note, summary_line, wrote_line
from .stats import Summary
from .tasks import TaskBlock, TaskList

__all__ = ["EXPERIMENT", "ModelSelectionResult", "PAPER_ALPHAS", "PAPER_TILINGS", "model_selection"]

PAPER_TILINGS = (2, 4, 8, 16, 32)
PAPER_ALPHAS = (0.25, 0.16, 0.08, 0.05, 0.025)


@dataclass
class ModelSelectionResult(ExperimentResult):
    """Table 1: one entry per (tilings, alpha) cell and the best cell."""

    cells: list[dict] = field(default_factory=list)
    best: dict = field(default_factory=dict)


def _rank(c: Mapping) -> tuple:
    ep = c["episodes_mean"] if c["episodes_mean"] is not None else float("inf")
    err = c["error_mm_mean"] if c["error_mm_mean"] is not None else float("inf")
    return (-c["reached"], -c["converged"], ep, err)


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
    name: str = "model_selection",
    history: bool = True,
    options: RunOptions | None = None,
    **run,
) -> ModelSelectionResult:
    """Table 1: every (T, alpha) of the grid on `goals` random reachable goals
    (``random_reachable(robot, goals, seed=goal_seed)``, goal_seed defaults to
    seed + 1), `runs` seeds each, the other fields from `config` (default: the
    robot's paper preset). `run`: the fields of :class:`RunOptions` (backend, threads,
    ray_address, progress, out_dir, resume, keep_rows), or `options`.

    The best cell has the most goals reached, then the most converged, then the
    fewest mean episodes, then the lowest mean error (the paper's two criteria,
    error and episodes, once every goal is reached). history=False leaves the
    per-episode histories out of the rows (the grid's figure does not need them)."""
    opts = RunOptions.build(options, run, "model_selection")
    spec, cfg = spec_and_config(robot, config, base_link, tip_link)
    tilings, alphas = [int(t) for t in tilings], [float(a) for a in alphas]
    if not tilings or not alphas:
        raise ValueError("tilings and alphas must not be empty")
    g = goal_targets(spec, goals, targets, seed + 1 if goal_seed is None else goal_seed)
    blocks = []
    for t in tilings:
        for a in alphas:
            cell_cfg = config_dict(config_from_dict({**cfg, "tilings": t, "alpha": a}))
            blocks.append(TaskBlock(name, spec, cell_cfg, g, runs, seed, {"tilings": t, "alpha": a}))
    execution = Execution(TaskList(blocks), opts, name, "model_selection", history)
    cell_sums = {(t, a): Summary() for t in tilings for a in alphas}
    execution.run(lambda r: cell_sums[(r["tilings"], r["alpha"])].add(r))
    cells = [{"tilings": t, "alpha": a, **cell_sums[(t, a)].result()} for t in tilings for a in alphas]
    best = dict(min(cells, key=_rank))
    summary = {
        "robot": spec, "config": cfg, "tilings": tilings, "alphas": alphas, "goals": len(g), "runs": runs,
        "seed": seed, "goal_targets": g.tolist(), "cells": cells, "best": best,
        "selection_rule": "most reached, then most converged, then fewest mean episodes, then lowest mean error",
    }
    return execution.finish(ModelSelectionResult(name, "model_selection", None, summary, cells=cells, best=best))


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    p.add_argument("--name", default=None, help="base name of the output files")
    p.add_argument("--tilings", type=int_list, default=list(PAPER_TILINGS), help="e.g. 2,4,8,16,32")
    p.add_argument("--alphas", type=float_list, default=list(PAPER_ALPHAS), help="e.g. 0.25,0.16,0.08,0.05,0.025")
    p.add_argument("--goals", type=positive_int, default=20, help="random reachable goals (default 20)")
    p.add_argument("--runs", type=positive_int, default=1, help="seeds per target")


def _command(args, cli) -> ModelSelectionResult:
    spec, cfg = cli.robot_and_config()
    return model_selection(spec, config=cfg, tilings=args.tilings, alphas=args.alphas, goals=args.goals, runs=args.runs,
                           seed=args.seed, name=args.name or "model_selection", options=cli.options)


def _lines(r: ModelSelectionResult, args) -> list[str]:
    b = r.best
    return ([summary_line(f"T={c['tilings']} alpha={c['alpha']:g}", c) for c in r.cells]
            + [f"best: T={b['tilings']} alpha={b['alpha']:g}", wrote_line(r)])


# --------------------------------------------------------------------------- the reproduction


def _planar_grid(plan: Plan) -> ModelSelectionResult:
    runs = 1 if plan.quick else 5
    r = model_selection("planar", goals=20, runs=runs, seed=plan.seed, name="planar_grid", history=False,
                        options=plan.options)
    b = r.best
    plan.say(f"planar_grid: {len(r.cells)} cells x {r.summary['goals']} goals x {runs} run(s); best "
             f"T={b['tilings']} alpha={b['alpha']:g}: reached {b['reached']}/{b['n']}, error "
             f"{fmt(b['error_mm_mean'])} +- {fmt(b['error_mm_sd'])} mm, episodes "
             f"{fmt(b['episodes_mean'], '.1f')}  [{r.wall_time:.1f} s]{resumed_note(r)}")
    return r


def _baxter_grid(plan: Plan) -> ModelSelectionResult:
    g = model_selection("baxter", goals=20, runs=5, seed=plan.seed, name="baxter_grid", history=False,
                        options=plan.options)
    b = g.best
    plan.say(f"baxter_grid: best T={b['tilings']} alpha={b['alpha']:g}: reached {b['reached']}/{b['n']}, "
             f"episodes {fmt(b['episodes_mean'], '.1f')}  [{g.wall_time:.1f} s]{resumed_note(g)}")
    return g


PLANAR = Step("planar_grid", _planar_grid, order=10)
BAXTER = Step("baxter_grid", _baxter_grid, order=50, full_only=True)

EXPERIMENT = register(Experiment(
    name="model_selection",
    kind="model_selection",
    rows=SOLVER_ROWS,
    section="paper",
    figures=(Figure("heatmap", "grid_heatmap"),),
    commands=(Command("grid", "Table 1: grid search over tilings x alpha on random goals", _arguments, _command,
                      _lines, robot=True),),
    steps=(PLANAR, BAXTER),
    order=10,
))
