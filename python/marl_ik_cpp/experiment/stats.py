"""The statistics of the experiments, computed row by row in memory that does not grow
with the number of rows.

Definitions: "reached" is error <= target_radius (the closest pose the solve found
is within the radius); "converged" is the solver's status (a greedy episode reached
the goal). Errors are in mm; means and standard deviations (sample, ddof = 1) of the
error are over the reached rows, as the paper reports its accuracy of the reached
points. Episodes are averaged over converged rows.

:class:`Series` holds the numbers of one statistic. Up to :data:`KEEP_VALUES` numbers it
keeps them and gives NumPy's ``mean()`` and ``std(ddof=1)`` of them (the results of
earlier versions, bit for bit); beyond that it drops them and gives the exactly rounded
mean and standard deviation from the sums of the values and of their squares, which it
keeps as exact integers all along. Either way the memory is bounded and the result
depends only on the numbers in their order, not on how a run was split (resumed,
batched, on Ray); the two agree to within a few units in the last place.
"""

from __future__ import annotations

import math
from array import array
from typing import Iterable, Mapping, Sequence

import numpy as np

__all__ = ["BudgetCurve", "Series", "Summary", "budget_curve", "first_goal_episode", "summarize"]

#: Every finite double is an integer multiple of 2**-1074; with this many fraction bits
#: the sums below are exact integers.
_SHIFT = 1100
#: A Series keeps at most this many numbers (8 bytes each) to compute with NumPy.
KEEP_VALUES = 1 << 16
#: The statuses that a summary counts (in this order).
STATUSES = ("converged", "reached", "not_reached", "diverged")


class Series:
    """Count, mean, sample standard deviation (ddof = 1) and maximum of numbers added one at a
    time (see the module docstring)."""

    __slots__ = ("n", "max", "_values", "_s1", "_s2", "_nan", "_pos_inf", "_neg_inf")

    def __init__(self, values: Iterable[float] = ()) -> None:
        self.n = 0
        self.max: float | None = None
        self._values: array | None = array("d")
        self._s1 = self._s2 = 0  # sum of x and of x**2, scaled by 2**_SHIFT and 2**(2 * _SHIFT)
        self._nan = self._pos_inf = self._neg_inf = 0
        for v in values:
            self.add(v)

    def add(self, value: float) -> None:
        x = float(value)
        self.n += 1
        if self._values is not None:
            if len(self._values) < KEEP_VALUES:
                self._values.append(x)
            else:
                self._values = None
        if self.max is None or x > self.max:  # as max() does
            self.max = x
        if math.isfinite(x):
            p, q = x.as_integer_ratio()  # q is a power of two, at most 2**1074
            shift = _SHIFT - (q.bit_length() - 1)
            self._s1 += p << shift
            self._s2 += (p * p) << (2 * shift)
        elif math.isnan(x):
            self._nan += 1
        elif x > 0:
            self._pos_inf += 1
        else:
            self._neg_inf += 1

    def _nonfinite_mean(self) -> float | None:
        if self._nan or (self._pos_inf and self._neg_inf):
            return math.nan
        if self._pos_inf or self._neg_inf:
            return math.inf if self._pos_inf else -math.inf
        return None

    def mean(self) -> float | None:
        """The mean (None without values)."""
        if self.n == 0:
            return None
        if self._values is not None:
            return float(np.asarray(self._values).mean())
        special = self._nonfinite_mean()
        return special if special is not None else self._s1 / (self.n << _SHIFT)

    def sd(self) -> float | None:
        """The sample standard deviation: None without values, 0.0 for one value."""
        if self.n == 0:
            return None
        if self.n == 1:
            return 0.0
        if self._values is not None:
            return float(np.asarray(self._values).std(ddof=1))
        if self._nonfinite_mean() is not None:
            return math.nan
        var = (self.n * self._s2 - self._s1 * self._s1) / ((self.n * (self.n - 1)) << (2 * _SHIFT))
        return math.sqrt(var)


class Summary:
    """The counts and means of a set of rows (:func:`summarize`), row by row."""

    def __init__(self) -> None:
        self.n = 0
        self.reached = 0
        self.converged = 0
        self.statuses = dict.fromkeys(STATUSES, 0)
        self.error_reached = Series()
        self.error_all = Series()
        self.episodes_converged = Series()
        self.episodes_all = Series()
        self.actions = Series()
        self.accumulated = Series()

    def add(self, row: Mapping) -> None:
        self.n += 1
        error_mm = 1000.0 * row["error"]
        if row["reached"]:
            self.reached += 1
            self.error_reached.add(error_mm)
        if row["converged"]:
            self.converged += 1
            self.episodes_converged.add(row["episodes"])
        if row["status"] in self.statuses:
            self.statuses[row["status"]] += 1
        self.error_all.add(error_mm)
        self.episodes_all.add(row["episodes"])
        self.actions.add(row["actions"])
        self.accumulated.add(row["accumulated_abs_reward"])

    def result(self) -> dict:
        return {
            "n": self.n,
            "reached": self.reached,
            "converged": self.converged,
            "statuses": dict(self.statuses),
            "error_mm_mean": self.error_reached.mean(),
            "error_mm_sd": self.error_reached.sd(),
            "error_mm_mean_all": self.error_all.mean(),
            "error_mm_sd_all": self.error_all.sd(),
            "error_mm_max_reached": self.error_reached.max,
            "episodes_mean": self.episodes_converged.mean(),
            "episodes_sd": self.episodes_converged.sd(),
            "episodes_mean_all": self.episodes_all.mean(),
            "actions_mean": self.actions.mean(),
            "accumulated_abs_reward_mean": self.accumulated.mean(),
        }


def summarize(rows: Iterable[Mapping]) -> dict:
    """Counts and means of a set of rows (see the module docstring for the definitions)."""
    s = Summary()
    for r in rows:
        s.add(r)
    return s.result()


def first_goal_episode(row: Mapping) -> int | None:
    """1-based episode in which the goal was first reached, or None (0 if the rest pose is inside)."""
    if "history" not in row:
        raise ValueError("budget_curve needs rows with their history")
    hits = row["history"]["reached_goal"]
    for k, hit in enumerate(hits):
        if hit:
            return k + 1
    return 0 if row["reached"] and not hits else None


class BudgetCurve:
    """Goals converged / reached within each episode budget (:func:`budget_curve`), row by row."""

    def __init__(self, budgets: Sequence[int]) -> None:
        self.budgets = list(budgets)
        self.converged = [0] * len(self.budgets)
        self.reached_goal = [0] * len(self.budgets)

    def add(self, row: Mapping) -> None:
        first = first_goal_episode(row)
        for k, b in enumerate(self.budgets):
            self.converged[k] += bool(row["converged"] and row["episodes"] <= b)
            self.reached_goal[k] += first is not None and first <= b

    def result(self) -> dict:
        return {"budgets": list(self.budgets), "converged": list(self.converged),
                "reached_goal": list(self.reached_goal)}


def budget_curve(rows: Iterable[Mapping], budgets: Sequence[int]) -> dict:
    """Goals converged / reached within each episode budget.

    A solve with a smaller episode budget is the same solve cut short (same
    seed, same random stream), so these counts are exactly what runs with
    ``episodes = B`` would give."""
    c = BudgetCurve(budgets)
    for r in rows:
        c.add(r)
    return c.result()
