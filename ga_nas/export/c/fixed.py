"""Fixed point for the generated network: Q15 (int16 weights and activations, int32 sums) or Q31
(int32 weights and activations, int64 sums).

Every layer's numbers get a binary point chosen at generation time from bounds that hold for
every input, so no sum can overflow:

- the scaled inputs ``s = x * in_gain + in_bias`` are rounded to the word with the binary point
  that holds ``INPUT_HEADROOM`` times the scaling's range (min-max into ``[-1, 1]``: +-2, half a
  training range beyond each end) and saturate there;
- a layer's weights share one binary point, the largest at which every weight fits the word and
  every row's worst case ``sum |w q| * max |a q| + |b q|`` fits the accumulator (exact integer
  arithmetic, so the bound is proved, not estimated);
- the activation's elementwise steps of the activation table (``mul``, ``add``, ``tanh``) run on
  the accumulator, tracking binary point and bound: a power-of-two ``mul`` moves the point, an
  ``add`` adds the rounded constant, ``tanh`` is a table with linear interpolation over
  ``[0, 8)`` (odd symmetry; ``tanh(8)`` beyond), :data:`TANH_STEPS` intervals per unit;
- a hidden layer's result is rounded (to nearest, halves up) and saturated into the word for the
  next layer; the output layer's sum is converted to the interface's ``float``.

:func:`quantise_network` returns the integer tensors, the operations to emit, and a bound on
the difference from the exact network for inputs inside the saturation range
(:attr:`FixedNetwork.output_bounds`), propagated through the layers from the rounding of the
inputs, weights, biases and constants, the table's error (:func:`tanh_error_bound`) and the
``float`` scaling around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ga_nas.errors import ConfigError, option
from ga_nas.export.c.plan import LayerPlan, NetworkPlan

#: The scaled inputs saturate at this many times the scaling range's largest bound.
INPUT_HEADROOM = 2.0
#: tanh's table covers [0, TANH_X_MAX); beyond it the table's last entry (tanh(8)) is used.
TANH_X_MAX = 8
#: max |tanh''| (at atanh(1/sqrt(3))): the interpolation error of a step h is h^2/8 times this.
TANH_CURVATURE = 4.0 / (3.0 * math.sqrt(3.0))


@dataclass(frozen=True)
class FixedFormat:
    """A fixed-point choice: word and accumulator widths, the table's resolution."""

    name: str
    word_bits: int
    #: log2 of the table's intervals per unit of the argument
    tanh_step_bits: int
    #: binary point of tanh's argument inside the accumulator
    tanh_arg_frac: int

    @property
    def frac(self) -> int:
        """Fraction bits of a full-scale word (15 or 31)."""
        return self.word_bits - 1

    @property
    def acc_bits(self) -> int:
        return 2 * self.word_bits

    @property
    def word_max(self) -> int:
        return 2 ** (self.word_bits - 1) - 1

    @property
    def acc_max(self) -> int:
        return 2 ** (self.acc_bits - 1) - 1

    @property
    def word_type(self) -> str:
        return f"int{self.word_bits}_t"

    @property
    def acc_type(self) -> str:
        return f"int{self.acc_bits}_t"

    @property
    def uacc_type(self) -> str:
        return f"uint{self.acc_bits}_t"

    @property
    def tanh_intervals(self) -> int:
        return TANH_X_MAX * 2**self.tanh_step_bits


FORMATS: dict[str, FixedFormat] = {
    "q15": FixedFormat("q15", 16, tanh_step_bits=6, tanh_arg_frac=21),
    "q31": FixedFormat("q31", 32, tanh_step_bits=8, tanh_arg_frac=40),
}


def tanh_table(fmt: FixedFormat) -> np.ndarray:
    """``round(tanh(i h) 2^frac)`` for ``i = 0 .. intervals`` (``h = 2^-step_bits``), at most the
    word's maximum (int64 values)."""
    x = np.arange(fmt.tanh_intervals + 1, dtype=np.float64) / 2**fmt.tanh_step_bits
    table = np.round(np.tanh(x) * 2.0**fmt.frac).astype(np.int64)
    return np.minimum(table, fmt.word_max)


def tanh_error_bound(fmt: FixedFormat) -> float:
    """A bound on ``|tanh_q(x) - tanh(x)|`` for any argument ``x`` (the argument's own rounding
    to ``tanh_arg_frac`` bits included): interpolation ``h^2 / 8 max|tanh''|``, the entries'
    rounding and the word's saturation (one unit of the last place), the result's rounding
    (half a unit), the argument's rounding (slope 1), and ``1 - tanh(8)`` beyond the table."""
    h = 2.0 ** -fmt.tanh_step_bits
    ulp = 2.0 ** -fmt.frac
    inside = h * h / 8.0 * TANH_CURVATURE + ulp + 0.5 * ulp + 2.0 ** -(fmt.tanh_arg_frac + 1)
    tail = (1.0 - math.tanh(TANH_X_MAX)) + ulp
    return max(inside, tail)


@dataclass(frozen=True)
class Op:
    """One operation on the accumulator ``z``: ``div`` (division by ``2^value``, rounded to nearest),
    ``mul`` (by the integer ``value``), ``add`` (the integer ``value``), ``clamp`` (to
    ``[-value, value]``), ``tanh`` (the table; argument at ``tanh_arg_frac``, result at ``frac``)."""

    kind: str
    value: int = 0


@dataclass(frozen=True, eq=False)
class FixedLayer:
    """A layer in integers: ``z = sum_k weight_q[i, k] a_q[k] + bias_q[i]`` (binary point
    ``w_frac + a_frac``), then ``ops``; a hidden layer stores ``z`` into the word at
    ``out_frac`` (saturating at ``+-word_max``), the output layer converts ``z * 2^-out_frac``."""

    weight_q: np.ndarray
    bias_q: np.ndarray
    w_frac: int
    a_frac: int
    ops: tuple[Op, ...]
    out_frac: int


@dataclass(frozen=True, eq=False)
class FixedNetwork:
    """A quantised network (see the module docstring)."""

    fmt: FixedFormat
    in_frac: int
    layers: tuple[FixedLayer, ...]
    #: per output, a bound on |fixed - exact| in the output's units, inputs inside the saturation range
    output_bounds: tuple[float, ...]
    #: the raw-input range (per input) that the scaled inputs' saturation corresponds to
    input_limits: tuple[tuple[float, float], ...]
    tanh_bound: float


class _Tracker:
    """The accumulator's binary point ``frac``, integer bound ``bound`` and error ``error``
    (real units) while the operations of one layer are chosen."""

    def __init__(self, fmt: FixedFormat, frac: int, bound: int, error: float) -> None:
        self.fmt, self.frac, self.bound, self.error = fmt, frac, bound, error
        self.ops: list[Op] = []

    def narrow(self, frac: int) -> None:
        """Round to ``frac`` bits (fewer than now): a rounded division."""
        shift = self.frac - frac
        if shift <= 0:
            return
        self.ops.append(Op("div", shift))
        self.bound = -(-self.bound // 2**shift)  # ceil: a rounded result stays within
        self.frac = frac
        self.error += 2.0 ** -(frac + 1)

    def fit(self, limit: int) -> None:
        """Narrow until the bound is at most ``limit``."""
        while self.bound > limit:
            self.narrow(self.frac - 1)

    def mul(self, constant: float) -> None:
        mantissa, exponent = math.frexp(abs(constant))
        if constant == 0.0:
            self.ops.append(Op("mul", 0))
            self.bound, self.error = 0, 0.0
            return
        if constant < 0:
            self.ops.append(Op("mul", -1))
        if mantissa == 0.5:  # a power of two: the binary point moves
            self.frac -= exponent - 1
            self.error *= abs(constant)
            return
        self.fit(self.fmt.word_max)
        c_frac = self.fmt.frac - exponent
        cq = round(abs(constant) * 2.0**c_frac)
        self.ops.append(Op("mul", cq))
        real = self.bound * 2.0**-self.frac
        self.error = self.error * abs(constant) + abs(abs(constant) - cq * 2.0**-c_frac) * real
        self.frac += c_frac
        self.bound *= cq

    def add(self, constant: float) -> None:
        while True:
            cq = round(constant * 2.0**self.frac)
            if self.bound + abs(cq) <= self.fmt.acc_max:
                break
            self.narrow(self.frac - 1)
        self.ops.append(Op("add", cq))
        self.bound += abs(cq)
        self.error += abs(constant - cq * 2.0**-self.frac)

    def tanh(self, table_bound: float) -> None:
        fmt = self.fmt
        limit = TANH_X_MAX * 2**self.frac
        if self.bound > limit:  # beyond 8 the table's last entry holds: clamp before rescaling
            self.ops.append(Op("clamp", limit))
            self.bound = limit
        if self.frac > fmt.tanh_arg_frac:
            self.narrow(fmt.tanh_arg_frac)
            self.error -= 2.0 ** -(fmt.tanh_arg_frac + 1)  # the table's bound counts this rounding
        elif self.frac < fmt.tanh_arg_frac:
            self.ops.append(Op("mul", 2 ** (fmt.tanh_arg_frac - self.frac)))
            self.bound *= 2 ** (fmt.tanh_arg_frac - self.frac)
            self.frac = fmt.tanh_arg_frac
        self.ops.append(Op("tanh"))
        self.frac, self.bound = fmt.frac, fmt.word_max
        self.error = self.error + table_bound  # tanh is 1-Lipschitz


def quantise_network(plan: NetworkPlan, fmt: FixedFormat) -> FixedNetwork:
    """The network of ``plan`` in ``fmt`` (see the module docstring). Raises
    :class:`~ga_nas.errors.ConfigError` where its inputs have no finite range in the scaling."""
    if plan.scaled_range is None:
        raise ConfigError(
            f"{option('precision')} {fmt.name}: the network's inputs {', '.join(plan.inputs)} have no finite range "
            "in the model's scaling (standard scaling: mean and std), which fixed point needs to place the binary "
            "point; choose double or float, or train with minmax scaling"
        )
    reach = INPUT_HEADROOM * max(abs(v) for v in plan.scaled_range)
    in_frac = fmt.frac - _ceil_log2(reach)
    a_frac, a_bound = in_frac, fmt.word_max
    real_in = fmt.word_max * 2.0**-in_frac
    # float scaling x * gain + bias (two roundings of at most 2^-24 relative), then rounding to the word
    error = 2.0**-24 * (2 * real_in + float(np.max(np.abs(plan.in_bias)))) + 2.0 ** -(in_frac + 1)
    table_bound = tanh_error_bound(fmt)
    layers = []
    for index, layer in enumerate(plan.layers):
        last = index == len(plan.layers) - 1
        fixed, tracker = _quantise_layer(layer, fmt, a_frac, a_bound, error, table_bound, last=last)
        layers.append(fixed)
        a_frac, a_bound, error = fixed.out_frac, tracker.bound, tracker.error
    out_scale = np.abs(plan.out_gain)
    y_max = a_bound * 2.0**-a_frac * out_scale + np.abs(plan.out_bias)
    bounds = tuple(float(b) for b in error * out_scale + 2.0**-22 * y_max)
    gain = np.where(plan.in_gain != 0, plan.in_gain, np.inf)
    limits = tuple(
        tuple(sorted(((-real_in - b) / g, (real_in - b) / g))) if np.isfinite(g) else (-math.inf, math.inf)
        for g, b in zip(gain, plan.in_bias, strict=True)
    )
    return FixedNetwork(fmt, in_frac, tuple(layers), bounds, limits, table_bound)  # type: ignore[arg-type]


def _quantise_layer(
    layer: LayerPlan, fmt: FixedFormat, a_frac: int, a_bound: int, error: float, table_bound: float, *, last: bool
) -> tuple[FixedLayer, _Tracker]:
    w = layer.weight
    w_frac = fmt.frac - _ceil_log2(float(np.max(np.abs(w)))) if np.any(w) else fmt.frac
    while True:
        wq = [[round(float(v) * 2.0**w_frac) for v in row] for row in w]
        bq = [round(float(v) * 2.0 ** (w_frac + a_frac)) for v in layer.bias]
        rows = [sum(abs(q) for q in row) * a_bound + abs(b) for row, b in zip(wq, bq, strict=True)]
        if max(abs(q) for row in wq for q in row) <= fmt.word_max and max(rows) <= fmt.acc_max:
            break
        w_frac -= 1
    a_real = a_bound * 2.0**-a_frac
    w_err = np.abs(w - np.array(wq, dtype=np.float64) * 2.0**-w_frac)
    b_err = np.abs(layer.bias - np.array(bq, dtype=np.float64) * 2.0 ** -(w_frac + a_frac))
    z_err = np.abs(w).sum(axis=1) * error + w_err.sum(axis=1) * a_real + b_err
    tracker = _Tracker(fmt, w_frac + a_frac, max(rows), float(np.max(z_err)))
    for op, constant in layer.steps:
        if op == "mul":
            tracker.mul(float(constant))  # type: ignore[arg-type]
        elif op == "add":
            tracker.add(float(constant))  # type: ignore[arg-type]
        elif op == "tanh":
            tracker.tanh(table_bound)
        else:  # pragma: no cover - the activation table's steps are mul, add, tanh
            raise ValueError(f"no fixed-point form of the step {op!r}")
    if not last:
        # the most fraction bits at which the bound overshoots the word by at most one unit
        frac = tracker.frac
        while -(-tracker.bound // 2 ** (tracker.frac - frac)) > fmt.word_max + 1:
            frac -= 1
        tracker.narrow(frac)
        if tracker.bound > fmt.word_max:  # the last unit of a range such as [0, 1]: saturation
            tracker.ops.append(Op("clamp", fmt.word_max))
            tracker.bound = fmt.word_max
            tracker.error += 2.0**-tracker.frac
    fixed = FixedLayer(
        weight_q=np.array(wq, dtype=np.int64), bias_q=np.array(bq, dtype=np.int64), w_frac=w_frac, a_frac=a_frac,
        ops=tuple(tracker.ops), out_frac=tracker.frac,
    )
    return fixed, tracker


def _ceil_log2(x: float) -> int:
    """The smallest ``e`` with ``2^e >= x`` (``x > 0``)."""
    mantissa, exponent = math.frexp(x)
    return exponent - 1 if mantissa == 0.5 else exponent


__all__ = [
    "FORMATS",
    "INPUT_HEADROOM",
    "TANH_X_MAX",
    "FixedFormat",
    "FixedLayer",
    "FixedNetwork",
    "Op",
    "quantise_network",
    "tanh_error_bound",
    "tanh_table",
]
