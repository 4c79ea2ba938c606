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

**Outputs of a bounded activation** (Pasterkamp Sec. 4.3.5: "if bounded activation functions
such as the sigmoid function are used in the output nodes, the output signals need to be scaled
such that they fit in the output range of the activation functions"). A minmax scaler has a
target ``range`` (default ``(-1, 1)``): ``s = (x - min) (hi - lo) / (max - min) + lo``. The
outputs of a network are scaled by :func:`output_scaler`: a linear output as the inputs
(``minmax`` to ``[-1, 1]`` or ``standard``), a bounded one min-max into the middle 80 % of the
activation's range, :data:`OUTPUT_RANGES` (logistic ``[0.1, 0.9]``, tanh ``[-0.8, 0.8]``), so
that the training targets lie inside the range with room to spare for values beyond the
training extremes. The range is stored with the statistics (``"range"`` in ``model.json``);
a file without it has ``[-1, 1]``, the only range before it was recorded.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ga_nas.activations import ACTIVATION_TABLE

SCALING_KINDS: tuple[str, ...] = ("minmax", "standard")
ScalingKind = Literal["minmax", "standard"]

#: Target range of the min-max output scaling per output activation (see the module docstring;
#: from the activation table, ``Activation.target_range``).
OUTPUT_RANGES: dict[str, tuple[float, float]] = {n: a.target_range for n, a in ACTIVATION_TABLE.items()}
DEFAULT_RANGE: tuple[float, float] = (-1.0, 1.0)

_RELATIVE_CONSTANT = 1e-12
_ABSOLUTE_CONSTANT = 1e-300  # below this a range has no finite reciprocal gain


@dataclass(frozen=True, eq=False)
class Scaler:
    """Per-column affine scaling, ``s = (x - offset) * gain + target_offset``.

    Attributes:
        kind: ``"minmax"`` or ``"standard"``.
        first: per-column ``min`` (minmax) or ``mean`` (standard), shape ``(n_columns,)``.
        second: per-column ``max`` (minmax) or ``std`` (standard), shape ``(n_columns,)``.
        range: ``(lo, hi)`` that ``min, max`` map to (minmax only; ``(-1, 1)`` by default).
    """

    kind: ScalingKind
    first: np.ndarray
    second: np.ndarray
    range: tuple[float, float] = DEFAULT_RANGE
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
        try:
            lo, hi = (float(v) for v in self.range)
        except (TypeError, ValueError):
            raise ValueError(f"scaling range must be two numbers (lo, hi); got {self.range!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"scaling range must be finite with lo < hi; got {self.range!r}")
        if self.kind != "minmax" and (lo, hi) != DEFAULT_RANGE:
            raise ValueError(f"a scaling range applies to minmax scaling only, not to {self.kind}")
        object.__setattr__(self, "range", (lo, hi))
        if self.kind == "minmax":
            if np.any(second < first):
                raise ValueError("minmax scaling: max below min in some column")
            constant = second == first
            spread = np.where(constant, 1.0, second - first)
            with np.errstate(over="ignore", divide="ignore"):
                gain = np.where(constant, 0.0, (hi - lo) / spread)
            inv_gain = np.where(constant, 0.0, spread / (hi - lo))
            # a constant column scales to the middle of the range (0 for [-1, 1]) and unscales to its constant
            target_offset = np.where(constant, 0.5 * (lo + hi), lo)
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
    def fit(cls, kind: ScalingKind, x: np.ndarray, *, range: tuple[float, float] = DEFAULT_RANGE) -> Scaler:  # noqa: A002
        """Fit on ``x`` of shape ``(n_samples, n_columns)``; ``n_samples >= 1``, finite values.
        ``range``: the target range of minmax scaling."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] == 0:
            raise ValueError(f"scaling needs a non-empty 2-D array, got shape {x.shape}")
        if kind == "minmax":
            lo, hi = x.min(axis=0), x.max(axis=0)
            tiny = (hi - lo) <= np.maximum(_RELATIVE_CONSTANT * np.maximum(np.abs(lo), np.abs(hi)), _ABSOLUTE_CONSTANT)
            hi = np.where(tiny, lo, hi)
            return cls(kind, lo, hi, range)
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
    def is_default_range(self) -> bool:
        return self.range == DEFAULT_RANGE

    @property
    def unit_factor(self) -> np.ndarray:
        """``dx/ds`` per column: multiplies a scaled error into original units (0 if constant)."""
        return self._inv_gain

    def affine(self) -> tuple[np.ndarray, np.ndarray]:
        """``(gain, bias)`` with ``s = x * gain + bias`` (for folding into a first layer)."""
        return self._gain.copy(), self._target_offset - self.first * self._gain

    # -- persistence --------------------------------------------------------------------
    def stats_to_json(self) -> dict[str, Any]:
        a, b = self.stat_names
        doc: dict[str, Any] = {a: [float(v) for v in self.first], b: [float(v) for v in self.second]}
        if self.kind == "minmax":
            doc["range"] = [self.range[0], self.range[1]]
        return doc

    @classmethod
    def stats_from_json(cls, kind: ScalingKind, data: Mapping[str, Any]) -> Scaler:
        """The scaler of :meth:`stats_to_json`; without ``"range"`` (older files) ``[-1, 1]``."""
        a, b = ("min", "max") if kind == "minmax" else ("mean", "std")
        rng = data.get("range", DEFAULT_RANGE)
        if not (isinstance(rng, (list, tuple)) and len(rng) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in rng)):
            raise ValueError(f"range must be a list of two numbers [lo, hi]; got {rng!r}")
        return cls(kind, np.asarray(data[a], dtype=np.float64), np.asarray(data[b], dtype=np.float64), tuple(rng))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scaler):
            return NotImplemented
        return (
            self.kind == other.kind
            and self.range == other.range
            and np.array_equal(self.first, other.first)
            and np.array_equal(self.second, other.second)
        )

    def __hash__(self) -> int:
        return hash((self.kind, self.range, self.first.tobytes(), self.second.tobytes()))


def output_scaler(kind: ScalingKind, y: np.ndarray, activation: str) -> Scaler:
    """The scaler of a network's outputs for its output ``activation``: a linear output as the
    inputs (``kind``), a bounded one (logistic, tanh) min-max into :data:`OUTPUT_RANGES`."""
    if activation not in ACTIVATION_TABLE:
        raise ValueError(f"no output range for activation {activation!r}; known: {', '.join(OUTPUT_RANGES)}")
    if not ACTIVATION_TABLE[activation].bounded:
        return Scaler.fit(kind, y)
    return Scaler.fit("minmax", y, range=OUTPUT_RANGES[activation])


def _frozen_vector(values: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    arr = np.array(values, dtype=np.float64, copy=True)
    if arr.ndim != 1:
        raise ValueError(f"scaling {name}: expected a vector, got shape {arr.shape}")
    return arr
