"""The figure of the miscalibration experiment: the tip error on the true arm and its samples
against the model's relative error e, per solver."""

from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np

from ..display import MISCALIBRATION_SOLVERS
from .arm import save

__all__ = ["plot_miscalibration"]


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
            style = MISCALIBRATION_SOLVERS.get(solver)
            color, marker, label = (style.color, style.marker, style.legend) if style else ("k", "x", solver)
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
    return save(fig, path)
