"""The report's Table 2 and Figs. 4-5: the reward-guided mechanism (the reproduction's ablation)."""

from __future__ import annotations

import json
from typing import Mapping

from ..display import fmt, pm
from .paper_docs import PAPER
from .source import Source

__all__ = ["ablation_section"]


def _variants_table(s: Mapping) -> list[str]:
    L = ["| variant | overrides | reached per run | converged per run | reached in all runs | repeatable | "
         "error (reached) | mean episodes | mean actions | accumulated \\|reward\\| per goal: min / median / max |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for name, v in s["variants"].items():
        L.append(f"| {name} | `{json.dumps(v['overrides'])}` | {v['reached_per_run']} | {v['converged_per_run']} | "
                 f"{v['reached_all_runs']}/{s['goals']} | {'yes' if v['repeatable'] else 'no'} | "
                 f"{pm(v['error_mm_mean'], v['error_mm_sd'])} | {fmt(v['episodes_mean'], '.1f')} | "
                 f"{fmt(v['actions_mean'], '.0f')} | {v['accumulated_abs_reward_min']:.3g} / "
                 f"{v['accumulated_abs_reward_median']:.3g} / {v['accumulated_abs_reward_max']:.3g} |")
    return L


def _budgets_table(vs: Mapping) -> list[str]:
    budgets = next(iter(vs.values()))["budget_curve"]["budgets"]
    L = ["| variant | " + " | ".join(f"B = {b}" for b in budgets) + " |", "|---|" + "---|" * len(budgets)]
    for name, v in vs.items():
        L.append(f"| {name} | " + " | ".join(f"{c:.1f}" for c in v["budget_curve"]["converged_mean"]) + " |")
    return L


def _accumulated_table(s: Mapping) -> list[str]:
    vs = s["variants"]
    L = ["| goal | " + " | ".join(vs) + " |", "|---|" + "---|" * len(vs)]
    for i in range(s["goals"]):
        L.append(f"| {i} | " + " | ".join(f"{v['accumulated_abs_reward_per_goal'][i]:.3g}" for v in vs.values())
                 + " |")
    return L


def ablation_section(src: Source, abl: Mapping) -> list[str]:
    """Table 2: the variants, goals converged within each episode budget, the accumulated
    |reward| per goal, and the figures."""
    s, name = abl["summary"], abl["experiment"]
    return (["## Table 2, Figs. 4-5: the reward-guided mechanism", "",
             "Paper (Table 2, 20 random goals): with the mechanism 20 goals reached, repeatable over 5 trials, "
             f"{PAPER['t2_error'][0]}; without it 9 goals, not repeatable, {PAPER['t2_error'][1]}. Fig. 4: the "
             "accumulated |reward| per goal is about ten times smaller with the mechanism; Fig. 5: with it, learning "
             "is concentrated in the first 120 episodes.", "",
             f"Ours: the grid's {s['goals']} goals, {s['runs']} seeds each, identical seeds for every variant; a "
             f"variant changes only the fields shown. [{src.time(name)}]", ""]
            + _variants_table(s)
            + ["", "Goals converged (mean over the runs) within an episode budget. A solve with a smaller budget is "
               "the same solve cut short (same seed, same random stream), so each column is exactly what "
               "`episodes = B` would give:", ""]
            + _budgets_table(s["variants"])
            + ["", "Accumulated |reward| per goal (mean over the runs): sum over the episodes of |sum of the rewards "
               "of the episode|:", ""]
            + _accumulated_table(s)
            + ["", "| paper | ours |", "|---|---|",
               "| Fig. 4: accumulated reward per goal, with (top) and without (bottom), same scale | "
               + src.figure(name, "ablation", "accumulated_reward", "accumulated reward per goal") + " |",
               "| Fig. 5: policy development of the goals learnt, with (top) and without (bottom) | "
               + src.figure(name, "ablation", "policy", "best reward over episodes per goal") + " |",
               "| - (ours: goals converged within a budget) | "
               + src.figure(name, "ablation", "budget", "budget") + " |", ""])
