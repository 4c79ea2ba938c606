"""The dataset columns that ga-nas knows: names, units and meaning.

Every dataset (generated or brought by a user) uses these names for these quantities.
Units are SI, angles in radians, tyre axes ISO-W (as in .tir files): a positive slip
angle gives a negative side force and a positive (restoring) aligning moment.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    description: str


_COLUMNS = [
    Column("alpha", "rad", "side slip angle"),
    Column("kappa", "-", "longitudinal slip"),
    Column("gamma", "rad", "camber (inclination) angle"),
    Column("Fz", "N", "vertical load"),
    Column("Fx", "N", "longitudinal force"),
    Column("Fy", "N", "lateral (side) force"),
    Column("Mz", "N m", "self-aligning moment"),
    Column("mu", "-", "friction coefficient (actual peak coefficient at this load and camber)"),
    Column("mu_u", "-", "utilised friction |planar force| / (mu Fz), with the sign of Fy"),
    Column("trail", "m", "pneumatic trail"),
    Column("friction", "-", "friction level of the design (LMUY for the Magic Formula, mu for the brush model)"),
    Column("split", "", "train / val / test"),
    # time series (vehicle manoeuvres)
    Column("t", "s", "time"),
    Column("manoeuvre", "", "manoeuvre name"),
    Column("wheel", "", "wheel: FL, FR, RL, RR"),
    Column("speed", "m/s", "vehicle speed"),
    Column("yaw_rate", "rad/s", "vehicle yaw rate"),
    Column("ay", "m/s^2", "vehicle lateral acceleration"),
    Column("steer", "rad", "road-wheel steering angle"),
]

#: name -> Column
COLUMNS: dict[str, Column] = {c.name: c for c in _COLUMNS}

#: The outputs of a tyre model's ``evaluate``, in this order.
TYRE_COLUMNS: tuple[str, ...] = (
    "alpha", "kappa", "gamma", "Fz", "Fx", "Fy", "Mz", "mu", "mu_u", "trail", "friction",
)

#: Columns that hold labels rather than numbers.
LABEL_COLUMNS: frozenset[str] = frozenset({"split", "manoeuvre", "wheel"})

SPLITS: tuple[str, ...] = ("train", "val", "test")


def unit_of(name: str) -> str:
    """The unit of a known column, or ``""`` for a column ga-nas does not know."""
    col = COLUMNS.get(name)
    return col.unit if col else ""
