"""One run over a target set (``experiment sweep``): Fig. 2 (the 142 planar workspace
points), Table 3 (150 random reachable Baxter targets), or any target file.

The reproduction runs ``planar_sweep`` and ``baxter_sweep`` and times one typical solve
of each alone (Fig. 3, Figs. 6-7).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .._core import SolverConfig
from ..rows import SOLVER_ROWS, parse_value
from ..specs import spec_and_config
from .arguments import positive_int
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import Execution, ExperimentResult, RunOptions, experiment_targets, resumed_note, summary_line, wrote_line
from .stats import Summary
from .tasks import TaskBlock, TaskList

__all__ = ["EXPERIMENT", "FIGURES", "SweepResult", "TARGETS_HELP", "workspace_sweep"]


@dataclass
class SweepResult(ExperimentResult):
    """One run over a target set."""

    targets: np.ndarray | None = None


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
    name: str = "workspace_sweep",
    options: RunOptions | None = None,
    **run,
) -> SweepResult:
    """One run over a target set.

    targets: None (a planar arm: ``planar_workspace(n or 142)``, the sunflower
    spiral over the reachable disk; any other robot:
    ``random_reachable(robot, n or 150, seed=target_seed)``, target_seed
    defaulting to seed), an array (N, 2|3) [m], or the path of a target file
    (see :func:`marl_ik_cpp.targets.load_targets`). `run`: the fields of
    :class:`RunOptions` (backend, threads, ray_address, progress, out_dir, resume,
    keep_rows), or `options`."""
    opts = RunOptions.build(options, run, "workspace_sweep")
    spec, cfg = spec_and_config(robot, config, base_link, tip_link)
    t = experiment_targets(spec, targets, n, seed if target_seed is None else target_seed, 150)
    execution = Execution(TaskList([TaskBlock(name, spec, cfg, t, 1, seed)]), opts, name, "workspace_sweep")
    total = Summary()
    execution.run(total.add)
    summary = {"robot": spec, "config": cfg, "seed": seed, **total.result()}
    return execution.finish(SweepResult(name, "workspace_sweep", None, summary, targets=t))


# --------------------------------------------------------------------------- the command line

TARGETS_HELP = ("workspace (planar), random:N, or a file (.csv/.txt/.npy/.json); default: the 142-point workspace "
                "for planar arms, random:150 otherwise")


def _arguments(p) -> None:
    p.add_argument("--name", default=None, help="base name of the output files")
    p.add_argument("--targets", default=None, help=TARGETS_HELP)
    p.add_argument("--n", type=positive_int, default=None, help="number of generated targets")


def _command(args, cli) -> SweepResult:
    spec, cfg = cli.robot_and_config()
    targets = cli.targets(spec)
    return workspace_sweep(spec, targets=targets, n=args.n, config=cfg, seed=args.seed,
                           name=args.name or "workspace_sweep", options=cli.options)


def _lines(r: SweepResult, args) -> list[str]:
    return [summary_line(r.name, r.summary), wrote_line(r)]


# --------------------------------------------------------------------------- the reproduction


def _planar(plan: Plan) -> SweepResult:
    s = workspace_sweep("planar", seed=plan.seed, name="planar_sweep", options=plan.options)
    plan.say(summary_line("planar_sweep", s.summary) + f"  [{s.wall_time:.1f} s]{resumed_note(s)}")
    return s


def _baxter(plan: Plan) -> SweepResult:
    bx = workspace_sweep("baxter", n=50 if plan.quick else 150, seed=plan.seed, name="baxter_sweep",
                         options=plan.options)
    plan.say(summary_line("baxter_sweep", bx.summary) + f"  [{bx.wall_time:.1f} s]{resumed_note(bx)}")
    return bx


def continuum_arm(doc: Mapping) -> bool:
    """Whether a result file's rows are of a continuum arm (its figures show the arm's shapes)."""
    robot = doc["rows"][0]["robot"]
    robot = parse_value(robot) if isinstance(robot, str) else robot
    return isinstance(robot, dict) and robot.get("kind") == "continuum"


#: The figures of a sweep's result file (the continuum experiment's too).
FIGURES = (Figure("workspace", "workspace"), Figure("shapes", "shapes", only_if=continuum_arm),
           Figure("example", "example"), Figure("policy", "policy"),
           Figure("accumulated_reward", "accumulated_reward"), Figure("error_histogram", "error_histogram"))

PLANAR = Step("planar_sweep", _planar, order=20, example=True)
BAXTER = Step("baxter_sweep", _baxter, order=60, example=True)

EXPERIMENT = register(Experiment(
    name="workspace_sweep",
    kind="workspace_sweep",
    rows=SOLVER_ROWS,
    section="paper",
    figures=FIGURES,
    commands=(Command("sweep", "one run over a target set (planar workspace, random reachable, or a file)",
                      _arguments, _command, _lines, robot=True),),
    steps=(PLANAR, BAXTER),
    order=20,
))
