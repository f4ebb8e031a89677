"""The figures of an ablation (Table 2): Fig. 4 (accumulated |reward| per goal), Fig. 5 (policy
development), and the goals converged within each episode budget; one panel or line per variant."""

from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np

from .arm import save
from .paper import goal_lines

__all__ = ["plot_ablation_accumulated", "plot_ablation_budget", "plot_ablation_policy"]


def _variant_rows(rows, name, run=0):
    return [r for r in rows if r.get("variant") == name and r.get("run", 0) == run]


def plot_ablation_accumulated(doc: Mapping, path) -> str:
    """Fig. 4: accumulated |reward| over episodes per goal, one panel per variant,
    all panels on the scale of the largest (as the paper scales its top panel)."""
    names = list(doc["summary"]["variants"])
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 3.2 * len(names)), sharex=True, sharey=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        rows = _variant_rows(doc["rows"], name)
        goal_lines(ax, rows, "accumulated_reward", cumulative=True)
        v = doc["summary"]["variants"][name]
        ax.set_title(f"{name}: converged {v['converged_per_run'][0]}/{len(rows)} (run 0), "
                     f"median accumulated |reward| {v['accumulated_abs_reward_median']:.3g}", fontsize=9)
        ax.set_ylabel("accumulated |reward|")
    axes[-1].set_xlabel("episode")
    return save(fig, path)


def plot_ablation_policy(doc: Mapping, path) -> str:
    """Fig. 5: best reward over episodes per goal, one panel per variant (run 0)."""
    names = list(doc["summary"]["variants"])
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 3.2 * len(names)), sharex=True, sharey=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        rows = _variant_rows(doc["rows"], name)
        goal_lines(ax, rows, "best_reward")
        v = doc["summary"]["variants"][name]
        ep = v["episodes_mean"]
        ax.set_title(f"{name}: mean episodes to convergence "
                     f"{ep:.1f}" if ep is not None else f"{name}: none converged", fontsize=9)
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_ylabel("best reward so far")
    axes[-1].set_xlabel("episode")
    return save(fig, path)


def plot_ablation_budget(doc: Mapping, path) -> str:
    """Goals converged (solid) and first reached (dashed) within each episode budget,
    mean over the runs, per variant."""
    fig, ax = plt.subplots(figsize=(7, 4))
    goals = doc["summary"]["goals"]
    for name, v in doc["summary"]["variants"].items():
        c = v["budget_curve"]
        line, = ax.plot(c["budgets"], c["converged_mean"], "-o", ms=4, label=f"{name}: converged")
        ax.plot(c["budgets"], c["reached_goal_mean"], "--", color=line.get_color(), label=f"{name}: goal reached")
    ax.axhline(goals, color="0.5", lw=0.8)
    ax.set_xlabel("episode budget")
    ax.set_ylabel(f"goals (of {goals}), mean over {doc['summary']['runs']} runs")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save(fig, path)
