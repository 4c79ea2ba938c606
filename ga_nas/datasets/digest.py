"""A data set's digest: what lets a resume on another machine tell "the same data, in other last
bits" from "other data".

The fingerprint (:func:`ga_nas.datasets.io.fingerprint`) hashes every bit: data generated again
from a tyre or vehicle model on a CPU whose numpy or libm take another code path (AVX-512 against
AVX2, another glibc) gets another fingerprint, although no value moved by more than a few units
in the last place. The digest records, per column, what survives such a change:

* numeric columns: the number of NaN, the smallest and largest value, and :data:`SKETCHES`
  weighted sums ``s_j = sum_i w_ij x_i`` with pseudo-random weights ``w_ij`` in [-1, 1] (drawn
  from a fixed seed, the same on every machine), each with its magnitude
  ``m_j = sum_i |w_ij| |x_i|``;
* text and boolean columns: a SHA-256 of their values (these are exact on every machine).

Two digests agree (:func:`compare_digests`) when the columns, their kinds and the number of
rows are the same, text columns hash the same, and every numeric figure agrees within
:data:`DIGEST_RTOL` of the column's magnitude: ``|s_j - s'_j| <= rtol * m_j``, ``|min - min'|``
and ``|max - max'| <= rtol * max|x|``. Last-bit differences (relative 1e-16 per value) move a sum
by far less; any other change to a column moves at least one of its sums by about the change
times its weight, so a single value that moves by more than about ``rtol * n * mean|x|`` (for
10 000 rows and the default, 1e-5 of the column's mean magnitude) is detected.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

DIGEST_VERSION = 1
#: Weighted sums per numeric column.
SKETCHES = 4
#: The tolerance of a comparison, relative to a column's magnitude.
DIGEST_RTOL = 1e-9
_SEED = 0x6761_6E61  # "gana"


def _weights(n: int) -> np.ndarray:
    # PCG64 and its uniform doubles are integer arithmetic: the same weights on every machine
    return np.random.Generator(np.random.PCG64(_SEED)).uniform(-1.0, 1.0, size=(n, SKETCHES))


def data_digest(frame: pd.DataFrame) -> dict[str, Any]:
    """The digest of ``frame`` (see the module docstring), a JSON-able mapping."""
    from ga_nas.datasets.io import column_kind

    n = len(frame)
    weights = _weights(n)
    columns: dict[str, Any] = {}
    for name in frame.columns:
        values = frame[name]
        kind = column_kind(values)
        if kind == "number":
            x = values.to_numpy(dtype=np.float64, na_value=np.nan)
            nan = np.isnan(x)
            x = np.where(nan, 0.0, x)
            sums = x @ weights
            magnitude = np.abs(x) @ np.abs(weights)
            columns[str(name)] = {
                "kind": kind, "nan": int(nan.sum()),
                "min": float(x[~nan].min()) if (~nan).any() else None,
                "max": float(x[~nan].max()) if (~nan).any() else None,
                "sums": [float(v) for v in sums], "magnitudes": [float(v) for v in magnitude],
            }
        else:
            h = hashlib.sha256()
            for value in values.astype(object).tolist():
                text = "\0missing" if value is None or (isinstance(value, float) and value != value) else str(value)
                h.update(text.encode("utf-8") + b"\0")
            columns[str(name)] = {"kind": kind, "sha256": h.hexdigest()}
    return {"version": DIGEST_VERSION, "rows": n, "columns": columns}


@dataclass(frozen=True)
class DigestComparison:
    """The outcome of comparing two digests.

    Attributes:
        agrees: the data agree within ``rtol``.
        rtol: the tolerance it was compared with.
        worst: the largest difference found, relative to its column's magnitude.
        worst_column: the column of ``worst`` (``None`` when every figure is equal).
        problems: what differs beyond the tolerance (empty when ``agrees``).
    """

    agrees: bool
    rtol: float
    worst: float = 0.0
    worst_column: str | None = None
    problems: tuple[str, ...] = ()

    def describe(self) -> str:
        if not self.agrees:
            return "; ".join(self.problems)
        if self.worst_column is None:
            return "every figure of the digest is equal"
        return (f"the largest difference is {self.worst:.2g} of column {self.worst_column!r}'s magnitude "
                f"(tolerance {self.rtol:g})")


def compare_digests(recorded: Mapping[str, Any], current: Mapping[str, Any], *, rtol: float = DIGEST_RTOL) -> DigestComparison:
    """Whether ``current`` is the data of ``recorded`` within ``rtol`` (see the module docstring)."""
    problems: list[str] = []
    if recorded.get("version") != DIGEST_VERSION:
        return DigestComparison(False, rtol, problems=(f"digest version {recorded.get('version')!r} is not supported",))
    if recorded.get("rows") != current.get("rows"):
        problems.append(f"{current.get('rows')} rows, the run had {recorded.get('rows')}")
    old_cols, new_cols = recorded.get("columns", {}), current.get("columns", {})
    if list(old_cols) != list(new_cols):
        problems.append(f"columns {list(new_cols)}, the run had {list(old_cols)}")
    worst, worst_column = 0.0, None
    for name in old_cols:
        old, new = old_cols[name], new_cols.get(name)
        if new is None or problems:
            continue
        if old.get("kind") != new.get("kind"):
            problems.append(f"column {name!r} is {new.get('kind')}, it was {old.get('kind')}")
        elif old["kind"] != "number":
            if old.get("sha256") != new.get("sha256"):
                problems.append(f"column {name!r} holds other values")
        elif old.get("nan") != new.get("nan"):
            problems.append(f"column {name!r} has {new.get('nan')} NaN, it had {old.get('nan')}")
        else:
            deviation = _deviation(old, new)
            if deviation > worst:
                worst, worst_column = deviation, str(name)
            if deviation > rtol:
                problems.append(f"column {name!r} differs by {deviation:.2g} of its magnitude (tolerance {rtol:g})")
    return DigestComparison(not problems, rtol, worst, worst_column, tuple(problems))


def _deviation(old: Mapping[str, Any], new: Mapping[str, Any]) -> float:
    """The largest difference of two numeric columns' figures, relative to their magnitudes."""
    out = 0.0
    scale = max(abs(old["min"] or 0.0), abs(old["max"] or 0.0))
    for part in ("min", "max"):
        a, b = old.get(part), new.get(part)
        if (a is None) != (b is None):
            return float("inf")
        if a is not None and a != b:
            out = max(out, abs(a - b) / scale if scale > 0 else float("inf"))
    for a, b, m in zip(old["sums"], new["sums"], old["magnitudes"], strict=True):
        if a != b:
            out = max(out, abs(a - b) / m if m > 0 else float("inf"))
    return out


__all__ = ["DIGEST_RTOL", "DIGEST_VERSION", "DigestComparison", "compare_digests", "data_digest"]
