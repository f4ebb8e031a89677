"""The figures of the paper's experiments: the workspace (Fig. 2), the arm at a solution
(Fig. 3, Figs. 6-7), the policy development and the accumulated reward (Figs. 4-5 style),
the error histogram, the grid search (Table 1), and (continuum arms) the arm's shapes."""

from __future__ import annotations

from typing import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np

from ..specs import robot_from_spec
from .arm import MISS, OK, obj, plot_arm, radius_of, robot_of, save

__all__ = ["plot_accumulated_reward", "plot_best_reward", "plot_error_histogram", "plot_example", "plot_grid_heatmap",
           "plot_repeat_workspace", "plot_shapes", "plot_workspace"]


def plot_workspace(rows: Sequence[Mapping], path, *, title: str | None = None) -> str:
    """Fig. 2: targets reached (green) and missed (red) in run 0; the arm at rest.
    2-D for a planar arm, 3-D otherwise."""
    rows = [r for r in rows if r.get("run", 0) == 0]
    spec = obj(rows[0]["robot"])
    t = np.array([obj(r["target"]) for r in rows])
    ok = np.array([bool(r["reached"]) for r in rows])
    rest = robot_from_spec(spec).rest
    radius_mm = 1000 * radius_of(rows)
    label_ok, label_miss = f"reached ({ok.sum()})", f"missed ({(~ok).sum()})"
    if spec.get("kind") == "planar":
        fig, ax = plt.subplots(figsize=(6, 6))
        length = float(spec.get("length", 1.0))
        ax.add_patch(plt.Circle((0, 0), length, fill=False, ls="--", color="0.6", label="reach"))
        plot_arm(ax, spec, rest, color="0.3", label="rest pose")
        ax.scatter(t[ok, 0], t[ok, 1], s=18, color=OK, label=label_ok, zorder=3)
        ax.scatter(t[~ok, 0], t[~ok, 1], s=30, marker="x", color=MISS, label=label_miss, zorder=4)
        ax.set_aspect("equal")
        ax.set_xlim(-1.1 * length, 1.1 * length)
        ax.set_ylim(-1.1 * length, 1.1 * length)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
        plot_arm(ax, spec, rest, color="0.3", label="rest pose")
        ax.scatter(t[ok, 0], t[ok, 1], t[ok, 2], s=12, color=OK, label=label_ok)
        ax.scatter(t[~ok, 0], t[~ok, 1], t[~ok, 2], s=24, marker="x", color=MISS, label=label_miss)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title or f"{len(rows)} targets, reached = within {radius_mm:g} mm")
    return save(fig, path)


def plot_shapes(rows: Sequence[Mapping], path, *, shapes: int = 8) -> str:
    """The arm's shape at its solutions: targets reached (green) and missed (red) of run 0,
    the rest pose (grey) and the solved shapes of up to `shapes` reached targets, evenly
    spread over the rows, each ending at its target (3-D)."""
    rows = [r for r in rows if r.get("run", 0) == 0]
    robot = robot_of(rows[0]["robot"])
    t = np.array([obj(r["target"]) for r in rows])
    ok = np.array([bool(r["reached"]) for r in rows])
    fig = plt.figure(figsize=(7, 6.5))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(t[ok, 0], t[ok, 1], t[ok, 2], s=6, color=OK, alpha=0.35, label=f"reached ({ok.sum()})")
    if (~ok).any():
        ax.scatter(t[~ok, 0], t[~ok, 1], t[~ok, 2], s=24, marker="x", color=MISS, label=f"missed ({(~ok).sum()})")
    plot_arm(ax, robot, robot.rest, color="0.5", label="rest pose")
    reached = [r for r in rows if r["reached"]]
    picks = [reached[i] for i in np.linspace(0, len(reached) - 1, min(shapes, len(reached))).round().astype(int)]
    colors = plt.get_cmap("viridis")(np.linspace(0, 0.9, max(len(picks), 1)))
    for k, (r, c) in enumerate(zip(picks, colors)):
        plot_arm(ax, robot, obj(r["q"]), color=c, label="solutions" if k == 0 else None)
        ax.scatter(*obj(r["target"]), marker="*", color=c, s=60)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_box_aspect((1, 1, 1))
    lim = robot.reach
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_zlim(min(0.0, float(t[:, 2].min())), lim)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"{robot.name}: {ok.sum()}/{len(rows)} targets within {1000 * radius_of(rows):g} mm, "
                 f"{len(picks)} solved shapes", fontsize=10)
    return save(fig, path)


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
    spec = obj(rows[0]["robot"])
    t = np.array([obj(first[i]["target"]) for i in idx])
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
    return save(fig, path)


def plot_example(row: Mapping, path, *, wall_s: float | None = None) -> str:
    """Fig. 3: the arm at its solution (top), best reward over episodes (centre),
    accumulated |reward| over episodes (bottom)."""
    spec = obj(row["robot"])
    q, target = obj(row["q"]), np.array(obj(row["target"]))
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
        ax.plot(*target[:2], "*", color=MISS, ms=12, label="target")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    else:
        ax.scatter(*target, marker="*", color=MISS, s=120, label="target")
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
    return save(fig, path)


def goal_lines(ax, rows, key, *, cumulative=False):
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
    goal_lines(ax, rows, "best_reward")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("episode")
    ax.set_ylabel("best reward so far")
    ax.set_title(f"{title}: {len(rows)} goals", fontsize=10)
    return save(fig, path)


def plot_accumulated_reward(rows: Sequence[Mapping], path, *, title: str = "accumulated |reward|") -> str:
    """Fig. 4 style: accumulated |reward| over episodes, one line per goal (run 0)."""
    rows = [r for r in rows if r.get("run", 0) == 0]
    fig, ax = plt.subplots(figsize=(7, 4))
    goal_lines(ax, rows, "accumulated_reward", cumulative=True)
    ax.set_xlabel("episode")
    ax.set_ylabel("accumulated |reward|")
    ax.set_title(f"{title}: {len(rows)} goals", fontsize=10)
    return save(fig, path)


def plot_error_histogram(groups: Mapping[str, Sequence[Mapping]], path, *, cap_mm: float = 40.0) -> str:
    """Final error of every solve, one histogram per group; errors above cap_mm go in the last bin."""
    fig, ax = plt.subplots(figsize=(7, 4))
    bins = np.linspace(0, cap_mm, 41)
    radius = None
    for name, rows in groups.items():
        e = np.minimum(1000 * np.array([float(r["error"]) for r in rows]), cap_mm - 1e-9)
        radius = 1000 * radius_of(rows)
        ax.hist(e, bins=bins, alpha=0.6, label=f"{name} (n={len(e)}, median {np.median(e):.1f} mm)")
    if radius is not None:
        ax.axvline(radius, color="k", ls="--", lw=1, label=f"target radius {radius:g} mm")
    ax.set_xlabel(f"final error [mm] (errors above {cap_mm:g} mm are in the last bin)")
    ax.set_ylabel("solves")
    ax.legend(fontsize=8)
    return save(fig, path)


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
    return save(fig, path)
