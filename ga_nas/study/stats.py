"""The two statistics of a study: an interval for a share, and the quartiles of a sample.

- :func:`wilson`: the Wilson score interval of a binomial share (95 %: ``z = 1.959964``). It keeps
  inside [0, 1] and stays sensible at ``k = 0`` or ``k = n`` and for the few trials of a study
  (the normal approximation gives [1, 1] for 10 of 10; Wilson gives [0.72, 1]).
- :func:`summary`: n, median, quartiles, minimum, maximum and mean of a sample; quartiles by
  numpy's default rule (linear interpolation between order statistics, Hyndman and Fan's type 7,
  as R's and pandas' default).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

#: The normal quantile of a two-sided 95 % interval.
Z_95 = 1.959963984540054
INTERVAL = "Wilson score interval, 95 % (z = 1.96)"
QUANTILES = "median and quartiles by linear interpolation (numpy's default, Hyndman-Fan type 7)"


def wilson(share: float, n: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval of a share ``share`` observed in ``n`` trials (``(nan, nan)`` for none)."""
    if n <= 0:
        return math.nan, math.nan
    z2 = z * z
    centre = (share + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(share * (1 - share) / n + z2 / (4 * n * n))
    # the interval holds the share; in floating point its end can fall a rounding short of it
    # (10 of 10: high 0.9999999999999999), which the figures' error bars cannot draw
    return max(0.0, min(share, centre - half)), min(1.0, max(share, centre + half))


def share_row(k: float, n: int, *, trials: int | None = None) -> dict[str, Any]:
    """``k`` of ``n`` with its share and interval; ``trials``: the trials the interval counts
    (default ``n``; a population's share counts its seed once, see ``ga_nas.study.aggregate``)."""
    share = k / n if n else math.nan
    low, high = wilson(share, n if trials is None else trials) if n else (math.nan, math.nan)
    return {"k": k, "n": n, "share": share, "low": low, "high": high}


def summary(values: Iterable[float | int | None]) -> dict[str, Any]:
    """n, median, q1, q3, min, max, mean of the values that are numbers (``None`` where there are none)."""
    sample = np.array([float(v) for v in values if isinstance(v, (int, float)) and math.isfinite(v)], dtype=float)
    if sample.size == 0:
        return {"n": 0, "median": None, "q1": None, "q3": None, "min": None, "max": None, "mean": None}
    q1, median, q3 = np.percentile(sample, [25, 50, 75])
    return {"n": int(sample.size), "median": float(median), "q1": float(q1), "q3": float(q3),
            "min": float(sample.min()), "max": float(sample.max()), "mean": float(sample.mean())}


def finite_or_none(value: float) -> float | None:
    """``value``, or ``None`` for NaN (JSON has no NaN)."""
    return None if value is None or (isinstance(value, float) and not math.isfinite(value)) else value


def plain(doc: Any) -> Any:
    """``doc`` with NaN replaced by ``None`` everywhere (what ``study.json`` and the tables hold)."""
    if isinstance(doc, dict):
        return {k: plain(v) for k, v in doc.items()}
    if isinstance(doc, (list, tuple)):
        return [plain(v) for v in doc]
    if isinstance(doc, float):
        return finite_or_none(doc)
    return doc
