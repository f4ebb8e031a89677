"""What a report section reads: the result files of one directory (:class:`Source`).

A section reads only the files (the ``<name>.json`` of each experiment, ``timings.json``,
the figures beside them), never a live result, so ``python -m marl_ik_cpp plot DIR``
rewrites the report from the files alone. A figure is named through the record of the
experiment that draws it (:class:`~marl_ik_cpp.experiment.registry.Figure`), so the
report links exactly the files that :mod:`marl_ik_cpp.plots` writes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

from ..experiment import registry

__all__ = ["Source", "cfg_line", "load_data"]

_DATA = Path(__file__).with_name("data")


def load_data(name: str):
    """A data file of the report (report/data/<name>.json): numbers quoted or measured elsewhere."""
    return json.loads((_DATA / f"{name}.json").read_text(encoding="utf-8"))


class Source:
    """The result files of a directory: ``doc(name)``, ``docs_of_kind(kind)``, the timings,
    and the Markdown of a figure (``figure``)."""

    def __init__(self, path, timings: Mapping | None = None) -> None:
        self.path = Path(path)
        if timings is None:
            tp = self.path / "timings.json"
            timings = json.loads(tp.read_text()) if tp.is_file() else {}
        self.timings = timings
        self._docs: dict[str, dict | None] = {}

    @classmethod
    def of(cls, src, timings: Mapping | None = None) -> "Source":
        """`src` if it is a Source, else the Source of the directory `src` (with these timings)."""
        return src if isinstance(src, Source) else cls(src, timings)

    def doc(self, name: str) -> dict | None:
        """The result file <name>.json, or None."""
        if name not in self._docs:
            p = self.path / f"{name}.json"
            self._docs[name] = json.loads(p.read_text()) if p.is_file() else None
        return self._docs[name]

    def docs_of_kind(self, kind: str) -> list[dict]:
        """The result files (with rows) of experiments of this kind, by file name."""
        out = []
        for p in sorted(self.path.glob("*.json")):
            try:
                doc = json.loads(p.read_text())
            except (OSError, ValueError):
                continue
            if isinstance(doc, dict) and doc.get("kind") == kind and doc.get("rows"):
                out.append(doc)
        return out

    def time(self, name: str) -> str:
        """The wall time of `name` in timings.json ("12.3 s"), or "-"."""
        v = self.timings.get(name)
        return "-" if not v else f"{v['wall_s']:.1f} s"

    def image(self, file: str, alt: str) -> str:
        """Markdown of a figure file beside the report, or a note that it was not drawn."""
        return f"![{alt}]({file})" if (self.path / file).is_file() else f"*({file} not drawn)*"

    def figure(self, name: str, kind: str, suffix: str, alt: str) -> str:
        """Markdown of figure `suffix` of experiment `name` (of this kind), as its record names it."""
        experiment = registry.by_kind(kind)
        if experiment is None:
            raise KeyError(f"no experiment of kind {kind!r} is registered")
        return self.image(experiment.figure(suffix).file(name), alt)


def cfg_line(cfg: Mapping) -> str:
    """The fields of a solver config in one line of text."""
    tiles = "x".join(str(t) for t in cfg["tiles"])
    return (f"T = {cfg['tilings']}, tiles {tiles}, offsets {cfg['offsets']}, ranges {cfg['ranges']}, "
            f"alpha = {cfg['alpha']:g}, epsilon = {cfg['epsilon']:g}, lambda = {cfg['lambda_']:g}, "
            f"gamma = {cfg['gamma']:g}, {cfg['trace_mode']} traces, {len(cfg['actions'])} actions, "
            f"{cfg['episodes']} episodes x {cfg['steps']} steps, radius {1000 * cfg['target_radius']:g} mm, "
            f"reward quantum {1000 * cfg['reward_quantum']:g} mm, K = {cfg['greedy_after']}")
