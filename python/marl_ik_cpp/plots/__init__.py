"""Figures of the experiments (matplotlib, Agg backend, PNG).

Every drawing takes rows or a result document as written by :mod:`marl_ik_cpp.experiment`
(so figures can be redrawn from the files alone) and a PNG path. :func:`make_all` draws,
for every result file of a directory, the figures that the record of its experiment
declares (:class:`~marl_ik_cpp.experiment.registry.Figure`: ``<experiment>_<suffix>.png``,
drawn by a drawing of :data:`DRAWINGS` or by the experiment's own function):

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
``*_error.png``             (ours, noise) the true error and the samples against the
                            sensor noise sigma, ours beside the peers
``<name>.png``              (ours, carry-over) samples along a path, a learning curve,
                            samples against the number of joints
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

from ..experiment import registry  # noqa: E402
from ..rows import example_row  # noqa: E402
from .ablation import plot_ablation_accumulated, plot_ablation_budget, plot_ablation_policy  # noqa: E402
from .arm import PER_SECTION, arm_points, plot_arm  # noqa: E402
from .carryover import plot_many_joints, plot_many_targets, plot_trajectory  # noqa: E402
from .miscalibration import plot_miscalibration  # noqa: E402
from .noise import plot_noise  # noqa: E402
from .paper import (plot_accumulated_reward, plot_best_reward, plot_error_histogram, plot_example,  # noqa: E402
                    plot_grid_heatmap, plot_repeat_workspace, plot_shapes, plot_workspace)

__all__ = [
    "DRAWINGS",
    "PER_SECTION",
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
    "plot_many_joints",
    "plot_many_targets",
    "plot_miscalibration",
    "plot_noise",
    "plot_repeat_workspace",
    "plot_shapes",
    "plot_trajectory",
    "plot_workspace",
]


def _example(doc: Mapping, path, timings: Mapping) -> str:
    wall = (timings.get(f"{doc['experiment']}_example") or {}).get("wall_s")
    return plot_example(example_row(doc["rows"]), path, wall_s=wall)


def _variant_histogram(doc: Mapping, path, timings: Mapping) -> str:
    groups = {v: [r for r in doc["rows"] if r.get("variant") == v] for v in doc["summary"]["variants"]}
    return plot_error_histogram(groups, path)


#: The drawings that experiment records name: draw(doc, path, timings) -> path.
DRAWINGS: dict[str, Callable[[Mapping, Path, Mapping], str]] = {
    "grid_heatmap": lambda doc, path, timings: plot_grid_heatmap(doc["summary"], path),
    "workspace": lambda doc, path, timings: plot_workspace(doc["rows"], path),
    "shapes": lambda doc, path, timings: plot_shapes(doc["rows"], path),
    "example": _example,
    "policy": lambda doc, path, timings: plot_best_reward(doc["rows"], path),
    "accumulated_reward": lambda doc, path, timings: plot_accumulated_reward(doc["rows"], path),
    "error_histogram": lambda doc, path, timings: plot_error_histogram({doc["experiment"]: doc["rows"]}, path),
    "repeat_workspace": lambda doc, path, timings: plot_repeat_workspace(doc["rows"], path),
    "ablation_accumulated_reward": lambda doc, path, timings: plot_ablation_accumulated(doc, path),
    "ablation_policy": lambda doc, path, timings: plot_ablation_policy(doc, path),
    "ablation_budget": lambda doc, path, timings: plot_ablation_budget(doc, path),
    "ablation_error_histogram": _variant_histogram,
    "miscalibration": lambda doc, path, timings: plot_miscalibration(doc, path),
    "noise": lambda doc, path, timings: plot_noise(doc, path),
    "trajectory": lambda doc, path, timings: plot_trajectory(doc, path),
    "many_targets": lambda doc, path, timings: plot_many_targets(doc, path),
    "many_joints": lambda doc, path, timings: plot_many_joints(doc, path),
}


def _draw(figure: registry.Figure) -> Callable[[Mapping, Path, Mapping], str]:
    if callable(figure.draw):
        return figure.draw
    if figure.draw not in DRAWINGS:
        raise ValueError(f"figure {figure.suffix!r} names the drawing {figure.draw!r}; drawings: "
                         f"{', '.join(DRAWINGS)}")
    return DRAWINGS[figure.draw]


def _result_docs(src: Path, only: Sequence[str] | None) -> list[dict]:
    docs = []
    for p in sorted(src.glob("*.json")):
        try:
            doc = json.loads(p.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError):
            continue
        if isinstance(doc, dict) and "kind" in doc and "rows" in doc and doc["rows"]:
            if only is None or doc.get("experiment") in only:
                docs.append(doc)
    return docs


def make_all(results_dir, out_dir=None, *, timings: Mapping | None = None, only: Sequence[str] | None = None,
             claim: Callable[[Path], None] | None = None) -> list[str]:
    """Draws every figure the result JSON files in results_dir allow (only those of the
    experiments named in `only`, if given): for each file, the figures its experiment's
    record declares; returns the PNG paths. claim(path), if given, is called before each
    figure is written (and may refuse it by raising)."""
    src = Path(results_dir)
    out_base = Path(out_dir) if out_dir is not None else src
    if timings is None:
        tp = src / "timings.json"
        timings = json.loads(tp.read_text()) if tp.is_file() else {}
    written: list[str] = []
    for doc in _result_docs(src, only):
        experiment = registry.by_kind(doc["kind"])
        for figure in experiment.figures if experiment else ():
            if figure.only_if is not None and not figure.only_if(doc):
                continue
            path = out_base / figure.file(doc["experiment"])
            if claim is not None:
                claim(path)
            written.append(_draw(figure)(doc, path, timings))
    return written
