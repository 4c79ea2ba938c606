"""The operating variables of a tyre design, their physical domains, and what a design takes
their values from: a distribution (random designs) or a list of grid values (grids, sweeps).

Units are SI, angles in radians (ISO-W axes): ``alpha`` [rad], ``kappa`` [-], ``gamma`` [rad],
``Fz`` [N] and ``friction`` [-]. A leaf: it imports nothing of ga-nas but :mod:`ga_nas.config.base`.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import AfterValidator, Field, FiniteFloat, model_serializer, model_validator

from ga_nas.config.base import StrictModel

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


def is_number(value: Any) -> bool:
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
        if is_number(data):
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
        if is_number(data):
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



__all__ = [
    "MAX_ROWS",
    "OPERATING_VARIABLES",
    "Distribution",
    "Normal",
    "Range",
    "Support",
    "Values",
    "is_number",
]
