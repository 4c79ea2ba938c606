"""The dataset spec: what ``ga-nas dataset make SPEC.yaml`` generates, validated.

A spec names a tyre model, one or more design **parts** (each a set of operating points:
random draws, a full grid, or quasi-static slip-angle sweeps), measurement noise and bias,
the train/val/test split and the output file::

    name: thesis_inverse_mapping
    seed: 1997
    tyre: {kind: magic_formula, tir: builtin:tvd3}
    parts:
      - {name: train, kind: random, n: 100, alpha: {uniform: [0.0, 0.25]},
         friction: {uniform: [0.1, 1.2]}, Fz: 4000, split: {kind: random, fractions: [0.9, 0.1, 0]}}
      - {name: test, kind: grid, alpha: {linspace: [0.0125, 0.25, 20]},
         friction: {linspace: [0.1, 1.2, 12]}, Fz: 4000, split: test}
    noise: {Fy: {std: 20}, Mz: {std: 0.005, relative: true}}
    output: {path: datasets/thesis_inverse_mapping.parquet}

Units are SI, angles in radians (ISO-W axes). The operating variables of every design are
``alpha`` [rad], ``kappa`` [-], ``gamma`` [rad], ``Fz`` [N] and ``friction`` [-] (the LMUY
factor of a Magic Formula tyre, the friction coefficient of the brush model).

Extending: a new kind of part (for example vehicle manoeuvres) is a model derived from
:class:`PartBase` with its own ``kind``, added to :data:`Part`, plus a generator registered in
:data:`ga_nas.datasets.make.PART_GENERATORS`. The tyre stays the top-level ``tyre`` section.

This module is a leaf: it imports nothing of ga-nas but :mod:`ga_nas.config.base`.
"""

from __future__ import annotations

import math
from pathlib import PurePath
from typing import Annotated, Any, Literal, Union

from pydantic import (
    AfterValidator,
    BeforeValidator,
    Field,
    FiniteFloat,
    ValidationInfo,
    field_validator,
    model_serializer,
    model_validator,
)

from ga_nas.config.base import StrictModel

#: The split labels, in this order everywhere.
SPLIT_LABELS: tuple[str, ...] = ("train", "val", "test")
SplitLabel = Literal["train", "val", "test"]

#: The most rows a spec may ask for in all (a guard against a grid typo filling the disk).
MAX_ROWS = 20_000_000

#: The operating variables of a tyre design, in the order the columns appear.
OPERATING_VARIABLES: tuple[str, ...] = ("alpha", "kappa", "gamma", "Fz", "friction")

# variable -> (lower bound, lower inclusive, upper bound, upper inclusive, unit)
_HALF_PI = 0.5 * math.pi
_DOMAINS: dict[str, tuple[float, bool, float, bool, str]] = {
    "alpha": (-_HALF_PI, False, _HALF_PI, False, "rad"),
    "kappa": (-1.0, True, math.inf, False, ""),
    "gamma": (-_HALF_PI, False, _HALF_PI, False, "rad"),
    "Fz": (0.0, False, math.inf, False, "N"),
    "friction": (0.0, False, math.inf, False, ""),
}

_SUFFIX_FORMATS = {".parquet": "parquet", ".pq": "parquet", ".csv": "csv"}

Name = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=100)]


# --------------------------------------------------------------------------- value helpers


def _ordered_pair(value: tuple[float, float]) -> tuple[float, float]:
    low, high = value
    if low > high:
        raise ValueError(f"min {low} > max {high}; write [min, max]")
    return value


def _strict_pair(value: tuple[float, float]) -> tuple[float, float]:
    low, high = _ordered_pair(value)
    if low == high:
        raise ValueError(f"min and max are both {low}; give a range with min < max")
    return value


#: ``[min, max]`` with ``min < max``; the error names the key and both values.
Range = Annotated[tuple[FiniteFloat, FiniteFloat], AfterValidator(_strict_pair)]


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _normal_cdf(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))


class Support:
    """The set a distribution or a list of values draws from: ``low..high`` [unit of the
    variable], ``low_open`` when ``low`` itself is never drawn."""

    __slots__ = ("high", "low", "low_open")

    def __init__(self, low: float, high: float, *, low_open: bool = False) -> None:
        self.low, self.high, self.low_open = low, high, low_open

    def check_inside(self, variable: str) -> None:
        """``ValueError`` naming ``variable`` unless the support lies in its physical domain."""
        dlow, dlow_in, dhigh, dhigh_in, unit = _DOMAINS[variable]
        # An unbounded domain side admits an unbounded support (a normal distribution's tail).
        low_ok = self.low > dlow or (self.low == dlow and (dlow_in or self.low_open or math.isinf(dlow)))
        high_ok = self.high < dhigh or (self.high == dhigh and (dhigh_in or math.isinf(dhigh)))
        if low_ok and high_ok:
            return
        allowed = f"{'[' if dlow_in else '('}{dlow:g}, {dhigh:g}{']' if dhigh_in else ')'}"
        u = f" {unit}" if unit else ""
        bad = self.low if not low_ok else self.high
        hint = "; bound the normal distribution with min and max" if math.isinf(bad) else ""
        raise ValueError(f"{variable} must lie in {allowed}{u}; these values reach {bad:g}{u}{hint}")


# --------------------------------------------------------------------------- distributions


class Normal(StrictModel):
    """A normal distribution, optionally truncated to ``[min, max]`` (by redrawing)."""

    mean: FiniteFloat = Field(description="mean")
    std: FiniteFloat = Field(gt=0, description="standard deviation")
    min: FiniteFloat | None = Field(None, description="lower truncation bound; null: none")
    max: FiniteFloat | None = Field(None, description="upper truncation bound; null: none")

    @model_validator(mode="after")
    def _truncation(self) -> Normal:
        low = -math.inf if self.min is None else self.min
        high = math.inf if self.max is None else self.max
        if low >= high:
            raise ValueError(f"min {low} must be < max {high}")
        mass = _normal_cdf((high - self.mean) / self.std) - _normal_cdf((low - self.mean) / self.std)
        if mass < 1e-3:
            raise ValueError(
                f"[min, max] = [{low}, {high}] holds only {mass:.2g} of the distribution's mass; "
                "move the mean into the interval or widen it"
            )
        return self


def _positive_range(value: tuple[float, float]) -> tuple[float, float]:
    _strict_pair(value)
    if value[0] <= 0:
        raise ValueError(f"loguniform needs min > 0; got min {value[0]}")
    return value


class Distribution(StrictModel):
    """What a random design draws one variable from: exactly one of

    - a number (``4000``): a constant;
    - ``{uniform: [min, max]}``: uniform on ``(min, max]`` (``min`` itself is never drawn, so
      ``alpha: {uniform: [0, 0.25]}`` samples the thesis' ``(0, 0.25]``);
    - ``{loguniform: [min, max]}``: log-uniform on ``(min, max]``, ``min > 0``;
    - ``{normal: {mean, std, min?, max?}}``: normal, truncated to ``[min, max]`` if given;
    - ``{choice: [v1, v2, ...]}``: one of the values, each equally likely.
    """

    constant: FiniteFloat | None = Field(None, description="this value every time")
    uniform: Range | None = Field(None, description="[min, max]: uniform on (min, max]")
    loguniform: Annotated[tuple[FiniteFloat, FiniteFloat], AfterValidator(_positive_range)] | None = Field(None, description="[min, max]: log-uniform on (min, max], min > 0")
    normal: Normal | None = None
    choice: Annotated[list[FiniteFloat], Field(min_length=1)] | None = Field(
        None,
        description="one of these values, each equally likely",
    )

    @model_validator(mode="before")
    @classmethod
    def _shorthand(cls, data: Any) -> Any:
        if _is_number(data):
            return {"constant": data}
        if isinstance(data, list):
            raise ValueError("a list is not a distribution; write {choice: [...]} to draw from these values")
        return data

    @model_validator(mode="after")
    def _exactly_one(self) -> Distribution:
        given = [k for k in _DISTRIBUTION_KEYS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                "give a number or exactly one of {uniform: [min, max]}, {loguniform: [min, max]}, "
                f"{{normal: {{mean, std}}}}, {{choice: [...]}}; got {', '.join(given) or 'none'}"
            )
        return self

    @model_serializer(mode="wrap")
    def _compact(self, handler: Any) -> Any:
        data = handler(self)
        if self.constant is not None:
            return data["constant"]
        return {k: v for k, v in data.items() if v is not None}

    @property
    def kind(self) -> str:
        """``"constant"``, ``"uniform"``, ``"loguniform"``, ``"normal"`` or ``"choice"``."""
        return next(k for k in _DISTRIBUTION_KEYS if getattr(self, k) is not None)

    def support(self) -> Support:
        """Where the drawn values lie."""
        if self.constant is not None:
            return Support(self.constant, self.constant)
        if self.uniform is not None:
            return Support(*self.uniform, low_open=True)
        if self.loguniform is not None:
            return Support(*self.loguniform, low_open=True)
        if self.choice is not None:
            return Support(min(self.choice), max(self.choice))
        assert self.normal is not None
        low = -math.inf if self.normal.min is None else self.normal.min
        high = math.inf if self.normal.max is None else self.normal.max
        return Support(low, high)


_DISTRIBUTION_KEYS = ("constant", "uniform", "loguniform", "normal", "choice")


def _linspace_triple(value: tuple[float, float, int]) -> tuple[float, float, int]:
    low, high, n = value
    _strict_pair((low, high))
    if n < 2:
        raise ValueError(f"linspace needs n >= 2 points; got {n}")
    return value


class Values(StrictModel):
    """The values of one grid axis: a number, a list ``[v1, v2, ...]`` or
    ``{linspace: [min, max, n]}`` (``n`` evenly spaced values, both ends included)."""

    values: Annotated[list[FiniteFloat], Field(min_length=1)] | None = Field(None, description="the values")
    linspace: (
        Annotated[
            tuple[FiniteFloat, FiniteFloat, Annotated[int, Field(le=MAX_ROWS)]],
            AfterValidator(_linspace_triple),
        ]
        | None
    ) = Field(None, description="[min, max, n]: n evenly spaced values, both ends included")

    @model_validator(mode="before")
    @classmethod
    def _shorthand(cls, data: Any) -> Any:
        if _is_number(data):
            return {"values": [data]}
        if isinstance(data, list):
            return {"values": data}
        return data

    @model_validator(mode="after")
    def _exactly_one(self) -> Values:
        if (self.values is None) == (self.linspace is None):
            raise ValueError("give a number, a list of values or {linspace: [min, max, n]}")
        return self

    @model_serializer(mode="wrap")
    def _compact(self, handler: Any) -> Any:
        data = handler(self)
        if self.values is not None:
            return data["values"][0] if len(self.values) == 1 else data["values"]
        return {"linspace": data["linspace"]}

    def __len__(self) -> int:
        return len(self.values) if self.values is not None else self.linspace[2]  # type: ignore[index]

    def support(self) -> Support:
        if self.values is not None:
            return Support(min(self.values), max(self.values))
        assert self.linspace is not None
        return Support(self.linspace[0], self.linspace[1])


# --------------------------------------------------------------------------- splits


class RandomSplit(StrictModel):
    """Seeded random split of the rows by ``fractions: [train, val, test]`` (summing to 1).

    Counts are rounded so that they add up to the number of rows (largest remainder).
    """

    kind: Literal["random"]
    fractions: tuple[
        Annotated[float, Field(ge=0, le=1)], Annotated[float, Field(ge=0, le=1)], Annotated[float, Field(ge=0, le=1)]
    ] = Field(description="shares of train, val, test (summing to 1)")

    @field_validator("fractions")
    @classmethod
    def _sum_to_one(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        if abs(sum(value) - 1.0) > 1e-6:
            raise ValueError(f"fractions [train, val, test] must sum to 1; they sum to {sum(value):g}")
        return value


class ByValueSplit(StrictModel):
    """Split by the values of one column, e.g. train on ``Fz`` = 2000 and 6000 N, test on 4000 N.

    Rows whose ``column`` value equals one of ``test`` (or ``val``, ``train``) to within
    ``tolerance`` (absolute, in the column's unit; plus 1e-9 relative) get that label. Without a
    ``train`` list, every other row is train; with one, a row matching no list is an error.
    ``val_fraction`` of the train rows are then held out at random as val (seeded).
    """

    kind: Literal["by_value"]
    column: Annotated[str, Field(min_length=1)] = Field(
        description="the column whose values decide the label",
    )
    train: list[FiniteFloat] | None = Field(
        None,
        description="values labelled train; null: every row not in val or test",
    )
    val: list[FiniteFloat] = Field([], description="values labelled val")
    test: list[FiniteFloat] = Field([], description="values labelled test")
    val_fraction: float = Field(
        0.0, ge=0, lt=1,
        description="share of the train rows held out at random as val",
    )
    tolerance: FiniteFloat = Field(
        0.0, ge=0,
        description="absolute tolerance of a value match, in the column's unit",
    )

    @model_validator(mode="after")
    def _lists(self) -> ByValueSplit:
        if not self.test and not self.val and not self.train:
            raise ValueError("give the column values of at least one of train, val, test")
        seen: dict[float, str] = {}
        for label in SPLIT_LABELS:
            for v in getattr(self, label) or ():
                for other_value, other in seen.items():
                    if other != label and abs(v - other_value) <= self.tolerance + 1e-9 * max(abs(v), abs(other_value)):
                        raise ValueError(f"{self.column} = {v:g} is listed under both {other} and {label}")
                seen[v] = label
        return self


class FixedSplit(StrictModel):
    """Every row gets one label; written as the bare label, ``split: test``."""

    kind: Literal["fixed"]
    label: SplitLabel = Field(description="the label of every row")


class ExistingSplit(StrictModel):
    """Take the labels from the data's own ``split`` column (users' files)."""

    kind: Literal["existing"]


def _label_shorthand(value: Any) -> Any:
    if isinstance(value, str):
        if value not in SPLIT_LABELS:
            raise ValueError(
                f"a split label must be one of {', '.join(SPLIT_LABELS)}, or a split spec such as "
                "{kind: random, fractions: [0.7, 0.15, 0.15]}"
            )
        return {"kind": "fixed", "label": value}
    return value


#: How rows are labelled train/val/test; ``split: test`` is short for ``{kind: fixed, label: test}``.
SplitSpec = Annotated[
    Annotated[Union[RandomSplit, ByValueSplit, FixedSplit, ExistingSplit], Field(discriminator="kind")],  # noqa: UP007
    BeforeValidator(_label_shorthand),
]

DEFAULT_SPLIT = RandomSplit(kind="random", fractions=(0.7, 0.15, 0.15))


# --------------------------------------------------------------------------- tyres


class MagicFormulaTyreSpec(StrictModel):
    """A Magic Formula tyre from a .tir property file.

    ``tir``: ``builtin:tvd3``, ``builtin:pac2002_185_80R14`` or a path; a relative path is
    taken relative to the folder of the spec file. ``pressure``: inflation pressure [Pa] for
    the MF 6.x pressure terms, or null for the file's inflation (else nominal) pressure.
    ``limit_checks``: keep the inputs within the ranges of the file (operating points outside
    them are refused, since the model would clip them); ``false`` evaluates the formula
    anywhere, as fitted or not. ``scale_lmux``: the ``friction`` level scales LMUX as well as
    LMUY (for designs with longitudinal slip, where both peaks should follow the road).
    ``residuals``: ``mfeval`` (default; the residual side force and moment scale with friction,
    as MFeval) or ``thesis`` (Pasterkamp Sec. 3.3.3: independent of friction within the
    potential mu Fz; see :mod:`ga_nas.datasets.tyres.magic_formula`). ``utilisation``: the
    definition of the ``mu_u`` label, ``lateral`` (default, Eq. 3.22: ``Fy / (mu Fz)``) or
    ``resultant`` (``hypot(Fx, Fy) / (mu Fz)``).
    """

    kind: Literal["magic_formula"]
    tir: Annotated[str, Field(min_length=1)] = Field(
        "builtin:tvd3",
        description="builtin:tvd3, builtin:pac2002_185_80R14 or a .tir file (relative to the spec file)",
    )
    pressure: Annotated[float, Field(gt=0, allow_inf_nan=False)] | None = Field(
        None,
        description="inflation pressure [Pa] for the MF 6.x pressure terms; null: the file's",
    )
    limit_checks: bool = Field(True, description="refuse operating points outside the file's input ranges")
    scale_lmux: bool = Field(False, description="the friction level scales LMUX as well as LMUY")
    residuals: Literal["mfeval", "thesis"] = Field(
        "mfeval",
        description="mfeval: SVy and Mzr scale with LMUY as MFeval does; thesis: residual force and torque independent of friction (Sec. 3.3.3)",
    )
    utilisation: Literal["lateral", "resultant"] = Field(
        "lateral",
        description="mu_u definition: lateral, Fy / (mu Fz) (Eq. 3.22); resultant, hypot(Fx, Fy) / (mu Fz)",
    )


PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]


class BrushTyreSpec(StrictModel):
    """The brush tyre model (Pasterkamp Sec. 3.2), given either by

    - ``c_p`` [N/m^2] (tread stiffness per unit length) and ``Q`` [m/N^0.5] (``a = Q sqrt(Fz)``), or
    - ``cornering_stiffness`` [N/rad] (magnitude) and ``half_length`` [m] at ``Fz_nominal`` [N].

    The remaining parameters are those of :class:`ga_nas.datasets.tyres.BrushTyre`.
    """

    kind: Literal["brush"]
    c_p: PositiveFloat | None = Field(None, description="tread stiffness per unit length [N/m^2] (with Q)")
    Q: PositiveFloat | None = Field(
        None,
        description="contact half-length factor, a = Q sqrt(Fz) [m/N^0.5] (with c_p)",
    )
    cornering_stiffness: PositiveFloat | None = Field(
        None,
        description="cornering stiffness at Fz_nominal [N/rad] (instead of c_p, Q)",
    )
    half_length: PositiveFloat | None = Field(None, description="contact half-length at Fz_nominal [m]")
    Fz_nominal: PositiveFloat | None = Field(
        None,
        description="load of cornering_stiffness and half_length [N]",
    )
    camber_force_ratio: FiniteFloat = Field(
        0.0,
        description="C_Fgamma / C_Falpha [-]: Fy is evaluated at alpha + ratio * gamma",
    )
    camber_moment_ratio: FiniteFloat = Field(
        0.0,
        description="C_Mgamma / C_Malpha [-]: the moment -t Fy is evaluated at alpha + ratio * gamma",
    )
    carcass_stiffness_x: PositiveFloat | None = Field(
        None,
        description="longitudinal carcass stiffness [N/m]; null: rigid carcass",
    )
    carcass_stiffness_y: PositiveFloat | None = Field(
        None,
        description="lateral carcass stiffness [N/m]; null: rigid carcass",
    )
    carcass_eps_x: float = Field(1.0, ge=0, le=1, description="rolling-effect factor eps_x of Eq. 3.71 [-]")
    carcass_eps_y: float = Field(1.0, ge=0, le=1, description="rolling-effect factor eps_y of Eq. 3.71 [-]")
    fx_offset: FiniteFloat = Field(
        0.0,
        description="offset s of the line of action of Fx (Eq. 3.71), Mz += s Fx [m]",
    )
    utilisation: Literal["lateral", "resultant"] = Field(
        "lateral",
        description="mu_u definition: lateral, Fy / (mu Fz) (Eq. 3.22); resultant, hypot(Fx, Fy) / (mu Fz)",
    )

    @model_validator(mode="after")
    def _one_parameter_set(self) -> BrushTyreSpec:
        direct = {"c_p": self.c_p, "Q": self.Q}
        stiffness = {
            "cornering_stiffness": self.cornering_stiffness,
            "half_length": self.half_length,
            "Fz_nominal": self.Fz_nominal,
        }
        direct_given = [k for k, v in direct.items() if v is not None]
        stiffness_given = [k for k, v in stiffness.items() if v is not None]
        if direct_given and stiffness_given:
            raise ValueError(
                f"give either c_p and Q or cornering_stiffness, half_length and Fz_nominal, not both "
                f"(got {', '.join(direct_given + stiffness_given)})"
            )
        if direct_given and len(direct_given) < 2:
            raise ValueError(f"c_p and Q go together; {', '.join(sorted(set(direct) - set(direct_given)))} is missing")
        if stiffness_given and len(stiffness_given) < 3:
            missing = [k for k in stiffness if k not in stiffness_given]
            raise ValueError(
                f"cornering_stiffness, half_length and Fz_nominal go together; missing {', '.join(missing)}"
            )
        if not direct_given and not stiffness_given:
            raise ValueError("give c_p and Q, or cornering_stiffness, half_length and Fz_nominal")
        return self

    def model_parameters(self) -> dict[str, Any]:
        """Keyword arguments of ``BrushTyre`` besides ``c_p``/``Q`` (or the stiffness form)."""
        return {
            "camber_force_ratio": self.camber_force_ratio,
            "camber_moment_ratio": self.camber_moment_ratio,
            "carcass_stiffness_x": self.carcass_stiffness_x,
            "carcass_stiffness_y": self.carcass_stiffness_y,
            "carcass_eps_x": self.carcass_eps_x,
            "carcass_eps_y": self.carcass_eps_y,
            "fx_offset": self.fx_offset,
            "utilisation": self.utilisation,
        }


TyreSpec = Annotated[Union[MagicFormulaTyreSpec, BrushTyreSpec], Field(discriminator="kind")]  # noqa: UP007


# --------------------------------------------------------------------------- design parts


class PartBase(StrictModel):
    """What every design part has: a ``name`` (default: its kind; unique within a spec) and an
    optional ``split`` of its own, which replaces the spec's top-level ``split`` for its rows."""

    name: Name | None = Field(None, description="the part's name (default: its kind), unique within a spec")
    split: SplitSpec | None = None

    @property
    def n_rows(self) -> int:  # pragma: no cover - every part overrides it
        raise NotImplementedError


def _inside_domain(cls: type, value: Any, info: ValidationInfo) -> Any:
    """Field validator: the values of an operating variable lie in its physical domain."""
    support = value.support() if hasattr(value, "support") else Support(*value)
    support.check_inside(info.field_name)
    return value


class RandomPart(PartBase):
    """``n`` operating points, each variable drawn independently from its distribution."""

    kind: Literal["random"]
    n: int = Field(ge=1, le=MAX_ROWS, description="number of operating points drawn")
    alpha: Distribution
    Fz: Distribution
    friction: Distribution = Field(default_factory=lambda: Distribution(constant=1.0))
    gamma: Distribution = Field(default_factory=lambda: Distribution(constant=0.0))
    kappa: Distribution = Field(default_factory=lambda: Distribution(constant=0.0))

    _domains = field_validator(*OPERATING_VARIABLES)(_inside_domain)

    @property
    def n_rows(self) -> int:
        return self.n


class GridPart(PartBase):
    """The full grid of the given values: every combination, once.

    Row order: ``friction`` slowest, then ``Fz``, ``gamma``, ``kappa``; ``alpha`` fastest.
    """

    kind: Literal["grid"]
    alpha: Values
    Fz: Values
    friction: Values = Field(default_factory=lambda: Values(values=[1.0]))
    gamma: Values = Field(default_factory=lambda: Values(values=[0.0]))
    kappa: Values = Field(default_factory=lambda: Values(values=[0.0]))

    _domains = field_validator(*OPERATING_VARIABLES)(_inside_domain)

    @property
    def n_rows(self) -> int:
        return math.prod(len(getattr(self, v)) for v in OPERATING_VARIABLES)


class SweepPart(PartBase):
    """Quasi-static slip-angle sweeps (Pasterkamp Sec. 5.3.1): for every combination of
    ``friction`` (slowest), ``Fz``, ``gamma`` and ``kappa``, ``alpha`` runs from ``alpha[0]`` to
    ``alpha[1]`` in ``n`` evenly spaced steps (both ends included) and, with
    ``direction: there_and_back``, back again (``2 n - 1`` points: the turning point once).
    With ``load_variation`` v the load of point i of a sweep of m points is
    ``Fz (1 + v sin(2 pi load_cycles i / m))``, as the load of a test trailer's wheel varies
    about its set value; a split by ``Fz`` then needs a ``tolerance`` of about ``v Fz``.
    """

    kind: Literal["sweep"]
    alpha: Range = Field(description="[start, end] of the slip-angle sweep [rad]")
    n: int = Field(ge=2, le=MAX_ROWS, description="points from start to end, both included")
    direction: Literal["one_way", "there_and_back"] = Field(
        "there_and_back",
        description="one_way, or there_and_back (2 n - 1 points)",
    )
    Fz: Values
    friction: Values = Field(default_factory=lambda: Values(values=[1.0]))
    gamma: Values = Field(default_factory=lambda: Values(values=[0.0]))
    kappa: Values = Field(default_factory=lambda: Values(values=[0.0]))
    load_variation: float = Field(
        0.0, ge=0.0, lt=1.0,
        description="relative amplitude of a slow sinusoidal load variation about each Fz during a sweep "
        "(a test trailer's load is not constant); 0: constant load",
    )
    load_cycles: float = Field(2.5, gt=0.0, le=1000.0, description="periods of that variation per sweep")

    _domains = field_validator(*OPERATING_VARIABLES)(_inside_domain)

    @property
    def points_per_sweep(self) -> int:
        return self.n if self.direction == "one_way" else 2 * self.n - 1

    @property
    def n_sweeps(self) -> int:
        return math.prod(len(getattr(self, v)) for v in ("friction", "Fz", "gamma", "kappa"))

    @property
    def n_rows(self) -> int:
        return self.points_per_sweep * self.n_sweeps


#: One design part; the union grows with new kinds (see the module docstring).
Part = Annotated[Union[RandomPart, GridPart, SweepPart], Field(discriminator="kind")]  # noqa: UP007


# --------------------------------------------------------------------------- noise, output


class GaussianNoise(StrictModel):
    """Zero-mean Gaussian measurement noise on one column: standard deviation ``std`` in the
    column's unit, or, with ``relative: true``, as a fraction of the column's range
    (max - min of its clean values over the whole dataset)."""

    kind: Literal["gaussian"] = "gaussian"
    std: FiniteFloat = Field(ge=0, description="standard deviation, in the column's unit (or relative)")
    relative: bool = Field(False, description="std as a fraction of the column's range")


class Bias(StrictModel):
    """A constant offset added to one column: a number in the column's unit, or
    ``{value: 0.01, relative: true}`` as a fraction of the column's range."""

    value: FiniteFloat = Field(description="the offset, in the column's unit (or relative)")
    relative: bool = Field(False, description="value as a fraction of the column's range")

    @model_validator(mode="before")
    @classmethod
    def _shorthand(cls, data: Any) -> Any:
        return {"value": data} if _is_number(data) else data

    @model_serializer(mode="wrap")
    def _compact(self, handler: Any) -> Any:
        data = handler(self)
        return data["value"] if not self.relative else data


ColumnName = Annotated[str, Field(min_length=1, max_length=100)]


class OutputSpec(StrictModel):
    """Where ``dataset make`` writes: ``path`` (default ``datasets/<name>.<format>``, relative to
    the current directory) and ``format`` (``parquet`` or ``csv``; default: by the suffix of
    ``path``, else parquet). A JSON sidecar ``<stem>.json`` is written next to the file."""

    path: Annotated[str, Field(min_length=1)] | None = Field(
        None,
        description="output file (default datasets/<name>.<format>), relative to the working folder",
    )
    format: Literal["parquet", "csv"] | None = Field(
        None,
        description="parquet or csv; default: by the suffix of path, else parquet",
    )

    @model_validator(mode="after")
    def _consistent(self) -> OutputSpec:
        if self.path is not None:
            by_suffix = format_of_suffix(self.path)
            if self.format is not None and by_suffix != self.format:
                raise ValueError(f"path {self.path!r} has the suffix of {by_suffix}, but format is {self.format}")
        return self

    def resolved(self, name: str) -> tuple[str, str]:
        """``(path, format)`` with the defaults filled in."""
        if self.path is not None:
            return self.path, format_of_suffix(self.path)
        fmt = self.format or "parquet"
        return f"datasets/{name}.{fmt}", fmt


def format_of_suffix(path: str | PurePath) -> str:
    """``parquet`` or ``csv`` by the file suffix; ``ValueError`` for any other suffix."""
    suffix = PurePath(path).suffix.lower()
    if suffix not in _SUFFIX_FORMATS:
        raise ValueError(f"{str(path)!r}: the file name must end in .parquet, .pq or .csv (got {suffix or 'no suffix'!r})")
    return _SUFFIX_FORMATS[suffix]


# --------------------------------------------------------------------------- the spec


class DatasetSpec(StrictModel):
    """A dataset spec (see the module docstring)."""

    name: Name = Field(description="dataset name (default output file datasets/<name>.parquet)")
    description: str = Field("", description="free text, kept in the sidecar")
    seed: int = Field(
        ge=0, lt=2**63,
        description="seed of every random draw of the dataset (designs, noise, splits)",
    )
    tyre: TyreSpec
    parts: Annotated[list[Part], Field(min_length=1)]
    noise: dict[ColumnName, GaussianNoise] = {}
    bias: dict[ColumnName, Bias] = {}
    split: SplitSpec = DEFAULT_SPLIT
    output: OutputSpec = OutputSpec()

    @field_validator("split")
    @classmethod
    def _not_existing(cls, value: Any) -> Any:
        if isinstance(value, ExistingSplit):
            raise ValueError("a generated dataset has no split column to take labels from; use random, by_value or a label")
        return value

    @model_validator(mode="after")
    def _parts(self) -> DatasetSpec:
        names = self.part_names
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ValueError(f"parts: two parts are called {name!r}; give each part a unique name")
        for part, name in zip(self.parts, names, strict=True):
            if isinstance(part.split, ExistingSplit):
                raise ValueError(f"parts.{name}.split: a generated part has no split column to take labels from")
        if self.n_rows > MAX_ROWS:
            raise ValueError(f"the parts ask for {self.n_rows:,} rows; at most {MAX_ROWS:,} are allowed")
        return self

    @property
    def part_names(self) -> list[str]:
        """Each part's name; a part without one is called by its kind."""
        return [part.name or part.kind for part in self.parts]

    @property
    def n_rows(self) -> int:
        return sum(part.n_rows for part in self.parts)


__all__ = [
    "DEFAULT_SPLIT",
    "MAX_ROWS",
    "OPERATING_VARIABLES",
    "SPLIT_LABELS",
    "Bias",
    "BrushTyreSpec",
    "ByValueSplit",
    "DatasetSpec",
    "Distribution",
    "ExistingSplit",
    "FixedSplit",
    "GaussianNoise",
    "GridPart",
    "MagicFormulaTyreSpec",
    "Normal",
    "OutputSpec",
    "Part",
    "PartBase",
    "RandomPart",
    "RandomSplit",
    "SplitSpec",
    "Support",
    "SweepPart",
    "TyreSpec",
    "Values",
    "format_of_suffix",
]
