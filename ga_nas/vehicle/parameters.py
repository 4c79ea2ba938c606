"""The parameters of the two-track vehicle model, read from a documented YAML file.

A vehicle file (``ga_nas/data/vehicles/midsize_fwd.yaml`` is the built-in one) holds every
number the model of :mod:`ga_nas.vehicle.model` needs, each with its unit and
meaning in the file's comments. ``load_vehicle("builtin:midsize_fwd")`` or
``load_vehicle("path/to/car.yaml")`` validates it into :class:`VehicleParameters`; a
misspelt key, a missing value or an impossible one (a roll-unstable body, a negative mass)
is refused with the file and the key named.

Sign conventions: vehicle axes are ISO 8855 (x forward, y to the left, z up), angles in
radians. Per-axle camber values use the *automotive* sign, the same on both sides of the car:
negative camber is the top of the wheel leaning towards the car's centre line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from ga_nas.config import StrictModel, load_config
from ga_nas.errors import ConfigError

BUILTIN_PREFIX = "builtin:"
VEHICLE_DIR = Path(__file__).resolve().parents[1] / "data" / "vehicles"


class BodyParameters(StrictModel):
    """The sprung mass (the body), which rolls about the roll axis."""

    mass: float = Field(gt=0, le=1e5, description="sprung mass m_b [kg]")
    cg_height_above_roll_axis: float = Field(
        ge=0, le=3.0, description="height h_c of the sprung centre of gravity above the roll axis [m]"
    )
    roll_inertia: float = Field(
        gt=0, le=1e6, description="roll moment of inertia of the body about its own centre of gravity [kg m^2]"
    )


class AxleParameters(StrictModel):
    """One axle: unsprung mass, geometry, suspension roll properties and wheel alignment."""

    unsprung_mass: float = Field(ge=0, le=1e4, description="unsprung mass of the axle, both wheels [kg]")
    track: float = Field(gt=0.3, le=5.0, description="track width d [m]")
    roll_centre_height: float = Field(ge=-0.5, le=2.0, description="roll centre height h_r above the road [m]")
    wheel_centre_height: float = Field(
        gt=0.05, le=1.5, description="height r_e of the wheel centres (the unsprung centre of gravity) [m]"
    )
    roll_stiffness: float = Field(ge=0, le=1e7, description="suspension roll stiffness [N m/rad]")
    roll_damping: float = Field(ge=0, le=1e6, description="suspension roll damping [N m s/rad]")
    static_camber: float = Field(
        0.0, ge=-0.15, le=0.15, description="static camber, automotive sign (negative: top leans inwards) [rad]"
    )
    roll_camber: float = Field(
        1.0,
        ge=-1.0,
        le=2.0,
        description="roll camber coefficient: wheel camber to the road per body roll [rad/rad]; "
        "1 = the wheels lean with the body, 0 = they stay upright",
    )
    roll_steer: float = Field(
        0.0, ge=-0.5, le=0.5, description="roll steer coefficient: wheel steer per body roll [rad/rad]"
    )
    static_toe: float = Field(0.0, ge=-0.05, le=0.05, description="static toe-in per wheel [rad]")


class SteeringParameters(StrictModel):
    """The steered (front) axle's kinematics."""

    caster: float = Field(0.0, ge=-0.2, le=0.35, description="caster angle of the steering axis [rad]")


class AntiRollBarParameters(StrictModel):
    """The front anti-roll bar: a torsion bar linked to the struts by drop links (thesis Sec. 5.4.1)."""

    torsional_stiffness: float = Field(
        ge=0, le=1e5, description="torsional stiffness of the bar between its two arms [N m/rad]"
    )
    arm_length: float = Field(gt=0.02, le=1.0, description="length of each arm, bar axis to drop link [m]")
    link_height: float = Field(
        gt=0, le=1.5, description="height of the drop link's joint on the strut above the road, design position [m]"
    )
    link_offset: float = Field(
        ge=-0.3, le=0.3,
        description="distance of that joint ahead of the steering axis (negative: behind) [m]",
    )


class SuspensionParameters(StrictModel):
    """The kinematics of the front (MacPherson strut) suspension: the measurement model of the
    car's suspension sensors (:mod:`ga_nas.vehicle.suspension`, thesis Sec. 5.4.1).

    Lengths are in the design position (static load, straight ahead), in vehicle axes of the
    left wheel with the origin at the centre of its contact patch; the right wheel is the
    mirror image. The caster angle is the vehicle's ``steering.caster``.
    """

    kingpin_inclination: float = Field(
        ge=0, le=0.4, description="king-pin inclination: the steering axis's tilt in the y-z plane, top inboard [rad]"
    )
    scrub_radius: float = Field(
        ge=-0.1, le=0.1,
        description="where the steering axis meets the road, inboard of the contact-patch centre (negative: outboard) [m]",
    )
    mechanical_trail: float = Field(
        ge=-0.1, le=0.15,
        description="where the steering axis meets the road, ahead of the contact-patch centre [m]",
    )
    ball_joint_height: float = Field(gt=0, le=0.5, description="height of the lower ball joint (king-pin) [m]")
    strut_mount_height: float = Field(gt=0.2, le=1.5, description="height of the upper strut mount [m]")
    wishbone_length: float = Field(
        gt=0.1, le=1.0, description="lower arm: from its pivot axis on the subframe to the ball joint [m]"
    )
    wishbone_inclination: float = Field(
        0.0, ge=-0.5, le=0.5, description="lower arm's angle to the horizontal, outer end up, design position [rad]"
    )
    steering_arm_height: float = Field(gt=0, le=1.0, description="height of the steering link's outer joint [m]")
    steering_arm_length: float = Field(
        ge=-0.4, le=0.4,
        description="distance of that joint behind the steering axis (negative: ahead) [m]",
    )
    tie_rod_length: float = Field(gt=0.05, le=1.0, description="length of the steering link (tie rod) [m]")
    steering_ratio: float = Field(gt=1, le=50, description="steering-wheel angle per road-wheel angle [-]")
    steering_compliance: float = Field(
        ge=0, le=1e-2,
        description="road-wheel angle per moment about the steering axes of the two front wheels "
        "(between the steering wheel and the road wheels) [rad/(N m)]",
    )
    tyre_vertical_stiffness: float = Field(
        gt=1e4, le=1e7, description="tyre radial stiffness, for the suspension travel from the load [N/m]"
    )
    anti_roll_bar: AntiRollBarParameters

    @model_validator(mode="after")
    def _ordered(self) -> SuspensionParameters:
        if not self.ball_joint_height < self.strut_mount_height:
            raise ValueError(
                f"ball_joint_height ({self.ball_joint_height} m) must be below strut_mount_height "
                f"({self.strut_mount_height} m)"
            )
        return self


class TyreParameters(StrictModel):
    """The tyre fitted at all four wheels, and how the model uses it."""

    file: str = Field(min_length=1, description="tyre property file: builtin:NAME or a path (relative to this file)")
    relaxation_length: float = Field(gt=0, le=5.0, description="lateral relaxation length l_rel at the reference load [m]")
    relaxation_reference_load: float = Field(gt=0, le=1e5, description="load at which l_rel is given [N]")
    relaxation_load_exponent: float = Field(
        0.5, ge=0, le=2.0, description="l_rel(Fz) = l_rel * (Fz / reference load) ** exponent [-]"
    )
    friction_reference_load: float | None = Field(
        None,
        gt=0,
        le=1e5,
        description="load at which the tyre's peak muy equals the road's mu [N]; "
        "null: the tyre's nominal load (FNOMIN), for a tyre without one the mean static wheel load",
    )
    residuals: Literal["mfeval", "thesis"] = Field(
        "mfeval",
        description="Magic Formula residual force and moment: mfeval (scale with friction) or thesis "
        "(Sec. 3.3.3: independent of friction within mu Fz)",
    )
    utilisation: Literal["lateral", "resultant"] = Field(
        "lateral",
        description="definition of the mu_u label: lateral (Eq. 3.22, Fy / (mu Fz)) or resultant "
        "(hypot(Fx, Fy) / (mu Fz))",
    )


class ResistanceParameters(StrictModel):
    """Driving resistances that the driven wheels overcome to hold the speed."""

    rolling: float = Field(0.012, ge=0, le=0.1, description="rolling resistance coefficient [-]")
    drag_area: float = Field(0.6, ge=0, le=20, description="aerodynamic drag area c_d A [m^2]")
    air_density: float = Field(1.2, ge=0, le=2, description="air density [kg/m^3]")


class DriveParameters(StrictModel):
    axle: Literal["front", "rear"] = Field("front", description="the driven axle")


class VehicleParameters(StrictModel):
    """A two-axle car for the three-degree-of-freedom two-track model (thesis Sec. 5.2.1)."""

    name: str = Field(min_length=1, max_length=100)
    description: str = ""
    cg_to_front_axle: float = Field(gt=0, le=10, description="a: distance of the centre of gravity behind the front axle [m]")
    cg_to_rear_axle: float = Field(gt=0, le=10, description="b: distance of the centre of gravity ahead of the rear axle [m]")
    yaw_inertia: float = Field(gt=0, le=1e7, description="I_zz of the whole vehicle about its centre of gravity [kg m^2]")
    body: BodyParameters
    front: AxleParameters
    rear: AxleParameters
    steering: SteeringParameters = SteeringParameters()
    suspension: SuspensionParameters | None = Field(
        None, description="front suspension kinematics, for the suspension sensor signals (optional)"
    )
    tyre: TyreParameters
    resistance: ResistanceParameters = ResistanceParameters()
    drive: DriveParameters = DriveParameters()
    gravity: float = Field(9.81, gt=0, le=30, description="gravitational acceleration [m/s^2]")

    @model_validator(mode="after")
    def _roll_stable(self) -> VehicleParameters:
        roll_moment = self.body.mass * self.gravity * self.body.cg_height_above_roll_axis
        stiffness = self.front.roll_stiffness + self.rear.roll_stiffness
        if stiffness <= roll_moment:
            raise ValueError(
                f"front.roll_stiffness + rear.roll_stiffness = {stiffness:g} N m/rad must exceed "
                f"m_b g h_c = {roll_moment:g} N m/rad, or the body falls over"
            )
        return self

    @property
    def wheelbase(self) -> float:
        """a + b [m]."""
        return self.cg_to_front_axle + self.cg_to_rear_axle

    @property
    def mass(self) -> float:
        """Total mass m = m_b + m_a,f + m_a,r [kg] (Eq. 5.1)."""
        return self.body.mass + self.front.unsprung_mass + self.rear.unsprung_mass

    def static_axle_loads(self) -> tuple[float, float]:
        """Static loads of the front and rear axles, both wheels together [N] (Eq. 5.10)."""
        weight = self.mass * self.gravity
        return weight * self.cg_to_rear_axle / self.wheelbase, weight * self.cg_to_front_axle / self.wheelbase


def builtin_vehicles() -> list[str]:
    """Names usable as ``builtin:NAME``."""
    return sorted(p.stem for p in VEHICLE_DIR.glob("*.yaml"))


def resolve_vehicle_path(ref: str | Path, *, base_dir: str | Path | None = None) -> Path:
    """The path a vehicle reference names: ``builtin:NAME`` or a path (relative to ``base_dir``)."""
    text = str(ref)
    if text.startswith(BUILTIN_PREFIX):
        name = text[len(BUILTIN_PREFIX):]
        path = VEHICLE_DIR / f"{name}.yaml"
        if not path.is_file():
            raise ConfigError(
                f"vehicle {text!r}: no built-in vehicle of that name; built-in: "
                + ", ".join(BUILTIN_PREFIX + n for n in builtin_vehicles())
            )
        return path
    path = Path(text).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    if not path.is_file():
        raise ConfigError(f"vehicle {text!r}: no such file ({path})")
    return path


def load_vehicle(ref: str | Path, *, base_dir: str | Path | None = None) -> VehicleParameters:
    """Read and validate a vehicle file; a relative tyre path is resolved against the file's folder."""
    path = resolve_vehicle_path(ref, base_dir=base_dir)
    params = load_config(path, VehicleParameters)
    tyre_file = params.tyre.file
    if not tyre_file.startswith(BUILTIN_PREFIX) and not Path(tyre_file).expanduser().is_absolute():
        resolved = (path.parent / tyre_file).resolve()
        params = params.model_copy(update={"tyre": params.tyre.model_copy(update={"file": str(resolved)})})
    return params
