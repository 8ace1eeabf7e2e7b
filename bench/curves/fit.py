"""The fitted exponent of a cost curve: least squares on log-log axes over the upper part of the range."""
from __future__ import annotations

import dataclasses
import math

import numpy as np


@dataclasses.dataclass(frozen=True)
class Fit:
    exponent: float     # slope of log cost against log x over the upper points
    scale: float        # cost = scale · x^exponent there (for drawing the line)
    x_from: float       # the upper points' range
    x_to: float
    floor_ms: float     # the fixed floor: the cost at the smallest point
    per_unit_ms: float  # (cost at the top − floor) / (x at the top − x at the bottom)

    def at(self, x: float) -> float:
        return self.scale * x ** self.exponent


def upper(xs: list[float]) -> list[int]:
    """Indices of the points in the upper half of the range on a log scale, at least the top two."""
    lo, hi = math.log(min(xs)), math.log(max(xs))
    mid = (lo + hi) / 2
    idx = [i for i, x in enumerate(xs) if math.log(x) >= mid - 1e-9]
    if len(idx) < 2:
        idx = sorted(range(len(xs)), key=lambda i: xs[i])[-2:]
    return sorted(idx, key=lambda i: xs[i])


def fit(xs: list[float], ms: list[float]) -> Fit:
    """xs: the swept quantity (> 0, at least two distinct values); ms: the cost at each."""
    if len(set(xs)) < 2 or min(xs) <= 0 or min(ms) <= 0:
        raise ValueError("a fit needs two or more distinct positive x and positive costs")
    idx = upper(xs)
    lx = np.log([xs[i] for i in idx])
    ly = np.log([ms[i] for i in idx])
    slope, intercept = np.polyfit(lx, ly, 1)
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    lo, hi = order[0], order[-1]
    return Fit(exponent=float(slope), scale=float(math.exp(intercept)), x_from=xs[idx[0]], x_to=xs[idx[-1]],
               floor_ms=ms[lo], per_unit_ms=(ms[hi] - ms[lo]) / (xs[hi] - xs[lo]))
