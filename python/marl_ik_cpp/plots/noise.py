"""The figure of the noise experiment: the true error and the samples against sigma, per arm,
ours beside the peers."""

from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np

from ..display import NOISE_SOLVERS
from .arm import save

__all__ = ["plot_noise"]


def plot_noise(doc: Mapping, path) -> str:
    """True error (median, 10th-90th percentile band) and median samples against the sensor
    noise sigma, per solver, one column per arm; the cases without glitches at the 1 mm goal."""
    rows = [r for r in doc["rows"] if r["glitch"] == 0 and r["drift"] == 0 and r["radius"] == 1e-3]
    arms = list(doc["summary"]["arms"])
    fig, axes = plt.subplots(2, len(arms), figsize=(4.5 * len(arms), 7), squeeze=False, sharex=True)
    for col, arm in enumerate(arms):
        ax_e, ax_s = axes[0][col], axes[1][col]
        for solver in doc["summary"]["solvers"]:
            mine = [r for r in rows if r["arm"] == arm and r["solver"] == solver]
            sigmas = sorted({r["sigma"] for r in mine})
            if not sigmas:
                continue
            style = NOISE_SOLVERS.get(solver)
            color, marker, label = (style.color, style.marker, style.legend) if style else ("k", "x", solver)
            x = 1e3 * np.array(sigmas)
            err = [1e3 * np.array([r["true_error"] for r in mine if r["sigma"] == s]) for s in sigmas]
            n = len(err[0])
            ax_e.plot(x, [np.median(e) for e in err], marker=marker, color=color, label=f"{label} ({n} targets)")
            ax_e.fill_between(x, [np.percentile(e, 10) for e in err], [np.percentile(e, 90) for e in err],
                              color=color, alpha=0.15)
            ax_s.plot(x, [np.median([r["fk_evaluations"] for r in mine if r["sigma"] == s]) for s in sigmas],
                      marker=marker, color=color, label=label)
        ax_e.axhline(1.0, color="k", ls=":", lw=1)
        ax_e.set_title(f"{arm}: true error", fontsize=10)
        ax_e.set_ylabel("true error [mm] (median, 10-90 % band)")
        ax_e.set_yscale("log")  # a peer's miss (CMA-ES on the continuum arm: tens of mm) beside sub-mm errors
        ax_s.set_yscale("log")
        ax_s.set_xlabel("sensor noise sigma [mm] per coordinate")
        ax_s.set_ylabel("samples per target (median)")
        ax_s.set_title(f"{arm}: samples", fontsize=10)
        ax_e.legend(fontsize=7, loc="upper left")
    fig.suptitle("Noisy tip measurements, 1 mm goal: every solver told sensor_noise = sigma, the same stopping rule")
    return save(fig, path)
