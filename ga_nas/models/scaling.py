"""Scaling of network inputs and outputs: min-max to [-1, 1] (MATLAB ``mapminmax``) or
standardisation (``mapstd``), fitted on the training split and stored with the model.

``minmax``:   ``s = (x - min) * 2 / (max - min) - 1``     (mapminmax with ymin = -1, ymax = 1)
``standard``: ``s = (x - mean) / std``                    (population std, ddof = 0)

**Constant columns.** ``mapminmax`` alone gives a zero-range row the gain 1 and the offset
``ymin``, which passes the raw values through unchanged (a constant Fz = 4000 N would reach
the tanh units as 4000). MATLAB's networks avoid that by running ``removeconstantrows``
before ``mapminmax``: the constant row is dropped from the inputs, and on the outputs
reinserted as the constant. We keep the column (the network's shape follows the
architecture) and give it exactly that meaning: a constant input column scales to 0 whatever
its value (the prediction does not depend on it), and a constant output column unscales to
its constant whatever the network says. A column is constant when ``max == min``
(``std == 0``); a range below ``1e-12`` of the column's magnitude is snapped to that at fit
time, so the stored statistics alone say which columns are constant.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

SCALING_KINDS: tuple[str, ...] = ("minmax", "standard")
ScalingKind = Literal["minmax", "standard"]

_RELATIVE_CONSTANT = 1e-12
_ABSOLUTE_CONSTANT = 1e-300  # below this a range has no finite reciprocal gain


@dataclass(frozen=True, eq=False)
class Scaler:
    """Per-column affine scaling, ``s = (x - offset) * gain + target_offset``.

    Attributes:
        kind: ``"minmax"`` or ``"standard"``.
        first: per-column ``min`` (minmax) or ``mean`` (standard), shape ``(n_columns,)``.
        second: per-column ``max`` (minmax) or ``std`` (standard), shape ``(n_columns,)``.
    """

    kind: ScalingKind
    first: np.ndarray
    second: np.ndarray
    constant: np.ndarray = field(init=False, repr=False)
    _gain: np.ndarray = field(init=False, repr=False)
    _inv_gain: np.ndarray = field(init=False, repr=False)
    _target_offset: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in SCALING_KINDS:
            raise ValueError(f"unknown scaling kind {self.kind!r}; allowed: {', '.join(SCALING_KINDS)}")
        first = _frozen_vector(self.first, "first")
        second = _frozen_vector(self.second, "second")
        if first.shape != second.shape:
            raise ValueError(f"scaling statistics differ in length: {first.shape[0]} vs {second.shape[0]}")
        if not (np.all(np.isfinite(first)) and np.all(np.isfinite(second))):
            raise ValueError("scaling statistics must be finite")
        if self.kind == "minmax":
            if np.any(second < first):
                raise ValueError("minmax scaling: max below min in some column")
            constant = second == first
            spread = np.where(constant, 1.0, second - first)
            with np.errstate(over="ignore", divide="ignore"):
                gain = np.where(constant, 0.0, 2.0 / spread)
            inv_gain = np.where(constant, 0.0, spread / 2.0)
            target_offset = np.where(constant, 0.0, -1.0)
        else:
            if np.any(second < 0):
                raise ValueError("standard scaling: negative std in some column")
            constant = second == 0
            spread = np.where(constant, 1.0, second)
            with np.errstate(over="ignore", divide="ignore"):
                gain = np.where(constant, 0.0, 1.0 / spread)
            inv_gain = np.where(constant, 0.0, spread)
            target_offset = np.zeros_like(first)
        if not np.all(np.isfinite(gain)) or not np.all(np.isfinite(spread)):
            raise ValueError(f"{self.kind} scaling: a column's range is too small to scale (below {_ABSOLUTE_CONSTANT})")
        for name, value in (
            ("first", first),
            ("second", second),
            ("constant", constant),
            ("_gain", gain),
            ("_inv_gain", inv_gain),
            ("_target_offset", target_offset),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    # -- construction -------------------------------------------------------------------
    @classmethod
    def fit(cls, kind: ScalingKind, x: np.ndarray) -> Scaler:
        """Fit on ``x`` of shape ``(n_samples, n_columns)``; ``n_samples >= 1``, finite values."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] == 0:
            raise ValueError(f"scaling needs a non-empty 2-D array, got shape {x.shape}")
        if kind == "minmax":
            lo, hi = x.min(axis=0), x.max(axis=0)
            tiny = (hi - lo) <= np.maximum(_RELATIVE_CONSTANT * np.maximum(np.abs(lo), np.abs(hi)), _ABSOLUTE_CONSTANT)
            hi = np.where(tiny, lo, hi)
            return cls(kind, lo, hi)
        if kind == "standard":
            mean, std = x.mean(axis=0), x.std(axis=0)
            std = np.where(std <= np.maximum(_RELATIVE_CONSTANT * np.abs(mean), _ABSOLUTE_CONSTANT), 0.0, std)
            return cls(kind, mean, std)
        raise ValueError(f"unknown scaling kind {kind!r}; allowed: {', '.join(SCALING_KINDS)}")

    @property
    def n_columns(self) -> int:
        return int(self.first.shape[0])

    @property
    def stat_names(self) -> tuple[str, str]:
        return ("min", "max") if self.kind == "minmax" else ("mean", "std")

    # -- use ----------------------------------------------------------------------------
    def transform(self, x: np.ndarray) -> np.ndarray:
        """Original units -> scaled; ``x`` has shape ``(n, n_columns)``."""
        x = np.asarray(x, dtype=np.float64)
        return (x - self.first) * self._gain + self._target_offset

    def inverse(self, s: np.ndarray) -> np.ndarray:
        """Scaled -> original units; a constant column returns its constant."""
        s = np.asarray(s, dtype=np.float64)
        return (s - self._target_offset) * self._inv_gain + self.first

    @property
    def unit_factor(self) -> np.ndarray:
        """``dx/ds`` per column: multiplies a scaled error into original units (0 if constant)."""
        return self._inv_gain

    def affine(self) -> tuple[np.ndarray, np.ndarray]:
        """``(gain, bias)`` with ``s = x * gain + bias`` (for folding into a first layer)."""
        return self._gain.copy(), self._target_offset - self.first * self._gain

    # -- persistence --------------------------------------------------------------------
    def stats_to_json(self) -> dict[str, list[float]]:
        a, b = self.stat_names
        return {a: [float(v) for v in self.first], b: [float(v) for v in self.second]}

    @classmethod
    def stats_from_json(cls, kind: ScalingKind, data: Mapping[str, Any]) -> Scaler:
        a, b = ("min", "max") if kind == "minmax" else ("mean", "std")
        return cls(kind, np.asarray(data[a], dtype=np.float64), np.asarray(data[b], dtype=np.float64))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scaler):
            return NotImplemented
        return (
            self.kind == other.kind
            and np.array_equal(self.first, other.first)
            and np.array_equal(self.second, other.second)
        )

    def __hash__(self) -> int:
        return hash((self.kind, self.first.tobytes(), self.second.tobytes()))


def _frozen_vector(values: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    arr = np.array(values, dtype=np.float64, copy=True)
    if arr.ndim != 1:
        raise ValueError(f"scaling {name}: expected a vector, got shape {arr.shape}")
    return arr
