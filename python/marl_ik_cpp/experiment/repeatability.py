"""Repeatability (``experiment repeat``): the targets of a sweep over several seeds.

Section IV B of the paper: the workspace test repeated 5 times. The reproduction runs
``planar_repeat`` and, in the full mode, ``baxter_repeat``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from .._core import SolverConfig
from ..rows import SOLVER_ROWS
from ..specs import spec_and_config
from .arguments import positive_int
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import Execution, ExperimentResult, RunOptions, experiment_targets, resumed_note, summary_line, wrote_line
from .stats import Series, Summary
from .sweep import TARGETS_HELP
from .tasks import TaskBlock, TaskList

__all__ = ["EXPERIMENT", "RepeatabilityResult", "repeatability"]


@dataclass
class RepeatabilityResult(ExperimentResult):
    """The same targets over several seeds: per-target reached counts."""

    per_target: list[dict] = field(default_factory=list)
    per_run: list[dict] = field(default_factory=list)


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
    name: str = "repeatability",
    options: RunOptions | None = None,
    **run,
) -> RepeatabilityResult:
    """The targets of :func:`~.sweep.workspace_sweep` over `runs` seeds (run 0 is the sweep
    itself). Reports the targets reached in every run, whether every run reached
    the same set, and the mean +- sd error over all reached rows. `run`: the fields of
    :class:`RunOptions`, or `options`."""
    opts = RunOptions.build(options, run, "repeatability")
    spec, cfg = spec_and_config(robot, config, base_link, tip_link)
    t = experiment_targets(spec, targets, n, seed if target_seed is None else target_seed, 150)
    execution = Execution(TaskList([TaskBlock(name, spec, cfg, t, runs, seed)]), opts, name, "repeatability")
    targets_acc = [_PerTarget() for _ in range(len(t))]
    runs_acc = [Summary() for _ in range(runs)]
    total = Summary()

    def add(r: Mapping) -> None:
        targets_acc[r["target_index"]].add(r)
        runs_acc[r["run"]].add(r)
        total.add(r)

    execution.run(add)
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
    return execution.finish(RepeatabilityResult(name, "repeatability", None, summary, per_target=per_target,
                                                per_run=per_run))


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    p.add_argument("--name", default=None, help="base name of the output files")
    p.add_argument("--targets", default=None, help=TARGETS_HELP)
    p.add_argument("--n", type=positive_int, default=None, help="number of generated targets")
    p.add_argument("--runs", type=positive_int, default=5, help="seeds per target")


def _command(args, cli) -> RepeatabilityResult:
    spec, cfg = cli.robot_and_config()
    targets = cli.targets(spec)
    return repeatability(spec, targets=targets, n=args.n, runs=args.runs, config=cfg, seed=args.seed,
                         name=args.name or "repeatability", options=cli.options)


def _lines(r: RepeatabilityResult, args) -> list[str]:
    return [summary_line(r.name, r.summary),
            f"reached in all {args.runs} runs: {r.summary['reached_all_runs']}/{r.summary['targets']}, "
            f"same targets every run: {r.summary['same_targets_every_run']}", wrote_line(r)]


# --------------------------------------------------------------------------- the reproduction


def _planar(plan: Plan) -> RepeatabilityResult:
    runs = 2 if plan.quick else 5
    p = repeatability("planar", runs=runs, seed=plan.seed, name="planar_repeat", options=plan.options)
    plan.say(summary_line("planar_repeat", p.summary) + f"; reached in all {runs} runs: "
             f"{p.summary['reached_all_runs']}/{p.summary['targets']}  [{p.wall_time:.1f} s]{resumed_note(p)}")
    return p


def _baxter(plan: Plan) -> RepeatabilityResult:
    bp = repeatability("baxter", n=150, runs=5, seed=plan.seed, name="baxter_repeat", options=plan.options)
    plan.say(summary_line("baxter_repeat", bp.summary) + f"; reached in all 5 runs: "
             f"{bp.summary['reached_all_runs']}/150  [{bp.wall_time:.1f} s]{resumed_note(bp)}")
    return bp


PLANAR = Step("planar_repeat", _planar, order=30)
BAXTER = Step("baxter_repeat", _baxter, order=70, full_only=True)

EXPERIMENT = register(Experiment(
    name="repeatability",
    kind="repeatability",
    rows=SOLVER_ROWS,
    section="paper",
    figures=(Figure("workspace", "repeat_workspace"), Figure("error_histogram", "error_histogram")),
    commands=(Command("repeat", "the same targets over several seeds", _arguments, _command, _lines, robot=True),),
    steps=(PLANAR, BAXTER),
    order=30,
))
