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

The pieces a spec is built from have their own modules (import them from there): the operating
variables, distributions and grid values (:mod:`ga_nas.config.distributions`), the split specs
(:mod:`ga_nas.config.splits`) and the tyre models (:mod:`ga_nas.config.tyres`). This module
imports nothing of ga-nas but these and :mod:`ga_nas.config.base`.
"""

from __future__ import annotations

import math
from pathlib import PurePath
from typing import Annotated, Any, Literal, Union

from pydantic import (
    Field,
    FiniteFloat,
    ValidationInfo,
    field_validator,
    model_serializer,
    model_validator,
)

from ga_nas.config.base import StrictModel
from ga_nas.config.distributions import (
    MAX_ROWS,
    OPERATING_VARIABLES,
    Distribution,
    Range,
    Support,
    Values,
    is_number,
)
from ga_nas.config.splits import (
    DEFAULT_SPLIT,
    ExistingSplit,
    SplitSpec,
)
from ga_nas.config.tyres import TyreSpec

_SUFFIX_FORMATS = {".parquet": "parquet", ".pq": "parquet", ".csv": "csv"}

Name = Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", max_length=100)]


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
        return {"value": data} if is_number(data) else data

    @model_serializer(mode="wrap")
    def _compact(self, handler: Any) -> Any:
        data = handler(self)
        return data["value"] if not self.relative else data


ColumnName = Annotated[str, Field(min_length=1, max_length=100)]

#: The friction labels a ``labels`` section may make inexact.
LABEL_ERROR_COLUMNS: tuple[str, ...] = ("mu", "mu_u")


class LabelError(StrictModel):
    """A friction label as a car has it: inexact (Pasterkamp Sec. 5.4.5: the road's friction was
    "approximately 0.4 and 0.8 ... only approximate values can be given").

    ``measured = exact + offset + N(0, std^2)``: ``offset`` drawn uniformly from
    [-offset, +offset] once per group of rows (``per: surface``, each road friction level;
    ``per: manoeuvre``, each manoeuvre), the noise once per row; both in the label's unit. The
    exact value is kept as column ``<label>_exact`` (:mod:`ga_nas.datasets.labels`).
    """

    offset: FiniteFloat = Field(
        0.0, ge=0, le=1,
        description="half-width of the uniform offset, drawn once per group (the label's unit; at most 1)",
    )
    std: FiniteFloat = Field(0.0, ge=0, description="standard deviation of the noise, drawn per row (the label's unit)")
    per: Literal["surface", "manoeuvre"] = Field(
        "surface", description="the groups that share an offset: surface (road friction level) or manoeuvre"
    )


def label_columns(value: dict[str, Any]) -> dict[str, Any]:
    """Field validator of a ``labels`` section: only the friction labels."""
    unknown = sorted(set(value) - set(LABEL_ERROR_COLUMNS))
    if unknown:
        raise ValueError(
            f"labels on {', '.join(unknown)}: not a friction label (allowed: {', '.join(LABEL_ERROR_COLUMNS)}); "
            "the errors of a measured signal go under noise and bias"
        )
    return value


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


def without_later_defaults(data: Any, later: dict[str, Any]) -> Any:
    """``data`` (a spec's dump) without the keys of ``later`` that hold the value given there:
    keys added after data were made, left out at their default so that the spec recorded in an
    older dataset's sidecar stays the spec recorded today."""
    if isinstance(data, dict):
        for key, default in later.items():
            if key in data and data[key] == default:
                del data[key]
    return data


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
    labels: dict[ColumnName, LabelError] = Field(
        default_factory=dict,
        description="inexact friction labels (mu, mu_u), the exact values kept as <label>_exact; "
        "per: surface is per friction level of the designs",
    )
    split: SplitSpec = DEFAULT_SPLIT
    output: OutputSpec = OutputSpec()

    @field_validator("labels")
    @classmethod
    def _label_columns(cls, value: dict[str, Any]) -> dict[str, Any]:
        return label_columns(value)

    @model_serializer(mode="wrap")
    def _later_keys(self, handler: Any) -> Any:
        return without_later_defaults(handler(self), {"labels": {}})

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
    "LABEL_ERROR_COLUMNS",
    "Bias",
    "ColumnName",
    "DatasetSpec",
    "GaussianNoise",
    "GridPart",
    "LabelError",
    "Name",
    "OutputSpec",
    "Part",
    "PartBase",
    "RandomPart",
    "SweepPart",
    "format_of_suffix",
    "label_columns",
    "without_later_defaults",
]
