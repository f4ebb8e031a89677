"""``report.md``: the paper's numbers and figures beside ours, what differs and why.

:func:`write_report` reads only the result files of a directory (the
``<name>.json`` files of :mod:`marl_ik_cpp.experiment`, ``timings.json`` and
the PNGs of :mod:`marl_ik_cpp.plots`), so ``python -m marl_ik_cpp plot DIR``
rewrites it from the files alone. Every number of ours is computed from the
rows; the paper's numbers are quoted from its text and tables (``PAPER``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

import numpy as np

from . import __version__
from .report_miscalibration import miscalibration_section

__all__ = ["PAPER", "build_report", "carryover_section", "continuum_section", "continuum_summary_rows",
           "write_report"]

#: The paper's numbers (Ansari et al., BioRob 2016), as printed.
PAPER = {
    "grid_best": (4, 0.16),
    "grid_goals": "20/20",
    "grid_error": "5.5 ± 1.86 mm",
    "grid_episodes": 56,
    "sweep_converged": "129/142",
    "sweep_error": "5.9 ± 2 mm",
    "repeat": "same targets in 5 repeats, 6.1 ± 1.9 mm",
    "example": "63 episodes, 5742 actions, 3.2 mm, 42.5 s",
    "t2_goals": ("20/20", "9/20"),
    "t2_repeatable": ("yes", "no"),
    "t2_error": ("6.32 ± 1.7 mm", "5.98 ± 2.1 mm"),
    "t2_reward": ("largest accumulated reward ≈ -5.5e6", "smallest accumulated reward ≈ -5.6e7"),
    "baxter_targets": 150,
    "baxter_solutions": "15/150",
    "baxter_error": "6 ± 2.2 mm",
    "baxter_examples": "27 s and 52 s",
}


def _load(src: Path, name: str):
    p = src / f"{name}.json"
    return json.loads(p.read_text()) if p.is_file() else None


def _f(v, spec=".2f", none="-"):
    return none if v is None else format(v, spec)


def _pm(mean, sd, unit=" mm"):
    return "-" if mean is None else f"{mean:.2f} ± {sd:.2f}{unit}"


def _img(src: Path, name: str, alt: str) -> str:
    return f"![{alt}]({name})" if (src / name).is_file() else f"*({name} not drawn)*"


def _t(timings: Mapping, name: str) -> str:
    v = timings.get(name)
    return "-" if not v else f"{v['wall_s']:.1f} s"


def _cfg_line(cfg: Mapping) -> str:
    tiles = "x".join(str(t) for t in cfg["tiles"])
    return (f"T = {cfg['tilings']}, tiles {tiles}, offsets {cfg['offsets']}, ranges {cfg['ranges']}, "
            f"alpha = {cfg['alpha']:g}, epsilon = {cfg['epsilon']:g}, lambda = {cfg['lambda_']:g}, "
            f"gamma = {cfg['gamma']:g}, {cfg['trace_mode']} traces, {len(cfg['actions'])} actions, "
            f"{cfg['episodes']} episodes x {cfg['steps']} steps, radius {1000 * cfg['target_radius']:g} mm, "
            f"reward quantum {1000 * cfg['reward_quantum']:g} mm, K = {cfg['greedy_after']}")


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
            txt = (f"{c['reached']}/{c['n']}, {_f(c['error_mm_mean'])} ± {_f(c['error_mm_sd'])} mm, "
                   f"{_f(c['episodes_mean'], '.1f')} ep")
            if c["statuses"]["diverged"]:
                txt += f", {c['statuses']['diverged']} diverged"
            line.append(f"**{txt}**" if (t, a) == best else txt)
        out.append("| " + " | ".join(line) + " |")
    return out


def _cell(summary: Mapping, t, a):
    for c in summary["cells"]:
        if c["tilings"] == t and c["alpha"] == a:
            return c
    return None


def build_report(results_dir) -> str:
    """The text of report.md for a results directory."""
    src = Path(results_dir)
    tp = src / "timings.json"
    timings = json.loads(tp.read_text()) if tp.is_file() else {}
    grid, sweep, rep = _load(src, "planar_grid"), _load(src, "planar_sweep"), _load(src, "planar_repeat")
    abl, bgrid = _load(src, "planar_ablation"), _load(src, "baxter_grid")
    bsweep, brep = _load(src, "baxter_sweep"), _load(src, "baxter_repeat")
    mode = (timings.get("experiments_total") or {}).get("mode", "?")
    backend = (timings.get("experiments_total") or {}).get("backend", "?")
    threads = (timings.get("experiments_total") or {}).get("threads", "?")
    L: list[str] = []
    w = L.append
    w("# Reproduction of Ansari et al., BioRob 2016")
    w("")
    w("*A Multiagent Reinforcement Learning Approach for Inverse Kinematics of High Dimensional Manipulators "
      "with Precision Positioning*: the paper's numbers beside ours, for every table and figure.")
    w("")
    cmd = "python -m marl_ik_cpp reproduce" + (" --quick" if mode == "quick" else "")
    w(f"Written by `{cmd}` (marl_ik_cpp {__version__}, {mode} mode, backend {backend}, {threads} threads). "
      "Every number of ours is computed from the rows of the result files beside this report "
      "(`<experiment>.csv` and `.json`, one row per (target, run), each with its robot, full config and seed; "
      "`marl_ik_cpp.experiment.rerun_row(row)` re-solves one row alone and gives it back exactly). "
      "`python -m marl_ik_cpp plot DIR` redraws the figures and this report from those files.")
    w("")
    w("Definitions. *Reached*: the closest pose the solve found is within the target radius (8 mm). "
      "*Converged*: a greedy episode (epsilon = 0) reached the goal, the paper's convergence. Errors are the "
      "mean ± sample sd over the reached solves; episodes are the mean over the converged solves.")
    if mode == "quick":
        w("")
        w("**Quick mode**: fewer runs (grid 1 run per cell, repeatability and ablation 2 runs, 50 Baxter targets, "
          "no Baxter grid or repeatability). Run without `--quick` for the full set.")
    w("")

    # ------------------------------------------------------------------ summary table
    w("## Summary")
    w("")
    w("| experiment | paper | ours |")
    w("|---|---|---|")
    if grid:
        b = grid["summary"]["best"]
        c = _cell(grid["summary"], 4, 0.16)
        w(f"| Table 1: best (T, alpha) of the 5 x 5 grid | T = 4, alpha = 0.16 | T = {b['tilings']}, "
          f"alpha = {b['alpha']:g} (on {grid['summary']['goals']} goals x {grid['summary']['runs']} runs) |")
        if c:
            w(f"| Table 1: 20 goals at T = 4, alpha = 0.16 | {PAPER['grid_goals']} reached, {PAPER['grid_error']}, "
              f"{PAPER['grid_episodes']} episodes | {c['reached']}/{c['n']} reached ({c['converged']} converged), "
              f"{_pm(c['error_mm_mean'], c['error_mm_sd'])}, {_f(c['episodes_mean'], '.1f')} episodes |")
    if sweep:
        s = sweep["summary"]
        w(f"| Fig. 2: planar workspace, 142 points | {PAPER['sweep_converged']} converged, {PAPER['sweep_error']} | "
          f"{s['reached']}/{s['n']} reached, {s['converged']} converged, "
          f"{_pm(s['error_mm_mean'], s['error_mm_sd'])}, {_f(s['episodes_mean'], '.1f')} episodes |")
    if rep:
        s = rep["summary"]
        w(f"| Repeatability, workspace x {s['runs']} runs | {PAPER['repeat']} | reached in all runs "
          f"{s['reached_all_runs']}/{s['targets']}, same targets every run: "
          f"{'yes' if s['same_targets_every_run'] else 'no'}, {_pm(s['error_mm_mean'], s['error_mm_sd'])} |")
    if sweep:
        ex = timings.get("planar_sweep_example") or {}
        row = _example(sweep["rows"])
        w(f"| Fig. 3: one example solve | {PAPER['example']} | {row['episodes']} episodes, {row['actions']} actions, "
          f"{1000 * row['error']:.1f} mm, {_f(ex.get('wall_s', None) and 1000 * ex['wall_s'], '.0f')} ms |")
    if abl:
        vs = abl["summary"]["variants"]
        for key, label, k in (("reward_guided", "with", 0), ("no_reward_guided", "without", 1)):
            if key in vs:
                v = vs[key]
                w(f"| Table 2 {label} the reward-guided mechanism | {PAPER['t2_goals'][k]} goals, repeatable: "
                  f"{PAPER['t2_repeatable'][k]}, {PAPER['t2_error'][k]} | {_per_run(v['reached_per_run'])} reached "
                  f"({_per_run(v['converged_per_run'])} converged), repeatable: {'yes' if v['repeatable'] else 'no'}, "
                  f"{_pm(v['error_mm_mean'], v['error_mm_sd'])}, {_f(v['episodes_mean'], '.1f')} episodes |")
        if "reward_guided" in vs and "no_reward_guided" in vs:
            a, b2 = vs["reward_guided"], vs["no_reward_guided"]
            w(f"| Fig. 4: accumulated reward per goal | {PAPER['t2_reward'][0]} with, {PAPER['t2_reward'][1]} "
              f"without | with: largest {a['accumulated_abs_reward_max']:.3g}; without: smallest "
              f"{b2['accumulated_abs_reward_min']:.3g} (medians {a['accumulated_abs_reward_median']:.3g} vs "
              f"{b2['accumulated_abs_reward_median']:.3g}) |")
    if bgrid:
        b = bgrid["summary"]["best"]
        w(f"| Table 3: Baxter best (T, alpha) | T = 4, alpha = 0.16 | T = {b['tilings']}, alpha = {b['alpha']:g} "
          f"({b['reached']}/{b['n']} reached, {_f(b['episodes_mean'], '.1f')} episodes) |")
    if bsweep:
        s = bsweep["summary"]
        w(f"| Table 3: Baxter, {s['n']} targets | {PAPER['baxter_solutions']} solutions, {PAPER['baxter_error']} | "
          f"{s['reached']}/{s['n']} reached ({100 * s['reached'] / s['n']:.0f} %), {s['converged']} converged, "
          f"{_pm(s['error_mm_mean'], s['error_mm_sd'])} |")
    if brep:
        s = brep["summary"]
        w(f"| Baxter repeatability x {s['runs']} runs | - | reached in all runs {s['reached_all_runs']}/{s['targets']}, "
          f"in some run {s['reached_some_run']}/{s['targets']}, {_pm(s['error_mm_mean'], s['error_mm_sd'])} |")
    L.extend(continuum_summary_rows(src))
    tot = timings.get("reproduce_total") or timings.get("experiments_total")
    if tot:
        w(f"| run time of the whole reproduction | - | {tot['wall_s']:.1f} s on {tot.get('threads', '?')} threads "
          f"({tot.get('backend', '?')}) |")
    w("")

    # ------------------------------------------------------------------ Table 1
    if grid:
        s = grid["summary"]
        w("## Table 1: model selection, planar 6-DOF arm")
        w("")
        w(f"Paper: a grid over T in {{2, 4, 8, 16, 32}} x alpha in {{0.25, 0.16, 0.08, 0.05, 0.025}} on 20 random "
          f"goals chose T = 4, alpha = 0.16: {PAPER['grid_goals']} goals, {PAPER['grid_error']}, "
          f"{PAPER['grid_episodes']} mean episodes. It prints only the chosen cell.")
        w("")
        w(f"Ours: the same grid on {s['goals']} goals (`random_reachable(planar, 20, seed={s['seed'] + 1})`) x "
          f"{s['runs']} seeds per goal, every other field as the preset: {_cfg_line(s['config'])}. Each cell: "
          "reached / solves, error of the reached, mean episodes to convergence. Best cell in bold (rule: "
          f"{s['selection_rule']}). [{_t(timings, 'planar_grid')}]")
        w("")
        L.extend(_grid_table(s))
        w("")
        w(_img(src, "planar_grid_heatmap.png", "planar grid search"))
        w("")
    if bgrid:
        s = bgrid["summary"]
        w("### The same grid for the Baxter (Table 3's T and alpha)")
        w("")
        w(f"Paper: \"a procedure similar to Section III A\" chose T = 4, alpha = 0.16 for the Baxter too. Ours, on "
          f"{s['goals']} random reachable goals x {s['runs']} run: [{_t(timings, 'baxter_grid')}]")
        w("")
        L.extend(_grid_table(s))
        w("")
        w(_img(src, "baxter_grid_heatmap.png", "Baxter grid search"))
        w("")

    # ------------------------------------------------------------------ sweep, repeat, example
    if sweep:
        s = sweep["summary"]
        w("## Fig. 2 and Section IV A: the planar workspace")
        w("")
        w("Paper (Fig. 2): the arm, its rest pose and its targets in the plane; 142 points, 129 converged, "
          f"{PAPER['sweep_error']}. How its points were placed is not said.")
        w("")
        w("Ours: 142 points of a sunflower (Vogel) spiral, `marl_ik_cpp.targets.planar_workspace()`: point k has "
          "radius sqrt(a^2 + (k + 0.5)/142 (b^2 - a^2)) with a = 0.05 m, b = 0.95 m and angle k x 137.5 deg "
          "(the golden angle): equal area per point over the reachable disk, leaving out 5 % at the centre and at "
          f"the rim. Config: the preset ({_cfg_line(s['config'])}). "
          f"Result: {s['reached']}/{s['n']} reached, {s['converged']} converged, "
          f"{_pm(s['error_mm_mean'], s['error_mm_sd'])} (largest {_f(s['error_mm_max_reached'])} mm), "
          f"{_f(s['episodes_mean'], '.1f')} ± {_f(s['episodes_sd'], '.1f')} episodes, "
          f"{_f(s['actions_mean'], '.0f')} actions per solve. [{_t(timings, 'planar_sweep')}]")
        w("")
        w("| paper | ours |")
        w("|---|---|")
        w("| Fig. 2: the workspace of the 6-DOF arm with its targets | "
          + _img(src, "planar_sweep_workspace.png", "planar workspace, reached and missed") + " |")
        w("")
    if rep:
        s = rep["summary"]
        w("## Section IV B: repeatability")
        w("")
        w(f"Paper: the workspace test repeated 5 times reached the same targets, {PAPER['repeat'].split(', ')[1]}.")
        w("")
        w(f"Ours: the 142 points x {s['runs']} seeds (run 0 is the sweep above): reached per run "
          f"{s['reached_per_run']}; reached in every run {s['reached_all_runs']}/{s['targets']}, in some run "
          f"{s['reached_some_run']}; same targets every run: {'yes' if s['same_targets_every_run'] else 'no'}; "
          f"{_pm(s['error_mm_mean'], s['error_mm_sd'])} over all {s['reached']} reached solves. "
          f"[{_t(timings, 'planar_repeat')}]")
        w("")
        w("| paper | ours |")
        w("|---|---|")
        w("| - (the paper gives the numbers only) | "
          + _img(src, "planar_repeat_workspace.png", "targets by runs reached") + " |")
        w("| - | " + _img(src, "planar_repeat_error_histogram.png", "final error histogram, planar workspace x runs")
          + " |")
        w("")
    if sweep:
        row = _example(sweep["rows"])
        ex = timings.get("planar_sweep_example") or {}
        w("## Fig. 3: one solve")
        w("")
        w("Paper: an example converges in 63 episodes after 5742 actions, 3.2 mm, in 42.5 s; its best reward rises "
          "step by step (policy development, Fig. 3 centre) and its accumulated reward levels off at convergence "
          "(Fig. 3 bottom).")
        w("")
        w(f"Ours: the typical solve of the sweep (the converged one with the median episodes), target "
          f"{row['target_index']} at {np.round(row['target'], 3).tolist()} m: {row['episodes']} episodes, "
          f"{row['actions']} actions, {1000 * row['error']:.1f} mm, "
          f"{_f(ex.get('wall_s', None) and 1000 * ex['wall_s'], '.1f')} ms alone on one thread "
          f"(re-solved from its row: identical = {ex.get('reproduced', '-')}).")
        w("")
        w("| paper | ours |")
        w("|---|---|")
        w("| Fig. 3: arm at the solution, policy development, accumulated reward | "
          + _img(src, "planar_sweep_example.png", "example solve") + " |")
        w("| Fig. 5 style, every workspace point | " + _img(src, "planar_sweep_policy.png", "best reward per goal")
          + " |")
        w("")

    # ------------------------------------------------------------------ Table 2
    if abl:
        _ablation_section(w, src, abl, timings)

    # ------------------------------------------------------------------ Baxter
    if bsweep:
        s = bsweep["summary"]
        ex = timings.get("baxter_sweep_example") or {}
        row = _example(bsweep["rows"])
        w("## Table 3 and Figs. 6-7: the Baxter left arm")
        w("")
        w(f"Paper: 150 targets in a region of about 0.7 m x 1 m x 0.8 m, 15 solutions found, "
          f"{PAPER['baxter_error']} in simulation (9 of 15 within 8 mm on the real robot); examples took "
          f"{PAPER['baxter_examples']}.")
        w("")
        w(f"Ours: {s['n']} targets `random_reachable(baxter, {s['n']}, seed={s['seed']})` (the tip at uniform random "
          f"in-limit joint angles, so each target is reachable), config {_cfg_line(s['config'])}: "
          f"{s['reached']}/{s['n']} reached ({100 * s['reached'] / s['n']:.0f} %), {s['converged']} converged, "
          f"{_pm(s['error_mm_mean'], s['error_mm_sd'])}, {_f(s['episodes_mean'], '.1f')} episodes, statuses "
          f"{s['statuses']}. [{_t(timings, 'baxter_sweep')}] A typical solve (target {row['target_index']}): "
          f"{row['episodes']} episodes, {row['actions']} actions, "
          f"{_f(ex.get('wall_s', None) and 1000 * ex['wall_s'], '.0f')} ms.")
        w("")
        if brep:
            s2 = brep["summary"]
            w(f"Repeated over {s2['runs']} seeds: reached per run {s2['reached_per_run']}, in every run "
              f"{s2['reached_all_runs']}/{s2['targets']}, in some run {s2['reached_some_run']}, "
              f"{_pm(s2['error_mm_mean'], s2['error_mm_sd'])}. [{_t(timings, 'baxter_repeat')}]")
            w("")
        w("| paper | ours |")
        w("|---|---|")
        w("| Figs. 6-7: the arm at a solution (real and simulated) | "
          + _img(src, "baxter_sweep_example.png", "Baxter at a solution") + " |")
        w("| Table 3: 150 targets, 15 solutions | " + _img(src, "baxter_sweep_workspace.png", "Baxter targets") + " |")
        w("| - | " + _img(src, "baxter_sweep_error_histogram.png", "Baxter error histogram") + " |")
        if brep:
            w("| - (ours: repeatability) | " + _img(src, "baxter_repeat_workspace.png", "Baxter targets by runs reached")
              + " |")
        w("")

    L.extend(continuum_section(src, timings))
    L.extend(carryover_section(src, timings))
    L.extend(miscalibration_section(src, timings))  # why model-free (report_miscalibration.py)

    # ------------------------------------------------------------------ differences
    w("## What differs, and why")
    w("")
    for item in _differences(grid, sweep, rep, abl, bsweep, brep, timings):
        w(f"- {item}")
    w("")
    w("## Run times")
    w("")
    w("| experiment | solves | wall time |")
    w("|---|---|---|")
    for name, v in sorted(timings.items()):
        w(f"| {name} | {v.get('solves', '-')} | {v['wall_s']:.2f} s |")
    w("")
    return "\n".join(L)


def _per_run(counts) -> str:
    if len(set(counts)) == 1:
        return f"{counts[0]}/20" if counts else "-"
    return "/".join(str(c) for c in counts) + " (per run)"


def _example(rows):
    from .rows import example_row

    return example_row(rows)


def _ablation_section(w, src, abl, timings):
    s = abl["summary"]
    vs = s["variants"]
    w("## Table 2, Figs. 4-5: the reward-guided mechanism")
    w("")
    w("Paper (Table 2, 20 random goals): with the mechanism 20 goals reached, repeatable over 5 trials, "
      f"{PAPER['t2_error'][0]}; without it 9 goals, not repeatable, {PAPER['t2_error'][1]}. Fig. 4: the accumulated "
      "|reward| per goal is about ten times smaller with the mechanism; Fig. 5: with it, learning is concentrated "
      "in the first 120 episodes.")
    w("")
    w(f"Ours: the grid's {s['goals']} goals, {s['runs']} seeds each, identical seeds for every variant; a variant "
      f"changes only the fields shown. [{_t(timings, 'planar_ablation')}]")
    w("")
    w("| variant | overrides | reached per run | converged per run | reached in all runs | repeatable | error (reached) "
      "| mean episodes | mean actions | accumulated \\|reward\\| per goal: min / median / max |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for name, v in vs.items():
        w(f"| {name} | `{json.dumps(v['overrides'])}` | {v['reached_per_run']} | {v['converged_per_run']} | "
          f"{v['reached_all_runs']}/{s['goals']} | {'yes' if v['repeatable'] else 'no'} | "
          f"{_pm(v['error_mm_mean'], v['error_mm_sd'])} | {_f(v['episodes_mean'], '.1f')} | "
          f"{_f(v['actions_mean'], '.0f')} | {v['accumulated_abs_reward_min']:.3g} / "
          f"{v['accumulated_abs_reward_median']:.3g} / {v['accumulated_abs_reward_max']:.3g} |")
    w("")
    w("Goals converged (mean over the runs) within an episode budget. A solve with a smaller budget is the same solve "
      "cut short (same seed, same random stream), so each column is exactly what `episodes = B` would give:")
    w("")
    first = next(iter(vs.values()))
    budgets = first["budget_curve"]["budgets"]
    w("| variant | " + " | ".join(f"B = {b}" for b in budgets) + " |")
    w("|---|" + "---|" * len(budgets))
    for name, v in vs.items():
        w(f"| {name} | " + " | ".join(f"{c:.1f}" for c in v["budget_curve"]["converged_mean"]) + " |")
    w("")
    w("Accumulated |reward| per goal (mean over the runs): sum over the episodes of |sum of the rewards of the "
      "episode|:")
    w("")
    w("| goal | " + " | ".join(vs) + " |")
    w("|---|" + "---|" * len(vs))
    for i in range(s["goals"]):
        w(f"| {i} | " + " | ".join(f"{v['accumulated_abs_reward_per_goal'][i]:.3g}" for v in vs.values()) + " |")
    w("")
    w("| paper | ours |")
    w("|---|---|")
    w("| Fig. 4: accumulated reward per goal, with (top) and without (bottom), same scale | "
      + _img(src, "planar_ablation_accumulated_reward.png", "accumulated reward per goal") + " |")
    w("| Fig. 5: policy development of the goals learnt, with (top) and without (bottom) | "
      + _img(src, "planar_ablation_policy.png", "best reward over episodes per goal") + " |")
    w("| - (ours: goals converged within a budget) | " + _img(src, "planar_ablation_budget.png", "budget") + " |")
    w("")


def _grid_divergence(grid) -> str | None:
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


def _differences(grid, sweep, rep, abl, bsweep, brep, timings) -> list[str]:
    out = []
    if grid:
        b = grid["summary"]["best"]
        c = _cell(grid["summary"], 4, 0.16)
        text = (f"**Grid search: our best cell is T = {b['tilings']}, alpha = {b['alpha']:g}, the paper's T = 4, "
                "alpha = 0.16.** ")
        if c:
            full = [x for x in grid["summary"]["cells"] if x["reached"] == x["n"]]
            eps = [x["episodes_mean"] for x in full if x["episodes_mean"] is not None]
            if eps:
                text += (f"{len(full)} of {len(grid['summary']['cells'])} cells reach every goal, and their mean "
                         f"episodes lie between {min(eps):.1f} and {max(eps):.1f} (T = 4, alpha = 0.16: "
                         f"{_f(c['episodes_mean'], '.1f')}), so below the divergence limit the choice hardly "
                         "matters and the pick among those cells is within the noise of "
                         f"{grid['summary']['goals']} goals x {grid['summary']['runs']} runs. ")
        d = _grid_divergence(grid)
        if d:
            text += "Above it, " + d + "."
        out.append(text)
    if sweep:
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
        out.append(text)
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
    if abl:
        vs = abl["summary"]["variants"]
        a, b = vs.get("reward_guided"), vs.get("no_reward_guided")
        if a and b:
            curve = b["budget_curve"]
            budgets, conv = curve["budgets"], curve["converged_mean"]
            ep_ratio = (b["episodes_mean"] / a["episodes_mean"]) if a["episodes_mean"] and b["episodes_mean"] else None
            acc_ratio = b["accumulated_abs_reward_median"] / max(a["accumulated_abs_reward_median"], 1e-9)
            wins_goals = np.mean(a["converged_per_run"]) > np.mean(b["converged_per_run"])
            text = (f"**Table 2 without the mechanism: {_per_run(b['reached_per_run'])} reached, "
                    f"{_per_run(b['converged_per_run'])} converged (paper: 9/20).** ")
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
            text += ("The paper does not say which epsilon schedule its variant without the mechanism used; ours "
                     f"keeps epsilon = {abl['summary']['config']['epsilon']:g} until K goal hits, then is greedy.")
            out.append(text)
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
                f"(docs/algorithm.md). With accumulating traces: with the mechanism {_per_run(acc_a['converged_per_run'])} "
                f"converged in {_f(acc_a['episodes_mean'], '.1f')} episodes, without it "
                f"{_per_run(acc_b['converged_per_run'])} in {_f(acc_b['episodes_mean'], '.1f')}"
                + (": the same ordering as with replacing traces." if same else "."))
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
    return out + _time_notes(sweep, timings)


def _time_notes(sweep, timings) -> list[str]:
    out = []
    ex = timings.get("planar_sweep_example")
    if ex and sweep:
        row = _example(sweep["rows"])
        per_action = ex["wall_s"] / max(row["actions"], 1)
        out.append(
            f"**Time: {1000 * ex['wall_s']:.1f} ms for {row['actions']} actions ({1e6 * per_action:.1f} us per "
            "action) vs 42.5 s for 5742 (7.4 ms per action).** A C++ core with sparse traces, against an "
            "implementation the paper does not describe.")
    out.append("**Real robot.** The paper also ran its 15 Baxter solutions on the real arm (9 within 8 mm); we have "
               "simulation only.")
    return out


# --------------------------------------------------------------------------- continuum arms (beyond the paper)

#: What the presets of marl_ik_cpp.continuum are, for the report.
_CONTINUUM_TEXT = {
    "stiff_flop": "STIFF-FLOP-like arm: 3 modules of 50 mm, each bent by 3 chamber lengths at 10 mm from its axis, "
                  "lengths in 40-60 mm (9 agents; lengths in metres)",
    "3x40": "3 sections of 40 mm, each bent by theta in [0, pi/2] in the plane at phi in [-pi, pi] (6 agents)",
}


def _continuum_docs(src: Path) -> list[tuple[str, dict]]:
    from .experiment.continuum import CONTINUUM_ARMS, continuum_name

    return [(preset, doc) for preset in CONTINUUM_ARMS if (doc := _load(src, continuum_name(preset)))]


def continuum_summary_rows(src) -> list[str]:
    """Rows of the summary table for the continuum sweeps found in `src` (none: no rows)."""
    out = []
    for preset, doc in _continuum_docs(Path(src)):
        s = doc["summary"]
        out.append(f"| (ours) continuum arm {preset}, {s['n']} random reachable targets | - | {s['reached']}/{s['n']} "
                   f"reached ({100 * s['reached'] / s['n']:.1f} %), {s['converged']} converged, "
                   f"{_pm(s['error_mm_mean'], s['error_mm_sd'])}, {_f(s['episodes_mean'], '.1f')} episodes |")
    return out


def continuum_section(src, timings: Mapping) -> list[str]:
    """The report's section on the continuum sweeps in `src` (marl_ik_cpp.continuum): a
    reaching table, the workspace with the arm's shapes, a typical solve. [] if none ran."""
    src = Path(src)
    docs = _continuum_docs(src)
    if not docs:
        return []
    L = ["## Beyond the paper: constant-curvature continuum arms", "",
         "The paper's case for a model-free learner is the arm without a good model. These arms are "
         "constant-curvature continuum arms (Webster & Jones 2010, twist-free sections; docs/arms.md), solved with "
         "`SolverConfig.for_robot(arm)`: Table 3's learner and tiles, the ranges estimated, and the action set "
         "scaled to the actuators (largest increment 0.175 / pi of the narrowest actuator range). Targets: "
         "`random_reachable(arm, n, seed)`, the tips at uniform random actuator values within the limits, so every "
         "target is reachable; goal radius 8 mm, position only, as in the paper.", "",
         "| arm | actuators | targets | reached | converged | error (reached) | mean episodes | mean actions | "
         "typical solve |", "|---|---|---|---|---|---|---|---|---|"]
    from .experiment.continuum import continuum_name

    for preset, doc in docs:
        s = doc["summary"]
        row = _example(doc["rows"])
        ex = timings.get(f"{continuum_name(preset)}_example") or {}
        typical = (f"{row['episodes']} episodes, {row['actions']} actions, {1000 * row['error']:.1f} mm, "
                   f"{_f(ex.get('wall_s', None) and 1000 * ex['wall_s'], '.1f')} ms")
        L.append(f"| {preset} | {_CONTINUUM_TEXT.get(preset, '-')} | {s['n']} | {s['reached']} "
                 f"({100 * s['reached'] / s['n']:.1f} %) | {s['converged']} | {_pm(s['error_mm_mean'], s['error_mm_sd'])}"
                 f" | {_f(s['episodes_mean'], '.1f')} | {_f(s['actions_mean'], '.0f')} | {typical} |")
    L.append("")
    L.append("The typical solve is the converged one with the median episodes, re-solved alone on one thread "
             "(`marl_ik_cpp.experiment.rerun_row`). Config: " + _cfg_line(docs[0][1]["summary"]["config"])
             + f" ({docs[0][0]}; the other arm differs only in its increments).")
    L.append("")
    L.append("| arm | the arm's shape at solutions | a typical solve | targets |")
    L.append("|---|---|---|---|")
    for preset, _ in docs:
        n = continuum_name(preset)
        L.append(f"| {preset} | " + _img(src, f"{n}_shapes.png", f"{preset} shapes") + " | "
                 + _img(src, f"{n}_example.png", f"{preset} example") + " | "
                 + _img(src, f"{n}_workspace.png", f"{preset} targets") + " |")
    L.append("")
    return L


def _docs_of_kind(src: Path, kind: str) -> list[dict]:
    out = []
    for p in sorted(src.glob("*.json")):
        try:
            doc = json.loads(p.read_text())
        except (OSError, ValueError):
            continue
        if isinstance(doc, dict) and doc.get("kind") == kind and doc.get("rows"):
            out.append(doc)
    return out


_SOLVER_NAMES = {"marl_ik_sequence": "ours, in sequence", "marl_ik": "ours, per target (paper's mode)",
                 "marl_ik_precise": "ours, per target (precise pipeline)", "cmaes": "CMA-ES (each target alone)",
                 "nelder_mead": "Nelder-Mead (each target alone)"}


def carryover_section(src, timings: Mapping) -> list[str]:
    """The report's section on learning carried over (marl_ik_cpp.experiment.carryover):
    trajectories, many targets in sequence, many joints. [] if none ran."""
    src = Path(src)
    traj, many, joints = (_docs_of_kind(src, k) for k in ("trajectory", "many_targets", "many_joints"))
    if not (traj or many or joints):
        return []
    L = ["## Beyond the paper: learning carried over", "",
         "`Solver.solve_sequence` solves targets in order as one arm would: each starts where the last left the "
         "arm, may first go to the pose of the nearest target solved before, keeps the finish's estimate of how "
         "the tip moves per joint and the learners' weights, and runs the precise pipeline (docs/algorithm.md). "
         "CMA-ES and Nelder-Mead solve each target alone from the rest pose: they have no memory. Samples are FK "
         "evaluations (on a real arm a motion and a measurement each); travel is the sum of |dq|_1 over every "
         "motion [rad]. Medians.", ""]
    if traj:
        L += ["### Trajectories", "",
              "| robot | radius | path | targets | reached | median samples after the 10th | median travel | "
              "largest error |", "|---|---|---|---|---|---|---|---|"]
        for doc in traj:
            spec, radius = doc["summary"]["robot"], 1000 * doc["summary"]["config"]["target_radius"]
            for c in doc["summary"]["cases"]:
                L.append(f"| {spec.get('kind')} | {radius:g} mm | {c['shape']}, {1000 * c['spacing']:g} mm apart | "
                         f"{c['n']} | {c['reached']} | {_f(c['median_samples'], '.1f')} | "
                         f"{_f(c['median_travel'], '.3f')} | {c['max_error_mm']:.2f} mm |")
        L.append("")
        L += [_img(src, f"{doc['experiment']}.png", doc["experiment"]) for doc in traj] + [""]
    if many:
        L += ["### Many targets in sequence", "",
              "| robot | radius | solver | targets | reached | median samples | median samples, last third | "
              "median travel, last third |", "|---|---|---|---|---|---|---|---|"]
        for doc in many:
            s_ = doc["summary"]
            last = {c["solver"]: c for c in s_["last_third"]}
            for c in s_["all"]:
                t = last[c["solver"]]
                L.append(f"| {s_['robot'].get('kind')} | {1000 * s_['config']['target_radius']:g} mm | "
                         f"{_SOLVER_NAMES.get(c['solver'], c['solver'])} | {c['n']} | {c['reached']} | "
                         f"{_f(c['median_samples'], '.0f')} | {_f(t['median_samples'], '.0f')} | "
                         f"{_f(t['median_travel'], '.1f')} |")
        L.append("")
        L += [_img(src, f"{doc['experiment']}.png", doc["experiment"]) for doc in many] + [""]
    if joints:
        L += ["### Many joints", "",
              "Planar arms of 1 m with 6 to 96 joints, 8 mm, the same random reachable targets for every solver.", "",
              "| joints | solver | reached | median samples (reached) | median travel |", "|---|---|---|---|---|"]
        for doc in joints:
            for c in sorted(doc["summary"]["cases"], key=lambda c: (c["joints"], list(_SOLVER_NAMES).index(c["solver"])
                                                                     if c["solver"] in _SOLVER_NAMES else 9)):
                L.append(f"| {c['joints']} | {_SOLVER_NAMES.get(c['solver'], c['solver'])} | {c['reached']}/{c['n']} | "
                         f"{_f(c['median_samples_reached'], '.0f')} | {_f(c['median_travel'], '.1f')} |")
        L.append("")
        L += [_img(src, f"{doc['experiment']}.png", doc["experiment"]) for doc in joints] + [""]
    return L


def write_report(results_dir, path=None) -> str:
    """Writes <results_dir>/report.md (or `path`); returns its path."""
    text = build_report(results_dir)
    p = Path(path) if path is not None else Path(results_dir) / "report.md"
    p.write_text(text + "\n")
    return str(p)
