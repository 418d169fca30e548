"""Means with 95 % confidence intervals (Student's t), and paired differences."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

# two-sided 95 % quantiles t_0.975(df), df = 1..30
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
         2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
         2.060, 2.056, 2.052, 2.048, 2.045, 2.042)
_Z975 = 1.959964


def t975(df: int) -> float:
    """t quantile for a two-sided 95 % interval with df degrees of freedom."""
    if df < 1:
        return math.inf
    if df <= len(_T975):
        return _T975[df - 1]
    z = _Z975
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


@dataclass(frozen=True)
class MeanCI:
    mean: float
    low: float
    high: float
    n: int          # finite values used

    def excludes_zero(self) -> bool:
        return self.n > 1 and (self.low > 0 or self.high < 0)

    def text(self, fmt: str = ".3g") -> str:
        if self.n == 0:
            return "-"
        if self.n == 1:
            return f"{self.mean:{fmt}}"
        return f"{self.mean:{fmt}} [{self.low:{fmt}}, {self.high:{fmt}}]"


def mean_ci(values: Iterable[float] | np.ndarray) -> MeanCI:
    """Mean and 95 % CI of the finite values."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = len(v)
    if n == 0:
        return MeanCI(math.nan, math.nan, math.nan, 0)
    m = float(v.mean())
    if n == 1:
        return MeanCI(m, m, m, 1)
    half = t975(n - 1) * float(v.std(ddof=1)) / math.sqrt(n)
    return MeanCI(m, m - half, m + half, n)


def wilson(successes: int, n: int) -> tuple[float, float, float]:
    """A proportion and its 95 % Wilson score interval (rate, low, high); NaNs for n = 0."""
    if n == 0:
        return math.nan, math.nan, math.nan
    z = _Z975
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return p, max(0.0, centre - half), min(1.0, centre + half)
