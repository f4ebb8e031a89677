"""Figures of the experiments (matplotlib, Agg backend, PNG).

Every function takes rows or a result document as written by
:mod:`marl_ik_cpp.experiment` (so figures can be redrawn from the files alone)
and a PNG path. :func:`make_all` draws every figure that the result files of a
directory allow, named ``<experiment>_<figure>.png``:

==========================  =====================================================
figure                      paper counterpart
==========================  =====================================================
``*_workspace.png``         Fig. 2: the workspace, targets reached and missed (for
                            a repeatability run: by the number of runs reached)
``*_shapes.png``            (ours, continuum arms) the arm's curved shape at solutions
``*_example.png``           Fig. 3 (and Figs. 6-7 for the Baxter): the arm at a
                            solution, its policy development, its accumulated reward
``*_policy.png``            Fig. 5: best reward over episodes, one line per goal
``*_accumulated_reward.png`` Fig. 4: accumulated |reward| over episodes per goal
``*_budget.png``            (ours) goals converged within an episode budget
``*_error_histogram.png``   (ours) the final error of every solve
``*_heatmap.png``           Table 1: the T x alpha grid search
``*_error.png``             (ours, miscalibration) the tip error on the true arm and the
                            samples against the model's relative error e
==========================  =====================================================
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Mapping, Sequence

try:
    import matplotlib
except ImportError as e:  # the plot extra
    raise ImportError("the figures need matplotlib: pip install 'marl_ik_cpp[plot]'") from e

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ._core import Robot  # noqa: E402
from .rows import example_row  # noqa: E402
from .specs import robot_from_spec  # noqa: E402

__all__ = [
    "arm_points",
    "example_row",
    "make_all",
    "plot_ablation_accumulated",
    "plot_ablation_budget",
    "plot_ablation_policy",
    "plot_accumulated_reward",
    "plot_arm",
    "plot_best_reward",
    "plot_error_histogram",
    "plot_example",
    "plot_grid_heatmap",
    "plot_miscalibration",
    "plot_repeat_workspace",
    "plot_shapes",
    "plot_workspace",
]

_OK, _MISS = "#1a9850", "#d73027"

def _obj(v):
    return json.loads(v) if isinstance(v, str) else v


def _save(fig, path) -> str:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return str(path)


def _radius(rows: Sequence[Mapping]) -> float:
    return float(_obj(rows[0]["config"])["target_radius"])


# --------------------------------------------------------------------------- arm geometry


#: Points drawn along each curved section (continuum arms); chains have straight links.
PER_SECTION = 16


def _robot(spec_or_robot) -> Robot:
    return spec_or_robot if isinstance(spec_or_robot, Robot) else robot_from_spec(_obj(spec_or_robot))


def arm_points(spec, q: Sequence[float], *, per_section: int = PER_SECTION) -> np.ndarray:
    """The arm's shape [m] at joint values q, shape (k, 3), base first, tip last.

    One call for every kind of arm: ``robot.points(q, per_section=...)`` (the base,
    every joint origin or section end, ``per_section`` points along each curved
    section, the tip), with consecutive coincident points merged. ``spec`` is a
    robot spec (as rows store it) or a Robot."""
    pts = _robot(spec).points(np.asarray(_obj(q), dtype=float), per_section=per_section)
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-12
    return pts[keep]


def plot_arm(ax, spec, q, *, color="#225ea8", label=None, alpha=1.0) -> None:
    """Draws the arm at q on a 2-D axis (planar) or a 3-D axis: a polyline through
    :func:`arm_points`, marked at the joints (continuum arms: at the section ends)."""
    robot = _robot(spec)
    p = arm_points(robot, q)
    every = PER_SECTION if robot.model_kind == "continuum" else 1
    style = {"color": color, "ms": 3, "lw": 2, "alpha": alpha, "label": label, "markevery": every}
    if getattr(ax, "name", "") == "3d":
        ax.plot(p[:, 0], p[:, 1], p[:, 2], "-o", **style)
    else:
        ax.plot(p[:, 0], p[:, 1], "-o", **style)


# --------------------------------------------------------------------------- single experiments


def plot_workspace(rows: Sequence[Mapping], path, *, title: str | None = None) -> str:
    """Fig. 2: targets reached (green) and missed (red) in run 0; the arm at rest.
    2-D for a planar arm, 3-D otherwise."""
    rows = [r for r in rows if r.get("run", 0) == 0]
    spec = _obj(rows[0]["robot"])
    t = np.array([_obj(r["target"]) for r in rows])
    ok = np.array([bool(r["reached"]) for r in rows])
    rest = robot_from_spec(spec).rest
    radius_mm = 1000 * _radius(rows)
    label_ok, label_miss = f"reached ({ok.sum()})", f"missed ({(~ok).sum()})"
    if spec.get("kind") == "planar":
        fig, ax = plt.subplots(figsize=(6, 6))
        length = float(spec.get("length", 1.0))
        ax.add_patch(plt.Circle((0, 0), length, fill=False, ls="--", color="0.6", label="reach"))
        plot_arm(ax, spec, rest, color="0.3", label="rest pose")
        ax.scatter(t[ok, 0], t[ok, 1], s=18, color=_OK, label=label_ok, zorder=3)
        ax.scatter(t[~ok, 0], t[~ok, 1], s=30, marker="x", color=_MISS, label=label_miss, zorder=4)
        ax.set_aspect("equal")
        ax.set_xlim(-1.1 * length, 1.1 * length)
        ax.set_ylim(-1.1 * length, 1.1 * length)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
        plot_arm(ax, spec, rest, color="0.3", label="rest pose")
        ax.scatter(t[ok, 0], t[ok, 1], t[ok, 2], s=12, color=_OK, label=label_ok)
        ax.scatter(t[~ok, 0], t[~ok, 1], t[~ok, 2], s=24, marker="x", color=_MISS, label=label_miss)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title or f"{len(rows)} targets, reached = within {radius_mm:g} mm")
    return _save(fig, path)


def plot_shapes(rows: Sequence[Mapping], path, *, shapes: int = 8) -> str:
    """The arm's shape at its solutions: targets reached (green) and missed (red) of run 0,
    the rest pose (grey) and the solved shapes of up to `shapes` reached targets, evenly
    spread over the rows, each ending at its target (3-D)."""
    rows = [r for r in rows if r.get("run", 0) == 0]
    robot = _robot(rows[0]["robot"])
    t = np.array([_obj(r["target"]) for r in rows])
    ok = np.array([bool(r["reached"]) for r in rows])
    fig = plt.figure(figsize=(7, 6.5))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(t[ok, 0], t[ok, 1], t[ok, 2], s=6, color=_OK, alpha=0.35, label=f"reached ({ok.sum()})")
    if (~ok).any():
        ax.scatter(t[~ok, 0], t[~ok, 1], t[~ok, 2], s=24, marker="x", color=_MISS, label=f"missed ({(~ok).sum()})")
    plot_arm(ax, robot, robot.rest, color="0.5", label="rest pose")
    reached = [r for r in rows if r["reached"]]
    picks = [reached[i] for i in np.linspace(0, len(reached) - 1, min(shapes, len(reached))).round().astype(int)]
    colors = plt.get_cmap("viridis")(np.linspace(0, 0.9, max(len(picks), 1)))
    for k, (r, c) in enumerate(zip(picks, colors)):
        plot_arm(ax, robot, _obj(r["q"]), color=c, label="solutions" if k == 0 else None)
        ax.scatter(*_obj(r["target"]), marker="*", color=c, s=60)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_box_aspect((1, 1, 1))
    lim = robot.reach
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_zlim(min(0.0, float(t[:, 2].min())), lim)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"{robot.name}: {ok.sum()}/{len(rows)} targets within {1000 * _radius(rows):g} mm, "
                 f"{len(picks)} solved shapes", fontsize=10)
    return _save(fig, path)


def plot_repeat_workspace(rows: Sequence[Mapping], path) -> str:
    """Repeatability: each target coloured by the number of runs that reached it."""
    runs = 1 + max(int(r.get("run", 0)) for r in rows)
    first = {}
    counts: dict[int, int] = {}
    for r in rows:
        i = int(r["target_index"])
        first.setdefault(i, r)
        counts[i] = counts.get(i, 0) + bool(r["reached"])
    idx = sorted(first)
    spec = _obj(rows[0]["robot"])
    t = np.array([_obj(first[i]["target"]) for i in idx])
    c = np.array([counts[i] for i in idx])
    cmap = plt.get_cmap("RdYlGn", runs + 1)
    planar = spec.get("kind") == "planar"
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection=None if planar else "3d")
    rest = robot_from_spec(spec).rest
    plot_arm(ax, spec, rest, color="0.3", label="rest pose")
    if planar:
        sc = ax.scatter(t[:, 0], t[:, 1], c=c, cmap=cmap, vmin=-0.5, vmax=runs + 0.5, s=22, zorder=3)
        ax.set_aspect("equal")
    else:
        sc = ax.scatter(t[:, 0], t[:, 1], t[:, 2], c=c, cmap=cmap, vmin=-0.5, vmax=runs + 0.5, s=14)
        ax.set_zlabel("z [m]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.colorbar(sc, ax=ax, ticks=range(runs + 1), shrink=0.7, label="runs that reached the target")
    ax.set_title(f"{len(idx)} targets x {runs} runs: reached in every run {(c == runs).sum()}, "
                 f"in none {(c == 0).sum()}", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    return _save(fig, path)


def plot_example(row: Mapping, path, *, wall_s: float | None = None) -> str:
    """Fig. 3: the arm at its solution (top), best reward over episodes (centre),
    accumulated |reward| over episodes (bottom)."""
    spec = _obj(row["robot"])
    q, target = _obj(row["q"]), np.array(_obj(row["target"]))
    h = row["history"]
    planar = spec.get("kind") == "planar"
    fig = plt.figure(figsize=(6.5, 10))
    gs = fig.add_gridspec(3, 1, height_ratios=[1.6, 1, 1])
    ax = fig.add_subplot(gs[0], projection=None if planar else "3d")
    rest = robot_from_spec(spec).rest
    plot_arm(ax, spec, rest, color="0.7", label="rest pose")
    plot_arm(ax, spec, q, label="solution")
    err_mm = 1000 * float(row["error"])
    if planar:
        ax.plot(*target[:2], "*", color=_MISS, ms=12, label="target")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        ax.scatter(*target, marker="*", color=_MISS, s=120, label="target")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
    t = f"target {np.round(target, 3).tolist()} m: error {err_mm:.1f} mm, {row['episodes']} episodes, " \
        f"{row['actions']} actions"
    if wall_s is not None:
        t += f", {wall_s * 1000:.0f} ms"
    ax.set_title(t, fontsize=9)
    ax.legend(fontsize=8)
    ep = np.arange(1, len(h["best_reward"]) + 1)
    ax2 = fig.add_subplot(gs[1])
    ax2.plot(ep, h["best_reward"], "-o", ms=3)
    ax2.set_ylabel("best reward so far")
    ax2.set_yscale("symlog", linthresh=1.0)
    ax2.set_title("policy development", fontsize=9)
    ax3 = fig.add_subplot(gs[2])
    ax3.plot(ep, np.cumsum(np.abs(h["accumulated_reward"])), "-o", ms=3)
    ax3.set_ylabel("accumulated |reward|")
    ax3.set_xlabel("episode")
    for a in (ax2, ax3):
        a.grid(alpha=0.3)
    return _save(fig, path)


def _goal_lines(ax, rows, key, *, cumulative=False):
    for r in rows:
        y = np.asarray(r["history"][key], dtype=float)
        if cumulative:
            y = np.cumsum(np.abs(y))
        ax.plot(np.arange(1, len(y) + 1), y, lw=1, alpha=0.75)
    ax.grid(alpha=0.3)


def plot_best_reward(rows: Sequence[Mapping], path, *, title: str = "policy development") -> str:
    """Fig. 5 style: best reward over episodes, one line per goal (run 0)."""
    rows = [r for r in rows if r.get("run", 0) == 0]
    fig, ax = plt.subplots(figsize=(7, 4))
    _goal_lines(ax, rows, "best_reward")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("episode")
    ax.set_ylabel("best reward so far")
    ax.set_title(f"{title}: {len(rows)} goals", fontsize=10)
    return _save(fig, path)


def plot_accumulated_reward(rows: Sequence[Mapping], path, *, title: str = "accumulated |reward|") -> str:
    """Fig. 4 style: accumulated |reward| over episodes, one line per goal (run 0)."""
    rows = [r for r in rows if r.get("run", 0) == 0]
    fig, ax = plt.subplots(figsize=(7, 4))
    _goal_lines(ax, rows, "accumulated_reward", cumulative=True)
    ax.set_xlabel("episode")
    ax.set_ylabel("accumulated |reward|")
    ax.set_title(f"{title}: {len(rows)} goals", fontsize=10)
    return _save(fig, path)


def plot_error_histogram(groups: Mapping[str, Sequence[Mapping]], path, *, cap_mm: float = 40.0) -> str:
    """Final error of every solve, one histogram per group; errors above cap_mm go in the last bin."""
    fig, ax = plt.subplots(figsize=(7, 4))
    bins = np.linspace(0, cap_mm, 41)
    radius = None
    for name, rows in groups.items():
        e = np.minimum(1000 * np.array([float(r["error"]) for r in rows]), cap_mm - 1e-9)
        radius = 1000 * _radius(rows)
        ax.hist(e, bins=bins, alpha=0.6, label=f"{name} (n={len(e)}, median {np.median(e):.1f} mm)")
    if radius is not None:
        ax.axvline(radius, color="k", ls="--", lw=1, label=f"target radius {radius:g} mm")
    ax.set_xlabel(f"final error [mm] (errors above {cap_mm:g} mm are in the last bin)")
    ax.set_ylabel("solves")
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_grid_heatmap(summary: Mapping, path, *, paper_choice=(4, 0.16)) -> str:
    """Table 1: goals reached and mean episodes of every (T, alpha) cell; the best cell
    framed in black, the paper's choice in blue."""
    tilings, alphas = summary["tilings"], summary["alphas"]
    cells = {(c["tilings"], c["alpha"]): c for c in summary["cells"]}
    reached = np.array([[cells[(t, a)]["reached"] / cells[(t, a)]["n"] for a in alphas] for t in tilings])
    episodes = np.array([[cells[(t, a)]["episodes_mean"] if cells[(t, a)]["episodes_mean"] is not None
                          else np.nan for a in alphas] for t in tilings])
    errors = np.array([[cells[(t, a)]["error_mm_mean"] if cells[(t, a)]["error_mm_mean"] is not None
                        else np.nan for a in alphas] for t in tilings])
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    data = [(reached, "goals reached (fraction)", "RdYlGn", "{:.2f}", (0.0, 1.0)),
            (episodes, "mean episodes to convergence", "viridis_r", "{:.1f}", (None, None)),
            (errors, "mean error of reached [mm]", "magma_r", "{:.2f}", (None, None))]
    best = (summary["best"]["tilings"], summary["best"]["alpha"])
    for ax, (m, label, cmap, fmt, (vmin, vmax)) in zip(axes, data):
        im = ax.imshow(m, cmap=cmap, aspect="auto", vmin=vmin, vmax=vmax)
        fig.colorbar(im, ax=ax, shrink=0.8)
        ax.set_xticks(range(len(alphas)), [f"{a:g}" for a in alphas])
        ax.set_yticks(range(len(tilings)), [str(t) for t in tilings])
        ax.set_xlabel("alpha")
        ax.set_ylabel("tilings T")
        ax.set_title(label, fontsize=10)
        for i in range(len(tilings)):
            for j in range(len(alphas)):
                if np.isfinite(m[i, j]):
                    ax.text(j, i, fmt.format(m[i, j]), ha="center", va="center", fontsize=8,
                            bbox={"facecolor": "white", "alpha": 0.7, "lw": 0, "pad": 1.5})
        for (t, a), color in ((paper_choice, "#2166ac"), (best, "k")):
            if t in tilings and a in alphas:
                i, j = tilings.index(t), alphas.index(a)
                ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, ec=color, lw=2.5))
    fig.suptitle(f"grid search on {summary['goals']} goals x {summary['runs']} run(s): best cell T={best[0]}, "
                 f"alpha={best[1]:g} (black); paper's T=4, alpha=0.16 (blue)", fontsize=10)
    return _save(fig, path)


# --------------------------------------------------------------------------- ablation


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
        _goal_lines(ax, rows, "accumulated_reward", cumulative=True)
        v = doc["summary"]["variants"][name]
        ax.set_title(f"{name}: converged {v['converged_per_run'][0]}/{len(rows)} (run 0), "
                     f"median accumulated |reward| {v['accumulated_abs_reward_median']:.3g}", fontsize=9)
        ax.set_ylabel("accumulated |reward|")
    axes[-1].set_xlabel("episode")
    return _save(fig, path)


def plot_ablation_policy(doc: Mapping, path) -> str:
    """Fig. 5: best reward over episodes per goal, one panel per variant (run 0)."""
    names = list(doc["summary"]["variants"])
    fig, axes = plt.subplots(len(names), 1, figsize=(7, 3.2 * len(names)), sharex=True, sharey=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        rows = _variant_rows(doc["rows"], name)
        _goal_lines(ax, rows, "best_reward")
        v = doc["summary"]["variants"][name]
        ep = v["episodes_mean"]
        ax.set_title(f"{name}: mean episodes to convergence "
                     f"{ep:.1f}" if ep is not None else f"{name}: none converged", fontsize=9)
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_ylabel("best reward so far")
    axes[-1].set_xlabel("episode")
    return _save(fig, path)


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
    return _save(fig, path)


# --------------------------------------------------------------------------- miscalibrated arms (issue 13)

_SOLVER_STYLE = {"marl_ik": ("#1a9850", "o", "ours (model-free, learns on the true arm)"),
                 "model_based": ("#d73027", "s", "model-based (nominal model, applied blind)"),
                 "model_based_corrected": ("#fc8d59", "^", "model-based, corrected on the observed tip"),
                 "cmaes": ("#4575b4", "D", "CMA-ES (model-free)")}


def plot_miscalibration(doc: Mapping, path) -> str:
    """Tip error on the true arm (median, 10th-90th percentile band) and true-arm samples
    (median) against the relative error e of the model, per solver, one column per arm."""
    rows, summary = doc["rows"], doc["summary"]
    arms = list(summary["arms"])
    fig, axes = plt.subplots(2, len(arms), figsize=(6.5 * len(arms), 8), squeeze=False, sharex=True)
    es = np.array(summary["perturbations"], dtype=float)
    for col, arm in enumerate(arms):
        ax_e, ax_s = axes[0][col], axes[1][col]
        for solver in summary["solvers"]:
            color, marker, label = _SOLVER_STYLE.get(solver, ("k", "x", solver))
            err = [1000 * np.array([r["error"] for r in rows if r["arm"] == arm and r["solver"] == solver
                                    and r["perturbation"] == e]) for e in es]
            med = np.array([np.median(x) for x in err])
            ax_e.plot(es, med, marker=marker, color=color, label=label)
            ax_e.fill_between(es, [np.percentile(x, 10) for x in err], [np.percentile(x, 90) for x in err],
                              color=color, alpha=0.15)
            samples = np.array([np.median([r["fk_evaluations"] for r in rows if r["arm"] == arm
                                           and r["solver"] == solver and r["perturbation"] == e]) for e in es])
            if np.all(samples == 0):
                ax_s.plot([], [], marker=marker, color=color, label=f"{label}: 0 samples")
            else:
                ax_s.plot(es, samples, marker=marker, color=color, label=label)
        for radius, style in ((8.0, "--"), (1.0, ":")):
            ax_e.axhline(radius, color="k", ls=style, lw=1)
            ax_e.annotate(f"{radius:g} mm", (es[0], radius), textcoords="offset points", xytext=(2, 3), fontsize=8)
        ax_e.set_xscale("log")
        ax_e.set_yscale("log")
        ax_e.set_title(f"{arm}: tip error on the true arm")
        ax_e.set_ylabel("tip error [mm] (median, 10-90 % band)")
        ax_s.set_yscale("log")
        ax_s.set_xlabel("relative error e of the model")
        ax_s.set_ylabel("samples of the true arm per target (median)")
        ax_s.set_title(f"{arm}: cost in samples")
        ax_e.legend(fontsize=7, loc="upper left")
        ax_s.legend(fontsize=7, loc="best")
    fig.suptitle(f"Miscalibrated arms: {summary['n'] * summary['draws']} random reachable targets per arm and e "
                 f"({summary['draws']} true arm(s)), goal {1000 * summary['radius']:g} mm")
    return _save(fig, path)


# --------------------------------------------------------------------------- all


def make_all(results_dir, out_dir=None, *, timings: Mapping | None = None, only: Sequence[str] | None = None,
             claim: Callable[[Path], None] | None = None) -> list[str]:
    """Draws every figure the result JSON files in results_dir allow (only those of the
    experiments named in `only`, if given); returns the PNG paths. claim(path), if given,
    is called before each figure is written (and may refuse it by raising)."""
    src = Path(results_dir)
    out_base = Path(out_dir) if out_dir is not None else src

    class _Out:  # out / name: the path of a figure, claimed first
        def __truediv__(self, name: str) -> Path:
            if claim is not None:
                claim(out_base / name)
            return out_base / name

    out = _Out()
    if timings is None:
        tp = src / "timings.json"
        timings = json.loads(tp.read_text()) if tp.is_file() else {}
    written: list[str] = []
    docs = []
    for p in sorted(src.glob("*.json")):
        try:
            doc = json.loads(p.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError):
            continue
        if isinstance(doc, dict) and "kind" in doc and "rows" in doc and doc["rows"]:
            if only is None or doc.get("experiment") in only:
                docs.append(doc)
    for doc in docs:
        name, kind, rows = doc["experiment"], doc["kind"], doc["rows"]
        if kind == "model_selection":
            written.append(plot_grid_heatmap(doc["summary"], out / f"{name}_heatmap.png"))
        elif kind == "repeatability":
            written.append(plot_repeat_workspace(rows, out / f"{name}_workspace.png"))
            written.append(plot_error_histogram({name: rows}, out / f"{name}_error_histogram.png"))
        elif kind == "workspace_sweep":
            written.append(plot_workspace(rows, out / f"{name}_workspace.png"))
            if _obj(rows[0]["robot"]).get("kind") == "continuum":
                written.append(plot_shapes(rows, out / f"{name}_shapes.png"))
            ex = example_row(rows)
            wall = (timings.get(f"{name}_example") or {}).get("wall_s")
            written.append(plot_example(ex, out / f"{name}_example.png", wall_s=wall))
            written.append(plot_best_reward(rows, out / f"{name}_policy.png"))
            written.append(plot_accumulated_reward(rows, out / f"{name}_accumulated_reward.png"))
            written.append(plot_error_histogram({name: rows}, out / f"{name}_error_histogram.png"))
        elif kind in ("trajectory", "many_targets", "many_joints"):
            written.append(CARRYOVER_PLOTS[kind](doc, out / f"{name}.png"))
        elif kind == "miscalibration":
            written.append(plot_miscalibration(doc, out / f"{name}_error.png"))
        elif kind == "ablation":
            written.append(plot_ablation_accumulated(doc, out / f"{name}_accumulated_reward.png"))
            written.append(plot_ablation_policy(doc, out / f"{name}_policy.png"))
            written.append(plot_ablation_budget(doc, out / f"{name}_budget.png"))
            groups = {v: [r for r in rows if r.get("variant") == v] for v in doc["summary"]["variants"]}
            written.append(plot_error_histogram(groups, out / f"{name}_error_histogram.png"))
    return written


# --------------------------------------------------------------------------- carried-over learning

_CARRYOVER_STYLE = {"marl_ik_sequence": ("ours, in sequence", "#225ea8"), "marl_ik": ("ours, per target (paper)", "#7fcdbb"),
                 "marl_ik_precise": ("ours, per target (precise)", "#41b6c4"), "cmaes": ("CMA-ES", "#d95f0e"),
                 "nelder_mead": ("Nelder-Mead", "#756bb1")}


def plot_trajectory(doc: Mapping, path: Path) -> str:
    """Samples per target and the tip error along each path (solve_sequence)."""
    rows = doc["rows"]
    cases = sorted({(r["shape"], r["spacing"]) for r in rows}, key=lambda c: (c[1], c[0]))
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for shape, spacing in cases:
        rs = sorted((r for r in rows if r["shape"] == shape and r["spacing"] == spacing), key=lambda r: r["index"])
        label = f"{shape}, {1000 * spacing:g} mm apart"
        a.plot([r["index"] for r in rs], [max(r["fk_evaluations"], 0.5) for r in rs], ".-", lw=0.8, label=label)
        b.plot([r["index"] for r in rs], [1000 * r["error"] for r in rs], ".-", lw=0.8, label=label)
    radius = 1000 * doc["summary"]["config"]["target_radius"]
    b.axhline(radius, color="k", ls=":", lw=1, label=f"goal radius {radius:g} mm")
    a.set(yscale="log", xlabel="target along the path", ylabel="FK samples (0 shown as 0.5)",
          title="samples per target, learning carried over")
    b.set(xlabel="target along the path", ylabel="tip error [mm]", title="tip error along the path")
    a.legend(fontsize=7)
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def plot_many_targets(doc: Mapping, path: Path) -> str:
    """A learning curve: samples per target against its index (a running median over 15
    targets) for ours in sequence; the peers, which solve each target alone, as flat lines."""
    rows = doc["rows"]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for solver in ("marl_ik_sequence", "cmaes", "nelder_mead"):
        rs = sorted((r for r in rows if r["solver"] == solver), key=lambda r: r["index"])
        if not rs:
            continue
        label, color = _CARRYOVER_STYLE[solver]
        fk = np.array([max(r["fk_evaluations"], 0.5) for r in rs], dtype=float)
        if solver == "marl_ik_sequence":
            ax.plot(range(len(fk)), fk, ".", color=color, ms=3, alpha=0.4)
            k = 15
            run = [np.median(fk[max(0, i - k + 1): i + 1]) for i in range(len(fk))]
            ax.plot(range(len(fk)), run, "-", color=color, lw=2, label=label + " (running median of 15)")
        else:
            ax.axhline(np.median(fk), color=color, lw=2, label=label + " (median, each target alone)")
    ax.set(yscale="log", xlabel="target index (in the order solved)", ylabel="FK samples",
           title=f"{_obj(doc['summary']['robot']).get('kind')}: {len(rows) and doc['summary']['n']} targets, "
                 f"{1000 * doc['summary']['config']['target_radius']:g} mm")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def plot_many_joints(doc: Mapping, path: Path) -> str:
    """Median samples per reached target against the number of joints, per solver."""
    cases = doc["summary"]["cases"]
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for solver, (label, color) in _CARRYOVER_STYLE.items():
        cs = sorted((c for c in cases if c["solver"] == solver), key=lambda c: c["joints"])
        if cs:
            ax.plot([c["joints"] for c in cs], [max(c["median_samples_reached"] or np.nan, 0.5) for c in cs], "o-",
                    color=color, label=label)
    ax.set(xscale="log", yscale="log", xlabel="joints (planar arm, 1 m)", ylabel="median FK samples (reached)",
           title=f"{doc['summary']['n']} targets per arm, 8 mm" if doc["rows"] else "")
    ax.set_xticks([c for c in doc["summary"]["joints"]], [str(c) for c in doc["summary"]["joints"]])
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


CARRYOVER_PLOTS = {"trajectory": plot_trajectory, "many_targets": plot_many_targets, "many_joints": plot_many_joints}
