"""The filter's lag (Pasterkamp 1997, Sec. 5.4.4: "the phase lag of this filter is variable.
Tuning of this filter is a trade off between accuracy and phase lag").

For every series (manoeuvre and wheel) the rows are cut into **segments** of one surface: a
new segment starts where the surface label (the road's friction level, column ``mu_road`` or
else ``friction``) changes, and at the start of the series (where the filter starts from its
``initial`` value, 1.0 by default). Per segment and tolerance ``tol`` (0.05 and 0.1):

A run of one value shorter than ``MIN_RUN`` (25) rows is a transition (the wheel crossing from
one lane to the other, where the label ramps) and belongs to the next segment, so that the lag
counts from the first row off the old surface.

- **lag** -- the number of samples from the segment's first row until the filtered friction
  coefficient *stays* within ``tol`` of the true one (``|mu_filtered - mu| <= tol`` from that
  row to the segment's end), and the same in seconds where the data has a time column ``t``;
  ``None`` where it is outside at the segment's last row (not settled). 0: within from the
  first row on. The true ``mu`` is the row's label (the tyre's friction coefficient on the
  new surface, which varies a little with the load);
- **steady-state error** -- per surface, the mean ``|mu_filtered - mu|`` over the rows of its
  segments from the lag to within the largest tolerance on (segments that never settle add no
  rows and are counted as ``unsettled``).

A change of surface is a segment other than a series' first; the first is reported too, as a
``start`` (the lag from the filter's start value).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

#: The tolerances of the lag, as ``ga-nas evaluate`` reports them.
LAG_TOLERANCES: tuple[float, ...] = (0.05, 0.1)
#: Columns that label the surface, the first present is used.
SURFACE_COLUMNS: tuple[str, ...] = ("mu_road", "friction")
#: Runs of one surface value shorter than this many rows are transitions (see :func:`segments`).
MIN_RUN = 25


def settle_index(error: np.ndarray, tol: float) -> int | None:
    """The first position from which ``error`` (absolute, shape (n,)) stays ``<= tol`` to the
    end; ``None`` where its last value is above ``tol`` (or ``error`` is empty)."""
    outside = np.flatnonzero(~(error <= tol))
    if len(error) == 0 or (len(outside) and outside[-1] == len(error) - 1):
        return None
    return int(outside[-1]) + 1 if len(outside) else 0


def surface_column(frame: pd.DataFrame) -> str | None:
    """The column that labels the surface (:data:`SURFACE_COLUMNS`), ``None`` if none."""
    return next((c for c in SURFACE_COLUMNS if c in frame.columns), None)


def segments(surface: np.ndarray, codes: np.ndarray | None, min_run: int = MIN_RUN) -> list[tuple[int, np.ndarray]]:
    """``(series code, row positions)`` of each segment of one surface, in row order within
    each series (see the module docstring). A run of one surface value shorter than
    ``min_run`` rows is a transition (a wheel crossing from one lane to the other): it belongs
    to the segment of the next plateau, or to the previous one at the end of a series."""
    n = len(surface)
    codes = np.zeros(n, dtype=np.intp) if codes is None else codes
    out = []
    for code in pd.unique(codes):
        rows = np.flatnonzero(codes == code)
        s = surface[rows]
        starts = np.flatnonzero(np.r_[True, s[1:] != s[:-1]])
        lengths = np.diff(np.r_[starts, len(rows)])
        plateaus = [int(a) for a, m in zip(starts, lengths, strict=True) if m >= min_run]
        if not plateaus:
            out.append((int(code), rows))
            continue
        # a segment starts after the previous plateau ends (where its transition begins)
        bounds = [0]
        for prev, nxt in zip(plateaus, plateaus[1:], strict=False):
            k = int(np.searchsorted(starts, prev)) + 1  # the run after the previous plateau
            bounds.append(int(starts[k]) if k < len(starts) and starts[k] <= nxt else nxt)
        for a, b in zip(bounds, [*bounds[1:], len(rows)], strict=True):
            out.append((int(code), rows[a:b]))
    return out


def _plateau_value(surface: np.ndarray, rows: np.ndarray, min_run: int) -> float:
    """The surface value of a segment: that of its (first) run of at least ``min_run`` rows."""
    s = surface[rows]
    starts = np.flatnonzero(np.r_[True, s[1:] != s[:-1]])
    lengths = np.diff(np.r_[starts, len(rows)])
    long = np.flatnonzero(lengths >= min_run)
    return float(s[starts[long[0]]] if len(long) else s[-1])


def filter_lag(
    truth: pd.DataFrame,
    estimates: pd.DataFrame,
    codes: np.ndarray | None,
    *,
    tolerances: Sequence[float] = LAG_TOLERANCES,
    names: Sequence[str] | None = None,
    min_run: int = MIN_RUN,
) -> dict[str, Any] | None:
    """The lag and the steady-state error of ``estimates["mu_filtered"]`` against ``truth``
    (``mu``, a surface column, optionally ``t``; rows aligned), JSON-ready; ``None`` where the
    data has no surface column or the estimates no filter. ``codes``: the series of each row
    (:func:`~ga_nas.estimator.base.series_codes`); ``names``: a name per code, for the report."""
    column = surface_column(truth)
    if column is None or "mu_filtered" not in estimates.columns or "mu" not in truth.columns:
        return None
    surface = truth[column].to_numpy(dtype=np.float64)
    error = np.abs(estimates["mu_filtered"].to_numpy(dtype=np.float64) - truth["mu"].to_numpy(dtype=np.float64))
    t = truth["t"].to_numpy(dtype=np.float64) if "t" in truth.columns else None
    loosest = max(tolerances)
    changes, steady = [], {}
    previous: dict[int, float] = {}
    for code, rows in segments(surface, codes, min_run):
        level = _plateau_value(surface, rows, min_run)
        entry: dict[str, Any] = {
            "series": names[code] if names is not None else code,
            "kind": "change" if code in previous else "start",
            "from": previous.get(code), "to": level, "rows": len(rows),
            "t": None if t is None else float(t[rows[0]]),
            "duration_s": None if t is None else float(t[rows[-1]] - t[rows[0]]), "lag": {},
        }
        for tol in tolerances:
            k = settle_index(error[rows], tol)
            entry["lag"][f"{tol:g}"] = {"samples": k,
                                        "s": None if (k is None or t is None) else float(t[rows[k]] - t[rows[0]])}
        previous[code] = level
        changes.append(entry)
        k = entry["lag"][f"{loosest:g}"]["samples"]
        acc = steady.setdefault(level, {"rows": 0, "sum": 0.0, "unsettled": 0})
        if k is None:
            acc["unsettled"] += 1
        else:
            acc["rows"] += len(rows) - k
            acc["sum"] += float(error[rows[k:]].sum())
    return {
        "surface_column": column,
        "tolerances": [float(x) for x in tolerances],
        "segments": changes,
        "steady_state": [
            {"surface": s, "rows": a["rows"], "unsettled": a["unsettled"],
             "mu_filtered_mean_abs_error": a["sum"] / a["rows"] if a["rows"] else None}
            for s, a in sorted(steady.items())
        ],
    }


def series_names(frame: pd.DataFrame, codes: np.ndarray | None, columns: Sequence[str] = ("manoeuvre", "wheel")) -> list[str]:
    """A name per series code: the values of ``columns`` (those ``frame`` has) at its first row."""
    if codes is None or len(codes) == 0:
        return ["all"]
    present = [c for c in columns if c in frame.columns]
    names = []
    for code in range(int(codes.max()) + 1):
        first = int(np.flatnonzero(codes == code)[0]) if (codes == code).any() else None
        parts = [str(frame[c].iloc[first]) for c in present] if first is not None else []
        names.append("/".join(parts) if parts else str(code))
    return names


def lag_summary(lag: dict[str, Any]) -> dict[str, Any]:
    """Per tolerance, over the changes of surface (not the starts): the count, how many settled,
    and the mean and largest lag in samples (and seconds where known)."""
    out = {}
    changes = [s for s in lag["segments"] if s["kind"] == "change"]
    for tol in lag["tolerances"]:
        key = f"{tol:g}"
        samples = [s["lag"][key]["samples"] for s in changes if s["lag"][key]["samples"] is not None]
        seconds = [s["lag"][key]["s"] for s in changes if s["lag"][key]["s"] is not None]
        out[key] = {
            "changes": len(changes), "settled": len(samples),
            "mean_samples": float(np.mean(samples)) if samples else None,
            "max_samples": int(max(samples)) if samples else None,
            "mean_s": float(np.mean(seconds)) if seconds else None,
            "max_s": float(max(seconds)) if seconds else None,
        }
    return out


__all__ = ["LAG_TOLERANCES", "MIN_RUN", "SURFACE_COLUMNS", "filter_lag", "lag_summary", "segments", "series_names", "settle_index", "surface_column"]
