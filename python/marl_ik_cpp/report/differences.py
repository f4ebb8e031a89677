"""The report's "What differs, and why": each difference between the paper's numbers and ours,
with its cause, from the paper's result files (:mod:`.paper_docs`)."""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ..display import fmt
from ..rows import example_row
from .paper_docs import Docs, cell, per_run
from .source import Source

__all__ = ["differences"]


def _grid_divergence(grid: Mapping) -> str | None:
    """A sentence on the cells whose solves diverged, with alpha * T."""
    bad = [c for c in grid["summary"]["cells"] if c["statuses"]["diverged"]]
    if not bad:
        return None
    parts = ", ".join(f"T = {c['tilings']}, alpha = {c['alpha']:g} (alpha T = {c['alpha'] * c['tilings']:g}): "
                      f"{c['statuses']['diverged']}/{c['n']}" for c in bad)
    ok = [c for c in grid["summary"]["cells"] if not c["statuses"]["diverged"]]
    top = max(c["alpha"] * c["tilings"] for c in ok) if ok else None
    return (f"solves diverged in {parts}; no solve diverged in any cell with alpha T <= {top:g}. alpha is applied "
            "per active feature (the paper's \"six-tenths of the way across a tile\" is 0.16 x 4 = 0.64), so one "
            "update moves Q(s, a) by alpha T delta, and a step above 2 overshoots by more than it corrects")


def _grid(grid: Mapping) -> list[str]:
    b = grid["summary"]["best"]
    c = cell(grid["summary"], 4, 0.16)
    text = (f"**Grid search: our best cell is T = {b['tilings']}, alpha = {b['alpha']:g}, the paper's T = 4, "
            "alpha = 0.16.** ")
    if c:
        full = [x for x in grid["summary"]["cells"] if x["reached"] == x["n"]]
        eps = [x["episodes_mean"] for x in full if x["episodes_mean"] is not None]
        if eps:
            text += (f"{len(full)} of {len(grid['summary']['cells'])} cells reach every goal, and their mean "
                     f"episodes lie between {min(eps):.1f} and {max(eps):.1f} (T = 4, alpha = 0.16: "
                     f"{fmt(c['episodes_mean'], '.1f')}), so below the divergence limit the choice hardly "
                     "matters and the pick among those cells is within the noise of "
                     f"{grid['summary']['goals']} goals x {grid['summary']['runs']} runs. ")
    d = _grid_divergence(grid)
    if d:
        text += "Above it, " + d + "."
    return [text]


def _sweep(sweep: Mapping, rep: Mapping | None) -> list[str]:
    s = sweep["summary"]
    text = (f"**More workspace points reached ({s['reached']}/{s['n']} reached, {s['converged']} converged, "
            "vs 129 converged).** The paper does not say where its 142 points lie, nor exactly how the "
            "reward-guided mechanism restarts an episode. Our reading (docs/algorithm.md) starts every episode "
            "at the best pose found so far and halves epsilon at every improvement, so each episode goes on "
            "from the closest pose yet instead of from the rest pose. Our spiral also stays 5 cm away from the "
            "centre and the rim, where the paper may have placed points (not measured here).")
    if rep:
        r = rep["summary"]
        text += (f" Over {r['runs']} seeds, {r['reached']}/{r['n']} solves reached and {r['converged']} "
                 "converged.")
    out = [text]
    if s["episodes_mean"] is not None:
        out.append(
            f"**Fewer episodes ({s['episodes_mean']:.1f} on the workspace vs 56 on the paper's 20 goals, 63 in "
            "its example).** Same cause: an episode that starts at the best pose so far needs only the last "
            f"part of the way; after K = {s['config']['greedy_after']} goal hits the next (greedy) episode "
            "converges. The ablation below measures how much of that is the mechanism.")
    if s["error_mm_mean"] is not None:
        out.append(
            f"**Smaller error of the reached ({s['error_mm_mean']:.2f} mm vs 5.9 mm).** Our solve returns the "
            "closest pose it has seen in any episode (docs/algorithm.md), which can only be closer than the "
            "pose of one particular episode; the paper does not say which pose it measures.")
    return out


def _without_mechanism(abl: Mapping, a: Mapping, b: Mapping) -> str:
    """Table 2 without the mechanism: goals, learning time, and where the paper's 9/20 falls."""
    curve = b["budget_curve"]
    budgets, conv = curve["budgets"], curve["converged_mean"]
    ep_ratio = (b["episodes_mean"] / a["episodes_mean"]) if a["episodes_mean"] and b["episodes_mean"] else None
    acc_ratio = b["accumulated_abs_reward_median"] / max(a["accumulated_abs_reward_median"], 1e-9)
    wins_goals = np.mean(a["converged_per_run"]) > np.mean(b["converged_per_run"])
    text = (f"**Table 2 without the mechanism: {per_run(b['reached_per_run'])} reached, "
            f"{per_run(b['converged_per_run'])} converged (paper: 9/20).** ")
    if not wins_goals:
        text += (f"Within the paper's budget of {budgets[-1]} episodes our learner without the mechanism "
                 "converges on as many goals, so here the mechanism does not win on goals reached. ")
    else:
        text += "The mechanism wins on goals reached. "
    text += ("It wins on learning time: "
             + (f"{b['episodes_mean']:.1f} vs {a['episodes_mean']:.1f} mean episodes to convergence "
                f"({ep_ratio:.1f} x), " if ep_ratio else "")
             + f"{b['actions_mean']:.0f} vs {a['actions_mean']:.0f} actions per solve, and {acc_ratio:.1f} x "
             "the median accumulated |reward| per goal (Fig. 4). ")
    lo = [k for k in range(len(budgets)) if conv[k] <= 9]
    hi = [k for k in range(len(budgets)) if conv[k] >= 9]
    if lo and hi:
        k0, k1 = lo[-1], hi[0]
        text += (f"The budget table shows the paper's 9/20 between our counts without the mechanism at "
                 f"{budgets[k0]} episodes ({conv[k0]:.1f}) and at {budgets[k1]} episodes ({conv[k1]:.1f}), "
                 f"where with the mechanism {a['budget_curve']['converged_mean'][k0]:.1f} and "
                 f"{a['budget_curve']['converged_mean'][k1]:.1f} have converged: the paper's count fits a "
                 "variant without the mechanism that learns more slowly than ours or stops earlier. ")
    return text + ("The paper does not say which epsilon schedule its variant without the mechanism used; ours "
                   f"keeps epsilon = {abl['summary']['config']['epsilon']:g} until K goal hits, then is greedy.")


def _ablation(abl: Mapping) -> list[str]:
    out = []
    vs = abl["summary"]["variants"]
    a, b = vs.get("reward_guided"), vs.get("no_reward_guided")
    if a and b:
        acc_ratio = b["accumulated_abs_reward_median"] / max(a["accumulated_abs_reward_median"], 1e-9)
        out.append(_without_mechanism(abl, a, b))
        if b["repeatable"] and abl["summary"]["runs"] >= 2:
            out.append("**Repeatability without the mechanism:** ours reached the same goals in every run "
                       "(paper: not repeatable), since within 300 episodes every goal is reached; how many "
                       "episodes it takes varies from run to run (budget table).")
        out.append(
            f"**Scale of the accumulated reward ({a['accumulated_abs_reward_max']:.3g} largest with, "
            f"{b['accumulated_abs_reward_min']:.3g} smallest without, vs the paper's 5.5e6 and 5.6e7).** The "
            "paper does not give its reward scale; ours is -1 per started millimetre outside the radius. The "
            f"ratio between the variants ({acc_ratio:.1f} x in medians) is what Fig. 4 compares.")
    acc_a, acc_b = vs.get("reward_guided_accumulating"), vs.get("no_reward_guided_accumulating")
    if acc_a and acc_b:
        same = (acc_a["episodes_mean"] is not None and acc_b["episodes_mean"] is not None
                and acc_a["episodes_mean"] < acc_b["episodes_mean"])
        out.append(
            "**Traces.** The package preset uses replacing traces, the paper's eq. 5 accumulating ones "
            f"(docs/algorithm.md). With accumulating traces: with the mechanism {per_run(acc_a['converged_per_run'])} "
            f"converged in {fmt(acc_a['episodes_mean'], '.1f')} episodes, without it "
            f"{per_run(acc_b['converged_per_run'])} in {fmt(acc_b['episodes_mean'], '.1f')}"
            + (": the same ordering as with replacing traces." if same else "."))
    return out


def _baxter(bsweep: Mapping | None, brep: Mapping | None) -> list[str]:
    out = []
    if bsweep:
        s = bsweep["summary"]
        out.append(
            f"**Baxter: {s['reached']}/{s['n']} reached vs 15/150.** Our targets are tips of random in-limit joint "
            "vectors, so each one is reachable; the paper's 150 targets filled a 0.7 m x 1 m x 0.8 m region and may "
            "include points the arm cannot reach. Its tile ranges (theta in [0, 46] deg) do not hold the arm's reach "
            "about the shoulder (docs/algorithm.md): our Baxter preset estimates the ranges from forward kinematics "
            "and uses asymmetric tiling offsets; the rest is Table 3 (T = 4, alpha = 0.16, tiles 30 x 6 x 20, the 9 "
            f"actions). {s['statuses']['not_reached']} targets were not reached in this run.")
    if brep:
        r = brep["summary"]
        out.append(
            f"**Baxter repeatability (not in the paper).** Over {r['runs']} seeds the Baxter reached "
            f"{r['reached_per_run']} targets per run; {r['reached_some_run']}/{r['targets']} were reached in some "
            f"run but only {r['reached_all_runs']} in every run. Unlike the planar arm, whether a Baxter target is "
            "reached depends on the seed, so re-solving a missed target with another seed is a cheap remedy.")
    return out


def _time_notes(sweep: Mapping | None, timings: Mapping) -> list[str]:
    out = []
    ex = timings.get(f"{sweep['experiment']}_example") if sweep else None
    if ex and sweep:
        row = example_row(sweep["rows"])
        per_action = ex["wall_s"] / max(row["actions"], 1)
        out.append(
            f"**Time: {1000 * ex['wall_s']:.1f} ms for {row['actions']} actions ({1e6 * per_action:.1f} us per "
            "action) vs 42.5 s for 5742 (7.4 ms per action).** A C++ core with sparse traces, against an "
            "implementation the paper does not describe.")
    out.append("**Real robot.** The paper also ran its 15 Baxter solutions on the real arm (9 within 8 mm); we have "
               "simulation only.")
    return out


def differences(src: Source, d: Docs) -> list[str]:
    """Every item of "What differs, and why", in the paper's order."""
    return ((_grid(d.grid) if d.grid else []) + (_sweep(d.sweep, d.rep) if d.sweep else [])
            + (_ablation(d.abl) if d.abl else []) + _baxter(d.bsweep, d.brep) + _time_notes(d.sweep, src.timings))
