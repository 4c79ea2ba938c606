"""The friction estimator's per-sample steps as data: what the C generator emits.

:func:`describe_estimator` turns a :class:`~ga_nas.estimator.FrictionEstimator` (and the filter
settings) into an :class:`EstimatorPlan`, in this one function; the emitters
(:mod:`ga_nas.export.c.emit`, :mod:`ga_nas.export.c.emit_network`) write C from the plan and know
nothing of the estimator's classes. A change of the estimator's rules (which signals a
reliability test reads, two networks in series) is a change of the plan this function makes; the
compiled-against-``stream()`` check (:mod:`ga_nas.export.c.check`) finds any drift between the two.

The plan, in the order the step function runs it:

1. ``signals``: the measured inputs of the step function (``in[0..n-1]``), each with its unit;
   every one must be finite.
2. ``values``: derived values and networks, in order. A :class:`Ratio` is ``numerator /
   denominator`` (a load-normalised force such as ``Fy_Fz``), defined only where the
   denominator is above zero. A :class:`NetworkPlan` maps named values through its scaling,
   layers and unscaling to named outputs; a later network may read an earlier one's outputs
   (two networks in series).
3. ``friction``: from the values to ``alpha_hat, mu_u_hat, mu_hat, reliable``: where ``mu``
   comes from (the network, or ``|F| / (|mu_u| max(Fz, min_load))``), the reliability tests
   (each a named quantity, a comparison and a threshold), what must be finite, when ``mu_hat``
   is replaced by the last reliable value, and that value's start.
4. ``filter``: the weighted moving average (or none).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ga_nas.activations import ACTIVATION_TABLE
from ga_nas.columns import COLUMNS, DERIVED, unit_of
from ga_nas.estimator.settings import FilterSettings

#: The quantities a reliability test may read (the emitter knows how to compute each).
QUANTITIES: dict[str, str] = {
    "alpha": "the network's side slip angle [rad]",
    "mu": "the candidate friction coefficient (the network's mu, or mu derived from its mu_u)",
    "abs_mu_u": "|mu_u| (the network's mu_u, or sgn(Fy) |F| / (mu Fz) derived from its mu)",
    "force_ratio": "|F| / max(Fz, min_load), |F| the planar force",
    "load": "the vertical load Fz [N]",
}
COMPARISONS: tuple[str, ...] = (">=", "<=")


@dataclass(frozen=True)
class Signal:
    """A measured input of the step function."""

    name: str
    unit: str
    meaning: str


@dataclass(frozen=True)
class Ratio:
    """``name = numerator / denominator``, defined where ``denominator > 0``."""

    name: str
    numerator: str
    denominator: str


@dataclass(frozen=True, eq=False)
class LayerPlan:
    """``a_out = f(weight @ a_in + bias)``, the sum a left fold ``((w0 a0 + w1 a1) + ...) + b``;
    ``f`` as the activation table's elementwise steps."""

    weight: np.ndarray
    bias: np.ndarray
    activation: str
    steps: tuple[tuple[str, float | None], ...]
    #: the activation's output range where it is bounded (for fixed point), else ``None``
    bounded_range: tuple[float, float] | None


@dataclass(frozen=True, eq=False)
class NetworkPlan:
    """A network: ``s = x * in_gain + in_bias``, the layers, ``y = a * out_gain + out_bias``.

    ``scaled_range``: the range ``[lo, hi]`` that min-max scaling maps the training inputs into,
    ``None`` where the scaling has no finite range (standard scaling).
    """

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    output_units: tuple[str, ...]
    in_gain: np.ndarray
    in_bias: np.ndarray
    layers: tuple[LayerPlan, ...]
    out_gain: np.ndarray
    out_bias: np.ndarray
    scaled_range: tuple[float, float] | None

    @property
    def sizes(self) -> tuple[int, ...]:
        return (len(self.inputs), *(int(layer.weight.shape[0]) for layer in self.layers))


@dataclass(frozen=True)
class Test:
    """One reliability test: ``quantity op threshold`` (``setting`` names it for the header)."""

    quantity: str
    op: str
    threshold: float
    setting: str


@dataclass(frozen=True)
class FrictionPlan:
    """From the values to ``alpha_hat, mu_u_hat, mu_hat, reliable`` (see the module docstring).

    ``mu`` / ``mu_u``: the values holding the network's ``mu`` / ``mu_u`` (``None``: derived).
    ``force``: the planar force's components (``("Fy",)`` lateral, ``("Fx", "Fy")``
    resultant); ``sign_of``: the value whose sign ``mu_u`` carries; ``load``: ``Fz``. A network
    that gives both ``mu`` and ``mu_u`` reads no force: ``force`` is empty, ``sign_of`` and
    ``load`` are ``None``, and no test reads a force.
    ``finite``: quantities that must be finite for a reliable row (``alpha``, ``mu``, ``abs_mu_u``).
    ``replace``: ``unreliable`` (``mu_hat`` is the last reliable value wherever the row is not
    reliable) or ``invalid_mu`` (only where ``mu`` is not finite or fails a test on ``mu``).
    """

    alpha: str
    mu: str | None
    mu_u: str | None
    force: tuple[str, ...]
    sign_of: str | None
    load: str | None
    min_load: float
    tests: tuple[Test, ...]
    finite: tuple[str, ...]
    replace: str
    initial_mu: float


@dataclass(frozen=True)
class FilterPlan:
    """The weighted moving average: the last ``length`` accepted ``mu_hat`` weighted by
    ``|mu_u_hat|``, accepted when reliable and ``|mu_u_hat| > threshold``; ``initial`` before."""

    length: int
    threshold: float
    initial: float


@dataclass(frozen=True, eq=False)
class EstimatorPlan:
    """Everything the step function does, and what the header says about it."""

    source: str
    signals: tuple[Signal, ...]
    values: tuple[Ratio | NetworkPlan, ...]
    friction: FrictionPlan
    filter: FilterPlan | None
    utilisation: str
    #: (file, SHA-256) of the model the plan was made from
    digests: tuple[tuple[str, str], ...] = ()
    #: (setting, value) baked in, for the header
    settings: tuple[tuple[str, str], ...] = field(default=())

    @property
    def networks(self) -> tuple[NetworkPlan, ...]:
        return tuple(v for v in self.values if isinstance(v, NetworkPlan))

    @property
    def ratios(self) -> tuple[Ratio, ...]:
        return tuple(v for v in self.values if isinstance(v, Ratio))


def describe_estimator(
    estimator: Any, filter: FilterSettings | None, *, digests: Mapping[str, str] | None = None
) -> EstimatorPlan:
    """The plan of ``estimator`` (a :class:`~ga_nas.estimator.FrictionEstimator`): the signals
    its ``stream().update`` reads, its derived inputs, its network, the derivation of ``mu``,
    its reliability settings as tests, and ``filter`` (``None``: no filter)."""
    limits = estimator.reliability
    signals = tuple(
        Signal(name, unit_of(name), COLUMNS[name].description if name in COLUMNS else "")
        for name in _step_signals(estimator)
    )
    ratios = tuple(Ratio(name, *DERIVED[name]) for name in estimator.inputs if name in DERIVED)
    network = network_plan(estimator.forward_pass, estimator.network, name="net")
    gives = set(estimator.gives)
    forces = bool(estimator.force_signals)
    tests = (
        Test("mu", ">=", float(limits.min_mu), "min_mu"),
        Test("mu", "<=", float(limits.max_mu), "max_mu"),
        Test("abs_mu_u", ">=", float(limits.min_abs_mu_u), "min_abs_mu_u"),
    )
    if forces:
        tests += (Test("force_ratio", ">=", float(limits.min_force_ratio), "min_force_ratio"),
                  Test("load", ">=", float(limits.min_load), "min_load"))
    friction = FrictionPlan(
        alpha="alpha",
        mu="mu" if "mu" in gives else None,
        mu_u="mu_u" if "mu_u" in gives else None,
        force=(("Fx", "Fy") if estimator.utilisation == "resultant" else ("Fy",)) if forces else (),
        sign_of="Fy" if forces else None,
        load="Fz" if forces else None,
        min_load=float(limits.min_load),
        tests=tests,
        finite=("alpha", "mu", "abs_mu_u"),
        replace="invalid_mu" if "mu" in gives else "unreliable",
        initial_mu=float(limits.initial_mu),
    )
    filter_plan = None if filter is None else FilterPlan(int(filter.length), float(filter.threshold), float(filter.initial))
    settings = [(f"reliability.{k}", repr(v)) for k, v in limits.model_dump().items()]
    if filter is None:
        settings.append(("filter", "none (mu_filtered = mu_hat, accepted = 0)"))
    else:
        settings += [(f"filter.{k}", repr(v)) for k, v in filter.model_dump().items()]
    settings.append(("utilisation", estimator.utilisation))
    return EstimatorPlan(
        source=str(estimator.source), signals=signals, values=(*ratios, network), friction=friction,
        filter=filter_plan, utilisation=estimator.utilisation,
        digests=tuple(sorted((digests or {}).items())), settings=tuple(settings),
    )


def _step_signals(estimator: Any) -> tuple[str, ...]:
    """The measured signals of one sample, in the order ``stream().update`` needs them (its
    ``required_columns``), and ``Fx`` where the planar force is the resultant."""
    names = list(estimator.required_columns)
    if estimator.force_signals and estimator.utilisation == "resultant" and "Fx" not in names:
        names.append("Fx")
    return tuple(names)


def network_plan(mlp: Any, network: Any, *, name: str) -> NetworkPlan:
    """A network's plan from its :class:`~ga_nas.estimator.LeanMLP` (the arrays ``stream()``
    runs on) and its :class:`~ga_nas.models.Network` (names and the input scaling's range)."""
    arch = network.architecture
    layers = tuple(
        LayerPlan(
            weight=np.array(w, dtype=np.float64), bias=np.array(b, dtype=np.float64), activation=act,
            steps=ACTIVATION_TABLE[act].steps,
            bounded_range=ACTIVATION_TABLE[act].output_range if ACTIVATION_TABLE[act].bounded else None,
        )
        for w, b, act in zip(mlp.weights, mlp.biases, mlp.activations, strict=True)
    )
    scaler = network.input_scaler
    scaled = tuple(float(v) for v in scaler.range) if scaler.kind == "minmax" else None
    return NetworkPlan(
        name=name, inputs=tuple(arch.inputs), outputs=tuple(arch.outputs),
        output_units=tuple(unit_of(n) for n in arch.outputs),
        in_gain=np.array(mlp.in_gain, dtype=np.float64), in_bias=np.array(mlp.in_bias, dtype=np.float64),
        layers=layers, out_gain=np.array(mlp.out_gain, dtype=np.float64),
        out_bias=np.array(mlp.out_bias, dtype=np.float64), scaled_range=scaled,  # type: ignore[arg-type]
    )


__all__ = [
    "COMPARISONS",
    "QUANTITIES",
    "EstimatorPlan",
    "FilterPlan",
    "FrictionPlan",
    "LayerPlan",
    "NetworkPlan",
    "Ratio",
    "Signal",
    "Test",
    "describe_estimator",
    "network_plan",
]
