"""The manoeuvre dataset spec: which vehicle, which manoeuvres, on which roads, with what noise.

A spec (``configs/datasets/manoeuvres.yaml``) is read with
``load_config(path, ManoeuvreDatasetSpec)`` and turned into data by
:func:`ga_nas.vehicle.make_manoeuvre_dataset`. Every manoeuvre is driven open loop
(a prescribed road-wheel steering angle) at a constant speed; the road is a friction map.

Axes: the vehicle starts at X = Y = 0 heading along +X; Y is to the left (ISO 8855), so a
positive steering angle turns left and a lane change to the left moves to positive Y.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_serializer, model_validator

from ga_nas.config.base import StrictModel
from ga_nas.config.dataset import (
    LABEL_ERROR_COLUMNS,
    Bias,
    GaussianNoise,
    LabelError,
    Name,
    OutputSpec,
    label_columns,
    without_later_defaults,
)

#: The wheels, in the thesis's order (1..4: left front, right front, left rear, right rear).
WHEELS: tuple[str, ...] = ("FL", "FR", "RL", "RR")

#: The suspension sensors of the front wheels (thesis Sec. 5.4.1), columns of a spec with
#: ``suspension: true`` (see :mod:`ga_nas.vehicle.suspension`).
SUSPENSION_COLUMNS: tuple[str, ...] = (
    "steer_wheel", "wishbone", "wishbone_other", "kingpin_Fx", "kingpin_Fy", "link_force",
)
#: Optional suspension signal of a spec with ``suspension: true`` and ``wishbone_rate: true``:
#: the wishbone's sway rate d(wishbone)/dt [rad/s] of each front wheel (the travel-speed
#: signal of the thesis's car), a candidate input like the six.
WISHBONE_RATE = "wishbone_rate"
#: Columns that can carry measurement noise and bias: what a test vehicle's sensors measure.
#: (``wishbone_other`` is the other wheel's ``wishbone`` sensor and carries its errors.)
NOISY_COLUMNS: tuple[str, ...] = (
    "alpha", "gamma", "Fz", "Fx", "Fy", "Mz", "speed", "yaw_rate", "ay", "steer",
    "steer_wheel", "wishbone", "kingpin_Fx", "kingpin_Fy", "link_force", WISHBONE_RATE,
)
#: Of these, the signals of the vehicle (one sensor, the same for all four wheels' rows).
VEHICLE_SIGNALS: tuple[str, ...] = ("speed", "yaw_rate", "ay", "steer")
#: Vehicle sensors of a spec with ``suspension: true`` (the steering-wheel potentiometer).
SUSPENSION_VEHICLE_SIGNALS: tuple[str, ...] = ("steer_wheel",)

Mu = Annotated[float, Field(gt=0, le=2.0, description="road friction coefficient [-]")]
Transition = Annotated[
    float, Field(0.2, ge=0, le=100, description="length over which mu changes at an edge [m]")
]


# --------------------------------------------------------------------------- friction maps


class UniformFriction(StrictModel):
    """The same mu everywhere (a plain number in a spec means this)."""

    kind: Literal["uniform"] = "uniform"
    mu: Mu


class LaneFriction(StrictModel):
    """Bands across the road: mu changes with the lateral position Y (mu-split, lane changes).

    ``mu[0]`` holds for Y < ``boundaries[0]``, ``mu[k]`` between ``boundaries[k-1]`` and
    ``boundaries[k]``, ``mu[-1]`` beyond the last boundary.
    """

    kind: Literal["lanes"]
    boundaries: list[float] = Field(min_length=1, description="lateral positions Y of the lane edges [m]")
    mu: list[Mu] = Field(min_length=2, description="friction of each band, one more than boundaries")
    transition: Transition = 0.2

    @model_validator(mode="after")
    def _consistent(self) -> LaneFriction:
        _check_bands(self.boundaries, self.mu)
        return self


class SegmentFriction(StrictModel):
    """Stretches along the road: mu changes with the distance X travelled (a change of surface)."""

    kind: Literal["segments"]
    boundaries: list[float] = Field(min_length=1, description="positions X where the surface changes [m]")
    mu: list[Mu] = Field(min_length=2, description="friction of each stretch, one more than boundaries")
    transition: Transition = 0.2

    @model_validator(mode="after")
    def _consistent(self) -> SegmentFriction:
        _check_bands(self.boundaries, self.mu)
        return self


class Patch(StrictModel):
    """A rectangle of the road (earth axes) with its own mu; omitted bounds are unbounded."""

    x: tuple[float, float] = Field((-1e9, 1e9), description="[X_min, X_max] [m]")
    y: tuple[float, float] = Field((-1e9, 1e9), description="[Y_min, Y_max] [m]")
    mu: Mu

    @model_validator(mode="after")
    def _ordered(self) -> Patch:
        for axis in ("x", "y"):
            low, high = getattr(self, axis)
            if not low < high:
                raise ValueError(f"{axis}: the lower bound {low} must be below the upper bound {high}")
        return self


class PatchFriction(StrictModel):
    """A base mu with rectangular patches on top (a later patch covers an earlier one)."""

    kind: Literal["patches"]
    base: Mu
    patches: list[Patch] = Field(min_length=1)
    transition: Transition = 0.2


FrictionMap = Annotated[
    UniformFriction | LaneFriction | SegmentFriction | PatchFriction, Field(discriminator="kind")
]


def _check_bands(boundaries: list[float], mu: list[float]) -> None:
    if len(mu) != len(boundaries) + 1:
        raise ValueError(f"mu needs one value more than boundaries: {len(boundaries)} boundaries, {len(mu)} mu values")
    if any(b1 <= b0 for b0, b1 in zip(boundaries, boundaries[1:], strict=False)):
        raise ValueError(f"boundaries must increase, got {boundaries}")


# --------------------------------------------------------------------------- manoeuvres

Steer = Annotated[float, Field(gt=0, le=0.6, description="road-wheel steering angle [rad]")]


class _Manoeuvre(StrictModel):
    name: Name = Field(description="the label of the manoeuvre's rows (column manoeuvre)")
    speed: float = Field(ge=1.0, le=70, description="constant forward speed [m/s]; the tyres must roll")
    lead_in: float = Field(1.0, ge=0, le=600, description="straight driving before the steering starts [s]")
    friction: FrictionMap
    split: Literal["train", "val", "test"] = Field("train", description="label of the manoeuvre's rows")

    @field_validator("friction", mode="before")
    @classmethod
    def _number_is_uniform(cls, value: Any) -> Any:
        if isinstance(value, int | float) and not isinstance(value, bool):
            return {"kind": "uniform", "mu": value}
        return value

    def steering_time(self) -> float:
        """Time from the start of the steering to the end of the manoeuvre [s]."""
        return self.total_duration() - self.lead_in

    def total_duration(self) -> float:  # pragma: no cover - every kind overrides it
        raise NotImplementedError


class _Timed(_Manoeuvre):
    duration: float = Field(gt=0, le=3600, description="total duration, lead-in included [s]")

    @model_validator(mode="after")
    def _longer_than_lead_in(self) -> _Timed:
        if self.duration <= self.lead_in:
            raise ValueError(f"duration ({self.duration} s) must exceed lead_in ({self.lead_in} s)")
        return self

    def total_duration(self) -> float:
        return self.duration


class Slalom(_Timed):
    """Sinusoidal steering at one frequency: delta = amplitude sin(2 pi f (t - lead_in))."""

    kind: Literal["slalom"]
    amplitude: Steer
    frequency: float = Field(gt=0, le=5, description="steering frequency [Hz]")


class Sweep(_Timed):
    """Slalom with a steering frequency rising linearly from ``frequency_start`` to ``frequency_end``."""

    kind: Literal["sweep"]
    amplitude: Steer
    frequency_start: float = Field(gt=0, le=5, description="[Hz]")
    frequency_end: float = Field(gt=0, le=10, description="[Hz]")


class LaneChange(_Manoeuvre):
    """Lane changes (ISO 3888-like): a full sine period of steer per change, alternating direction.

    ``n_changes: 1`` is a single lane change, ``2`` a double lane change (out and back), more
    a series. Give the peak steer ``amplitude`` or the ``lateral_offset`` to aim for; the
    amplitude for an offset comes from the linear single-track model of the vehicle at this
    speed (quasi-static curvature response), so the vehicle lands in the next lane on a
    high-friction road and the same steering saturates the tyres on a slippery one.
    """

    kind: Literal["lane_change"]
    amplitude: Steer | None = Field(None, description="peak road-wheel steer [rad] (or lateral_offset)")
    lateral_offset: float | None = Field(None, gt=0, le=20, description="lateral offset per change [m]")
    steer_period: float = Field(gt=0.2, le=30, description="duration of one lane change's steering [s]")
    n_changes: int = Field(1, ge=1, le=50, description="lane changes, alternating direction")
    hold: float = Field(1.0, ge=0, le=600, description="straight driving between changes [s]")
    direction: Literal["left", "right"] = Field("left", description="direction of the first change")
    duration: float | None = Field(
        None, gt=0, le=3600, description="total duration [s]; default: the steering plus 2 s"
    )

    @model_validator(mode="after")
    def _one_size(self) -> LaneChange:
        if (self.amplitude is None) == (self.lateral_offset is None):
            raise ValueError("give exactly one of amplitude and lateral_offset")
        if self.duration is not None and self.duration < self.lead_in + self.profile_time():
            raise ValueError(
                f"duration ({self.duration} s) is shorter than lead_in + the steering "
                f"({self.lead_in + self.profile_time():g} s)"
            )
        return self

    def profile_time(self) -> float:
        return self.n_changes * self.steer_period + (self.n_changes - 1) * self.hold

    def total_duration(self) -> float:
        if self.duration is not None:
            return self.duration
        return self.lead_in + self.profile_time() + 2.0


class RandomSteer(_Timed):
    """Band-limited random steering: Gaussian noise, low-pass filtered, scaled to an rms value."""

    kind: Literal["random_steer"]
    rms: Steer
    bandwidth: float = Field(gt=0, le=5, description="highest steering frequency [Hz]")
    seed: int | None = Field(None, ge=0, description="default: drawn from the spec's seed and the name")


class ConstantSteer(_Timed):
    """A steady-state circle: the steer ramps (smoothly) to a constant value and stays there."""

    kind: Literal["constant_steer"]
    steer: float = Field(ge=-0.6, le=0.6, description="road-wheel steering angle [rad]; positive: left")
    ramp_time: float = Field(1.0, ge=0, le=600, description="time to reach the steer [s]")


class RampSteer(_Timed):
    """Quasi-static circles: the steer grows at a constant rate (up to ``max_steer``, then held)."""

    kind: Literal["ramp_steer"]
    steer_rate: float = Field(ge=-0.5, le=0.5, description="[rad/s]; positive: left")
    max_steer: Steer | None = Field(None, description="steer held once reached [rad]; null: no limit")


Manoeuvre = Annotated[
    Slalom | Sweep | LaneChange | RandomSteer | ConstantSteer | RampSteer, Field(discriminator="kind")
]
MANOEUVRE_KINDS: tuple[str, ...] = (
    "slalom", "sweep", "lane_change", "random_steer", "constant_steer", "ramp_steer",
)


# --------------------------------------------------------------------------- noise, splits, spec


class SensorBias(StrictModel):
    """A calibration offset of one sensor, drawn once per manoeuvre (and wheel) [column unit]."""

    std: float = Field(ge=0, allow_inf_nan=False, description="spread of the offset [column unit]")


class Validation(StrictModel):
    """A seeded part of the training manoeuvres set aside for validation, in contiguous blocks
    of time (neighbouring samples of a time series are alike; a random choice of single rows
    would leak them into validation)."""

    fraction: float = Field(0.0, ge=0, lt=1, description="share of each training manoeuvre's blocks")
    block: float = Field(2.0, gt=0, le=600, description="block length [s]")


def _measured_columns(value: dict[str, Any], section: str) -> dict[str, Any]:
    if "wishbone_other" in value:
        raise ValueError(
            f"{section} on wishbone_other: it is the other front wheel's wishbone sensor and carries that "
            f"sensor's errors; give them under {section}.wishbone"
        )
    labels = sorted(set(value) & set(LABEL_ERROR_COLUMNS))
    if labels:
        raise ValueError(
            f"{section} on {', '.join(labels)}: not a measured signal but a friction label; make it inexact "
            f"under labels.{labels[0]} (offset, std, per)"
        )
    unknown = sorted(set(value) - set(NOISY_COLUMNS))
    if unknown:
        raise ValueError(
            f"{section} on {', '.join(unknown)}: not a measured signal; allowed: {', '.join(NOISY_COLUMNS)}"
        )
    return value


class ManoeuvreTyre(StrictModel):
    """Overrides of the vehicle file's tyre options for one dataset (``null``: as the file says).

    ``residuals``: ``mfeval`` or ``thesis`` (Pasterkamp Sec. 3.3.3: the residual side force and
    moment do not depend on friction), see :class:`ga_nas.tyres.MagicFormula`;
    ``utilisation``: the ``mu_u`` label, ``lateral`` (Eq. 3.22, ``Fy / (mu Fz)``) or ``resultant``.
    """

    residuals: Literal["mfeval", "thesis"] | None = Field(
        None,
        description="mfeval: residual force and torque scale with friction (as MFeval); thesis: they do not "
        "(Sec. 3.3.3); null: as the vehicle file says",
    )
    utilisation: Literal["lateral", "resultant"] | None = Field(
        None,
        description="mu_u label: lateral, Fy / (mu Fz) (Eq. 3.22), or resultant, hypot(Fx, Fy) / (mu Fz); "
        "null: as the vehicle file says",
    )


class ManoeuvreDatasetSpec(StrictModel):
    """A dataset of simulated manoeuvres (long format: one row per time step and wheel).

    ``noise`` and ``bias`` are those of the tyre-design specs (:mod:`ga_nas.config.dataset`):
    white Gaussian noise and a constant offset per column, absolute or relative to the
    column's range. ``sensor_bias`` adds an offset drawn once per manoeuvre and sensor (a
    wheel's sensor for the wheel signals, the vehicle's for speed, yaw_rate, ay, steer).
    """

    kind: Literal["manoeuvres"] = "manoeuvres"
    name: Name = Field(description="dataset name (default output file datasets/<name>.parquet)")
    description: str = Field("", description="free text, kept in the sidecar")
    seed: int = Field(0, ge=0, lt=2**63, description="seed of every random draw of the dataset")
    vehicle: str = Field("builtin:midsize_fwd", min_length=1, description="builtin:NAME or a vehicle file")
    rate: float = Field(100.0, gt=0, le=10000, description="sample rate and RK4 step rate [Hz]")
    substeps: int = Field(1, ge=1, le=100, description="RK4 steps per sample")
    load_iterations: int = Field(
        1, ge=1, le=10, description="fixed-point passes per RK4 stage for the load transfer and drive slip"
    )
    wheels: list[Literal["FL", "FR", "RL", "RR"]] = Field(
        default_factory=lambda: list(WHEELS), min_length=1,
        description="the wheels whose rows are written",
    )
    tyre: ManoeuvreTyre = Field(default_factory=ManoeuvreTyre, description="the tyre model options of the manoeuvre data (residuals)")
    suspension: bool = Field(
        False,
        description="add the front suspension's sensor signals (SUSPENSION_COLUMNS; the vehicle file needs a "
        "suspension section); wheels must then be front wheels",
    )
    camber: Literal["roll", "kinematic"] = Field(
        "roll",
        description="the front tyres' camber: roll (static + roll camber coefficient x roll + caster x steer, "
        "Eqs. 5.8-5.9) or kinematic (the suspension model's camber at the wheel's wishbone angle and steer; "
        "the vehicle file needs a suspension section). roll: the data of the runs made before the option",
    )
    wishbone_rate: bool = Field(
        False, description="with suspension: true, add wishbone_rate, the wishbone's sway rate [rad/s] of each front wheel",
    )
    manoeuvres: list[Manoeuvre] = Field(min_length=1)
    noise: dict[str, GaussianNoise] = Field(default_factory=dict)
    bias: dict[str, Bias] = Field(default_factory=dict)
    sensor_bias: dict[str, SensorBias] = Field(default_factory=dict)
    labels: dict[str, LabelError] = Field(
        default_factory=dict,
        description="inexact friction labels (mu, mu_u), the exact values kept as <label>_exact; per: surface "
        "is per road friction level, per: manoeuvre per manoeuvre",
    )
    validation: Validation = Validation()
    output: OutputSpec = OutputSpec()

    @model_serializer(mode="wrap")
    def _later_keys(self, handler: Any) -> Any:
        return without_later_defaults(handler(self), {"camber": "roll", "wishbone_rate": False, "labels": {}})

    @field_validator("labels")
    @classmethod
    def _label_columns(cls, value: dict[str, Any]) -> dict[str, Any]:
        return label_columns(value)

    @field_validator("noise")
    @classmethod
    def _noisy_columns(cls, value: dict[str, Any]) -> dict[str, Any]:
        return _measured_columns(value, "noise")

    @field_validator("bias")
    @classmethod
    def _biased_columns(cls, value: dict[str, Any]) -> dict[str, Any]:
        return _measured_columns(value, "bias")

    @field_validator("sensor_bias")
    @classmethod
    def _sensor_columns(cls, value: dict[str, Any]) -> dict[str, Any]:
        return _measured_columns(value, "sensor_bias")

    @field_validator("wheels")
    @classmethod
    def _distinct_wheels(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError(f"a wheel is listed twice: {value}")
        return [w for w in WHEELS if w in value]

    @model_validator(mode="after")
    def _suspension_signals(self) -> ManoeuvreDatasetSpec:
        if self.suspension:
            rear = [w for w in self.wheels if w not in ("FL", "FR")]
            if rear:
                raise ValueError(
                    f"wheels: {', '.join(rear)} with suspension: true; the suspension sensors are at the front "
                    "wheels, so wheels must be FL and/or FR"
                )
        else:
            for section in ("noise", "bias", "sensor_bias"):
                named = sorted(c for c in getattr(self, section) if c in (*SUSPENSION_COLUMNS, WISHBONE_RATE))
                if named:
                    raise ValueError(f"{section} on {', '.join(named)}: a suspension signal; set suspension: true")
            if self.wishbone_rate:
                raise ValueError("wishbone_rate: true is a suspension signal; set suspension: true")
        if not self.wishbone_rate:
            named = [s for s in ("noise", "bias", "sensor_bias") if WISHBONE_RATE in getattr(self, s)]
            if named:
                raise ValueError(f"{named[0]} on {WISHBONE_RATE}: the data has no such column; set wishbone_rate: true")
        return self

    @model_validator(mode="after")
    def _unique_names(self) -> ManoeuvreDatasetSpec:
        seen: set[str] = set()
        for m in self.manoeuvres:
            if m.name in seen:
                raise ValueError(f"manoeuvre name {m.name!r} is used twice; names label the rows")
            seen.add(m.name)
        return self

    @property
    def n_samples(self) -> list[int]:
        """Samples (time steps) of each manoeuvre, both ends included."""
        return [int(round(m.total_duration() * self.rate)) + 1 for m in self.manoeuvres]

    @property
    def n_rows(self) -> int:
        """Rows of the dataset: samples times the wheels kept."""
        return sum(self.n_samples) * len(self.wheels)


__all__ = [
    "MANOEUVRE_KINDS",
    "NOISY_COLUMNS",
    "SUSPENSION_COLUMNS",
    "SUSPENSION_VEHICLE_SIGNALS",
    "VEHICLE_SIGNALS",
    "WHEELS",
    "WISHBONE_RATE",
    "ConstantSteer",
    "FrictionMap",
    "LaneChange",
    "LaneFriction",
    "Manoeuvre",
    "ManoeuvreDatasetSpec",
    "Patch",
    "PatchFriction",
    "RampSteer",
    "RandomSteer",
    "SegmentFriction",
    "SensorBias",
    "Slalom",
    "Sweep",
    "UniformFriction",
    "Validation",
]
