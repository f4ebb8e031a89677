"""The report's section "paper": the paper's tables and figures beside ours (Table 1, Fig. 2,
Section IV B, Fig. 3, Table 2 (:mod:`.paper_ablation`), Table 3 and Figs. 6-7), its rows of
the summary table, and what differs and why (:mod:`.differences`).

It reads the result files of the reproduction's steps (:mod:`.paper_docs`); the paper's own
numbers are quoted from its text and tables (report/data/paper.json).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ..display import fmt, pm
from ..rows import example_row
from .differences import differences as _differences
from .paper_ablation import ablation_section
from .paper_docs import PAPER, Docs, cell, docs, per_run
from .source import Source, cfg_line

__all__ = ["PAPER", "differences", "lines", "summary_rows"]


def _grid_table(summary: Mapping) -> list[str]:
    alphas, tilings = summary["alphas"], summary["tilings"]
    cells = {(c["tilings"], c["alpha"]): c for c in summary["cells"]}
    out = ["| T \\ alpha | " + " | ".join(f"{a:g}" for a in alphas) + " |",
           "|---|" + "---|" * len(alphas)]
    best = (summary["best"]["tilings"], summary["best"]["alpha"])
    for t in tilings:
        line = [f"**{t}**"]
        for a in alphas:
            c = cells[(t, a)]
            txt = (f"{c['reached']}/{c['n']}, {fmt(c['error_mm_mean'])} ± {fmt(c['error_mm_sd'])} mm, "
                   f"{fmt(c['episodes_mean'], '.1f')} ep")
            if c["statuses"]["diverged"]:
                txt += f", {c['statuses']['diverged']} diverged"
            line.append(f"**{txt}**" if (t, a) == best else txt)
        out.append("| " + " | ".join(line) + " |")
    return out


def _ms(ex: Mapping, spec: str) -> str:
    """The wall time of a timed example [ms], or "-"."""
    return fmt(ex.get("wall_s", None) and 1000 * ex["wall_s"], spec)


# --------------------------------------------------------------------------- the summary table


def _summary_planar(src: Source, d: Docs) -> list[str]:
    L = []
    if d.grid:
        b = d.grid["summary"]["best"]
        c = cell(d.grid["summary"], 4, 0.16)
        L.append(f"| Table 1: best (T, alpha) of the 5 x 5 grid | T = 4, alpha = 0.16 | T = {b['tilings']}, "
                 f"alpha = {b['alpha']:g} (on {d.grid['summary']['goals']} goals x {d.grid['summary']['runs']} runs) |")
        if c:
            L.append(f"| Table 1: 20 goals at T = 4, alpha = 0.16 | {PAPER['grid_goals']} reached, "
                     f"{PAPER['grid_error']}, {PAPER['grid_episodes']} episodes | {c['reached']}/{c['n']} reached "
                     f"({c['converged']} converged), {pm(c['error_mm_mean'], c['error_mm_sd'])}, "
                     f"{fmt(c['episodes_mean'], '.1f')} episodes |")
    if d.sweep:
        s = d.sweep["summary"]
        L.append(f"| Fig. 2: planar workspace, 142 points | {PAPER['sweep_converged']} converged, "
                 f"{PAPER['sweep_error']} | {s['reached']}/{s['n']} reached, {s['converged']} converged, "
                 f"{pm(s['error_mm_mean'], s['error_mm_sd'])}, {fmt(s['episodes_mean'], '.1f')} episodes |")
    if d.rep:
        s = d.rep["summary"]
        L.append(f"| Repeatability, workspace x {s['runs']} runs | {PAPER['repeat']} | reached in all runs "
                 f"{s['reached_all_runs']}/{s['targets']}, same targets every run: "
                 f"{'yes' if s['same_targets_every_run'] else 'no'}, {pm(s['error_mm_mean'], s['error_mm_sd'])} |")
    if d.sweep:
        ex = src.timings.get(f"{d.sweep['experiment']}_example") or {}
        row = example_row(d.sweep["rows"])
        L.append(f"| Fig. 3: one example solve | {PAPER['example']} | {row['episodes']} episodes, {row['actions']} "
                 f"actions, {1000 * row['error']:.1f} mm, {_ms(ex, '.0f')} ms |")
    return L


def _summary_ablation(d: Docs) -> list[str]:
    if not d.abl:
        return []
    L = []
    vs = d.abl["summary"]["variants"]
    for key, label, k in (("reward_guided", "with", 0), ("no_reward_guided", "without", 1)):
        if key in vs:
            v = vs[key]
            L.append(f"| Table 2 {label} the reward-guided mechanism | {PAPER['t2_goals'][k]} goals, repeatable: "
                     f"{PAPER['t2_repeatable'][k]}, {PAPER['t2_error'][k]} | {per_run(v['reached_per_run'])} reached "
                     f"({per_run(v['converged_per_run'])} converged), repeatable: "
                     f"{'yes' if v['repeatable'] else 'no'}, {pm(v['error_mm_mean'], v['error_mm_sd'])}, "
                     f"{fmt(v['episodes_mean'], '.1f')} episodes |")
    if "reward_guided" in vs and "no_reward_guided" in vs:
        a, b2 = vs["reward_guided"], vs["no_reward_guided"]
        L.append(f"| Fig. 4: accumulated reward per goal | {PAPER['t2_reward'][0]} with, {PAPER['t2_reward'][1]} "
                 f"without | with: largest {a['accumulated_abs_reward_max']:.3g}; without: smallest "
                 f"{b2['accumulated_abs_reward_min']:.3g} (medians {a['accumulated_abs_reward_median']:.3g} vs "
                 f"{b2['accumulated_abs_reward_median']:.3g}) |")
    return L


def _summary_baxter(d: Docs) -> list[str]:
    L = []
    if d.bgrid:
        b = d.bgrid["summary"]["best"]
        L.append(f"| Table 3: Baxter best (T, alpha) | T = 4, alpha = 0.16 | T = {b['tilings']}, alpha = "
                 f"{b['alpha']:g} ({b['reached']}/{b['n']} reached, {fmt(b['episodes_mean'], '.1f')} episodes) |")
    if d.bsweep:
        s = d.bsweep["summary"]
        L.append(f"| Table 3: Baxter, {s['n']} targets | {PAPER['baxter_solutions']} solutions, "
                 f"{PAPER['baxter_error']} | {s['reached']}/{s['n']} reached ({100 * s['reached'] / s['n']:.0f} %), "
                 f"{s['converged']} converged, {pm(s['error_mm_mean'], s['error_mm_sd'])} |")
    if d.brep:
        s = d.brep["summary"]
        L.append(f"| Baxter repeatability x {s['runs']} runs | - | reached in all runs "
                 f"{s['reached_all_runs']}/{s['targets']}, in some run {s['reached_some_run']}/{s['targets']}, "
                 f"{pm(s['error_mm_mean'], s['error_mm_sd'])} |")
    return L


def summary_rows(src: Source) -> list[str]:
    """The paper's rows of the report's summary table."""
    d = docs(src)
    return _summary_planar(src, d) + _summary_ablation(d) + _summary_baxter(d)


# --------------------------------------------------------------------------- the sections


def _table1(src: Source, d: Docs) -> list[str]:
    L = []
    if d.grid:
        s = d.grid["summary"]
        L += ["## Table 1: model selection, planar 6-DOF arm", "",
              f"Paper: a grid over T in {{2, 4, 8, 16, 32}} x alpha in {{0.25, 0.16, 0.08, 0.05, 0.025}} on 20 "
              f"random goals chose T = 4, alpha = 0.16: {PAPER['grid_goals']} goals, {PAPER['grid_error']}, "
              f"{PAPER['grid_episodes']} mean episodes. It prints only the chosen cell.", "",
              f"Ours: the same grid on {s['goals']} goals (`random_reachable(planar, 20, seed={s['seed'] + 1})`) x "
              f"{s['runs']} seeds per goal, every other field as the preset: {cfg_line(s['config'])}. Each cell: "
              "reached / solves, error of the reached, mean episodes to convergence. Best cell in bold (rule: "
              f"{s['selection_rule']}). [{src.time(d.grid['experiment'])}]", ""]
        L += _grid_table(s)
        L += ["", src.figure(d.grid["experiment"], "model_selection", "heatmap", "planar grid search"), ""]
    if d.bgrid:
        s = d.bgrid["summary"]
        L += ["### The same grid for the Baxter (Table 3's T and alpha)", "",
              f"Paper: \"a procedure similar to Section III A\" chose T = 4, alpha = 0.16 for the Baxter too. Ours, "
              f"on {s['goals']} random reachable goals x {s['runs']} run: [{src.time(d.bgrid['experiment'])}]", ""]
        L += _grid_table(s)
        L += ["", src.figure(d.bgrid["experiment"], "model_selection", "heatmap", "Baxter grid search"), ""]
    return L


def _fig2(src: Source, d: Docs) -> list[str]:
    if not d.sweep:
        return []
    s, name = d.sweep["summary"], d.sweep["experiment"]
    return ["## Fig. 2 and Section IV A: the planar workspace", "",
            "Paper (Fig. 2): the arm, its rest pose and its targets in the plane; 142 points, 129 converged, "
            f"{PAPER['sweep_error']}. How its points were placed is not said.", "",
            "Ours: 142 points of a sunflower (Vogel) spiral, `marl_ik_cpp.targets.planar_workspace()`: point k has "
            "radius sqrt(a^2 + (k + 0.5)/142 (b^2 - a^2)) with a = 0.05 m, b = 0.95 m and angle k x 137.5 deg "
            "(the golden angle): equal area per point over the reachable disk, leaving out 5 % at the centre and at "
            f"the rim. Config: the preset ({cfg_line(s['config'])}). "
            f"Result: {s['reached']}/{s['n']} reached, {s['converged']} converged, "
            f"{pm(s['error_mm_mean'], s['error_mm_sd'])} (largest {fmt(s['error_mm_max_reached'])} mm), "
            f"{fmt(s['episodes_mean'], '.1f')} ± {fmt(s['episodes_sd'], '.1f')} episodes, "
            f"{fmt(s['actions_mean'], '.0f')} actions per solve. [{src.time(name)}]", "",
            "| paper | ours |", "|---|---|",
            "| Fig. 2: the workspace of the 6-DOF arm with its targets | "
            + src.figure(name, "workspace_sweep", "workspace", "planar workspace, reached and missed") + " |", ""]


def _repeat(src: Source, d: Docs) -> list[str]:
    if not d.rep:
        return []
    s, name = d.rep["summary"], d.rep["experiment"]
    return ["## Section IV B: repeatability", "",
            f"Paper: the workspace test repeated 5 times reached the same targets, {PAPER['repeat'].split(', ')[1]}.",
            "",
            f"Ours: the 142 points x {s['runs']} seeds (run 0 is the sweep above): reached per run "
            f"{s['reached_per_run']}; reached in every run {s['reached_all_runs']}/{s['targets']}, in some run "
            f"{s['reached_some_run']}; same targets every run: {'yes' if s['same_targets_every_run'] else 'no'}; "
            f"{pm(s['error_mm_mean'], s['error_mm_sd'])} over all {s['reached']} reached solves. "
            f"[{src.time(name)}]", "",
            "| paper | ours |", "|---|---|",
            "| - (the paper gives the numbers only) | "
            + src.figure(name, "repeatability", "workspace", "targets by runs reached") + " |",
            "| - | " + src.figure(name, "repeatability", "error_histogram",
                                  "final error histogram, planar workspace x runs") + " |", ""]


def _fig3(src: Source, d: Docs) -> list[str]:
    if not d.sweep:
        return []
    name = d.sweep["experiment"]
    row = example_row(d.sweep["rows"])
    ex = src.timings.get(f"{name}_example") or {}
    return ["## Fig. 3: one solve", "",
            "Paper: an example converges in 63 episodes after 5742 actions, 3.2 mm, in 42.5 s; its best reward rises "
            "step by step (policy development, Fig. 3 centre) and its accumulated reward levels off at convergence "
            "(Fig. 3 bottom).", "",
            f"Ours: the typical solve of the sweep (the converged one with the median episodes), target "
            f"{row['target_index']} at {np.round(row['target'], 3).tolist()} m: {row['episodes']} episodes, "
            f"{row['actions']} actions, {1000 * row['error']:.1f} mm, {_ms(ex, '.1f')} ms alone on one thread "
            f"(re-solved from its row: identical = {ex.get('reproduced', '-')}).", "",
            "| paper | ours |", "|---|---|",
            "| Fig. 3: arm at the solution, policy development, accumulated reward | "
            + src.figure(name, "workspace_sweep", "example", "example solve") + " |",
            "| Fig. 5 style, every workspace point | "
            + src.figure(name, "workspace_sweep", "policy", "best reward per goal") + " |", ""]


def _baxter(src: Source, d: Docs) -> list[str]:
    if not d.bsweep:
        return []
    s, name = d.bsweep["summary"], d.bsweep["experiment"]
    ex = src.timings.get(f"{name}_example") or {}
    row = example_row(d.bsweep["rows"])
    L = ["## Table 3 and Figs. 6-7: the Baxter left arm", "",
         f"Paper: 150 targets in a region of about 0.7 m x 1 m x 0.8 m, 15 solutions found, "
         f"{PAPER['baxter_error']} in simulation (9 of 15 within 8 mm on the real robot); examples took "
         f"{PAPER['baxter_examples']}.", "",
         f"Ours: {s['n']} targets `random_reachable(baxter, {s['n']}, seed={s['seed']})` (the tip at uniform random "
         f"in-limit joint angles, so each target is reachable), config {cfg_line(s['config'])}: "
         f"{s['reached']}/{s['n']} reached ({100 * s['reached'] / s['n']:.0f} %), {s['converged']} converged, "
         f"{pm(s['error_mm_mean'], s['error_mm_sd'])}, {fmt(s['episodes_mean'], '.1f')} episodes, statuses "
         f"{s['statuses']}. [{src.time(name)}] A typical solve (target {row['target_index']}): "
         f"{row['episodes']} episodes, {row['actions']} actions, {_ms(ex, '.0f')} ms.", ""]
    if d.brep:
        s2 = d.brep["summary"]
        L += [f"Repeated over {s2['runs']} seeds: reached per run {s2['reached_per_run']}, in every run "
              f"{s2['reached_all_runs']}/{s2['targets']}, in some run {s2['reached_some_run']}, "
              f"{pm(s2['error_mm_mean'], s2['error_mm_sd'])}. [{src.time(d.brep['experiment'])}]", ""]
    L += ["| paper | ours |", "|---|---|",
          "| Figs. 6-7: the arm at a solution (real and simulated) | "
          + src.figure(name, "workspace_sweep", "example", "Baxter at a solution") + " |",
          "| Table 3: 150 targets, 15 solutions | "
          + src.figure(name, "workspace_sweep", "workspace", "Baxter targets") + " |",
          "| - | " + src.figure(name, "workspace_sweep", "error_histogram", "Baxter error histogram") + " |"]
    if d.brep:
        L.append("| - (ours: repeatability) | "
                 + src.figure(d.brep["experiment"], "repeatability", "workspace", "Baxter targets by runs reached")
                 + " |")
    return L + [""]


def lines(src: Source) -> list[str]:
    """The paper's sections of the report, in the paper's order."""
    d = docs(src)
    return (_table1(src, d) + _fig2(src, d) + _repeat(src, d) + _fig3(src, d)
            + (ablation_section(src, d.abl) if d.abl else []) + _baxter(src, d))


def differences(src: Source) -> list[str]:
    """The items of "What differs, and why" (:mod:`.differences`)."""
    return _differences(src, docs(src))
