"""The figures of the carry-over experiments: samples and tip error along a path, a learning
curve over many targets, and samples against the number of joints."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np

from ..display import CARRYOVER_SOLVERS
from .arm import obj

__all__ = ["plot_many_joints", "plot_many_targets", "plot_trajectory"]


def _save_laid_out(fig, path: Path) -> str:
    """Saves a figure laid out by tight_layout (110 dpi) and closes it; returns the path."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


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
    return _save_laid_out(fig, path)


def plot_many_targets(doc: Mapping, path: Path) -> str:
    """A learning curve: samples per target against its index (a running median over 15
    targets) for ours and the memory Broyden peer in sequence; the peers that solve each
    target alone as flat lines."""
    rows = doc["rows"]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for solver in ("marl_ik_sequence", "broyden_sequence", "broyden", "cmaes", "nelder_mead"):
        rs = sorted((r for r in rows if r["solver"] == solver), key=lambda r: r["index"])
        if not rs:
            continue
        label, color = CARRYOVER_SOLVERS[solver].legend, CARRYOVER_SOLVERS[solver].color
        fk = np.array([max(r["fk_evaluations"], 0.5) for r in rs], dtype=float)
        if solver.endswith("_sequence"):  # the arms that learn as they go: a learning curve
            ax.plot(range(len(fk)), fk, ".", color=color, ms=3, alpha=0.4)
            k = 15
            run = [np.median(fk[max(0, i - k + 1): i + 1]) for i in range(len(fk))]
            ax.plot(range(len(fk)), run, "-", color=color, lw=2, label=label + " (running median of 15)")
        else:
            ax.axhline(np.median(fk), color=color, lw=2, label=label + " (median, each target alone)")
    ax.set(yscale="log", xlabel="target index (in the order solved)", ylabel="FK samples",
           title=f"{obj(doc['summary']['robot']).get('kind')}: {len(rows) and doc['summary']['n']} targets, "
                 f"{1000 * doc['summary']['config']['target_radius']:g} mm")
    ax.legend(fontsize=8)
    return _save_laid_out(fig, path)


def plot_many_joints(doc: Mapping, path: Path) -> str:
    """Median samples per reached target against the number of joints, per solver."""
    cases = doc["summary"]["cases"]
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for solver, style in CARRYOVER_SOLVERS.items():
        label, color = style.legend, style.color
        cs = sorted((c for c in cases if c["solver"] == solver), key=lambda c: c["joints"])
        if cs:
            ax.plot([c["joints"] for c in cs], [max(c["median_samples_reached"] or np.nan, 0.5) for c in cs], "o-",
                    color=color, label=label)
    ax.set(xscale="log", yscale="log", xlabel="joints (planar arm, 1 m)", ylabel="median FK samples (reached)",
           title=f"{doc['summary']['n']} targets per arm, 8 mm" if doc["rows"] else "")
    ax.set_xticks([c for c in doc["summary"]["joints"]], [str(c) for c in doc["summary"]["joints"]])
    ax.legend(fontsize=8)
    return _save_laid_out(fig, path)
