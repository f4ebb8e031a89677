"""Table 2: an ablation (``experiment ablation``), the same goals and seeds under config variants.

By default the variants are the reward-guided mechanism on and off (Table 2, Figs. 4-5);
any dict of config overrides per variant name works (``variants=``), e.g.
:data:`BAXTER_CHOICES`, the vague points of the Baxter preset (docs/algorithm.md). The
reproduction runs ``planar_ablation`` (in the full mode with accumulating traces too).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from .._core import SolverConfig
from ..display import fmt
from ..rows import SOLVER_ROWS
from ..specs import config_dict, config_from_dict, spec_and_config
from .arguments import positive_int
from .registry import Command, Experiment, Figure, Plan, Step, register
from .run import Execution, ExperimentResult, RunOptions, goal_targets, resumed_note, summary_line, wrote_line
from .stats import BudgetCurve, Series, Summary
from .tasks import TaskBlock, TaskList

__all__ = ["AblationResult", "BAXTER_CHOICES", "BUDGETS", "DEFAULT_VARIANTS", "EXPERIMENT", "ablation"]

DEFAULT_VARIANTS = {"reward_guided": {"reward_guided": True}, "no_reward_guided": {"reward_guided": False}}
#: The paper preset of the Baxter with one vague point read otherwise (docs/algorithm.md, "Choosing the
#: preset's vague points"): python bench/choices.py baxter.
BAXTER_CHOICES = {
    "preset (replacing, asymmetric, estimated ranges)": {},
    "trace_mode=accumulating": {"trace_mode": "accumulating"},
    "offsets=uniform": {"offsets": "uniform"},
    "ranges=given (R 0-1 m, theta 0-46 deg)": {"ranges": "given"},
    "greedy_after=1": {"greedy_after": 1},
    "greedy_after=5": {"greedy_after": 5},
}
BUDGETS = (10, 25, 50, 75, 100, 150, 200, 250, 300)


@dataclass
class AblationResult(ExperimentResult):
    """Table 2: one summary per variant (e.g. with and without the reward-guided mechanism)."""

    variants: dict[str, dict] = field(default_factory=dict)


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
    name: str = "ablation",
    options: RunOptions | None = None,
    **run,
) -> AblationResult:
    """Table 2: each variant (a dict of config overrides; default: reward_guided
    True and False) on the same goals (as :func:`~.model_selection.model_selection`:
    goal_seed defaults to seed + 1) and the same seeds, `runs` times. `run`: the fields
    of :class:`RunOptions`, or `options`.

    Per variant: goals reached in each run, goals reached in every run,
    repeatable (every run reached the same goals), error of the reached, mean
    episodes, the accumulated |reward| per goal (sum over the episodes of
    |sum of the rewards of the episode|, mean over the runs), and the goals
    converged / reached within each episode budget (:func:`~.stats.budget_curve`)."""
    opts = RunOptions.build(options, run, "ablation")
    spec, cfg = spec_and_config(robot, config, base_link, tip_link)
    variants = dict(DEFAULT_VARIANTS if variants is None else variants)
    if not variants:
        raise ValueError("variants must not be empty")
    g = goal_targets(spec, goals, targets, seed + 1 if goal_seed is None else goal_seed)
    blocks = []
    for vname, over in variants.items():
        vcfg = config_dict(config_from_dict({**cfg, **dict(over)}))
        blocks.append(TaskBlock(name, spec, vcfg, g, runs, seed, {"variant": vname}))
    execution = Execution(TaskList(blocks), opts, name, "ablation")
    budgets = [b for b in BUDGETS if b < cfg["episodes"]] + [cfg["episodes"]]
    acc = {vname: _Variant(len(g), runs, budgets) for vname in variants}
    execution.run(lambda r: acc[r["variant"]].add(r))
    out = {vname: acc[vname].result(over, budgets) for vname, over in variants.items()}
    summary = {"robot": spec, "config": cfg, "goals": len(g), "runs": runs, "seed": seed,
               "goal_targets": g.tolist(), "variants": out}
    return execution.finish(AblationResult(name, "ablation", None, summary, variants=out))


# --------------------------------------------------------------------------- the command line


def _arguments(p) -> None:
    p.add_argument("--name", default=None, help="base name of the output files")
    p.add_argument("--goals", type=positive_int, default=20, help="random reachable goals (default 20)")
    p.add_argument("--runs", type=positive_int, default=5, help="seeds per target")


def _command(args, cli) -> AblationResult:
    spec, cfg = cli.robot_and_config()
    return ablation(spec, goals=args.goals, runs=args.runs, config=cfg, seed=args.seed, name=args.name or "ablation",
                    options=cli.options)


def _lines(r: AblationResult, args) -> list[str]:
    return [summary_line(vname, v) + f"; reached per run {v['reached_per_run']}, repeatable {v['repeatable']}, "
            f"median accumulated |reward| {v['accumulated_abs_reward_median']:.3g}"
            for vname, v in r.variants.items()] + [wrote_line(r)]


# --------------------------------------------------------------------------- the reproduction


def _planar(plan: Plan) -> AblationResult:
    variants = dict(DEFAULT_VARIANTS)
    if not plan.quick:  # the paper's accumulating traces too (the preset uses replacing)
        variants["reward_guided_accumulating"] = {"reward_guided": True, "trace_mode": "accumulating"}
        variants["no_reward_guided_accumulating"] = {"reward_guided": False, "trace_mode": "accumulating"}
    a = ablation("planar", goals=20, runs=2 if plan.quick else 5, seed=plan.seed, variants=variants,
                 name="planar_ablation", options=plan.options)
    for vname, v in a.variants.items():
        plan.say(f"planar_ablation {vname}: reached per run {v['reached_per_run']}, converged per run "
                 f"{v['converged_per_run']}, repeatable {v['repeatable']}, mean episodes "
                 f"{fmt(v['episodes_mean'], '.1f')}, median accumulated |reward| "
                 f"{v['accumulated_abs_reward_median']:.3g}")
    plan.say(f"planar_ablation: [{a.wall_time:.1f} s]{resumed_note(a)}")
    return a


PLANAR = Step("planar_ablation", _planar, order=40)

EXPERIMENT = register(Experiment(
    name="ablation",
    kind="ablation",
    rows=SOLVER_ROWS,
    section="paper",
    figures=(Figure("accumulated_reward", "ablation_accumulated_reward"), Figure("policy", "ablation_policy"),
             Figure("budget", "ablation_budget"), Figure("error_histogram", "ablation_error_histogram")),
    commands=(Command("ablation", "Table 2: with and without the reward-guided mechanism", _arguments, _command,
                      _lines, robot=True),),
    steps=(PLANAR,),
    order=40,
))
