"""The dataset columns that ga-nas knows: names, units and meaning.

Every dataset (generated or brought by a user) uses these names for these quantities.
Units are SI, angles in radians, tyre axes ISO-W (as in .tir files): a positive slip
angle gives a negative side force and a positive (restoring) aligning moment.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from ga_nas.errors import DataError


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
    # suspension sensors of the front wheels (thesis Sec. 5.4.1; ga_nas.vehicle.suspension)
    Column("steer_wheel", "rad", "steering-wheel angle (the potentiometer at the steering wheel)"),
    Column("wishbone", "rad", "sway angle of this wheel's lower arm relative to the body (positive: wheel up)"),
    Column("wishbone_other", "rad", "the other front wheel's wishbone angle (for the anti-roll bar)"),
    Column("kingpin_Fx", "N", "force at the gauged lower ball joint along the wheel carrier's x axis"),
    Column("kingpin_Fy", "N", "force at the gauged lower ball joint along the wheel carrier's y axis"),
    Column("link_force", "N", "axial force in the steering link (tension positive)"),
    Column("wishbone_rate", "rad/s", "sway rate of this wheel's lower arm, d(wishbone)/dt (the travel-speed sensor)"),
    # exact friction labels, kept beside inexact ones (a spec's labels section; ga_nas.datasets.labels)
    Column("mu_exact", "-", "the exact mu where the mu column holds an inexact (measured) label"),
    Column("mu_u_exact", "-", "the exact mu_u where the mu_u column holds an inexact (measured) label"),
    # load-normalised signals (thesis Eq. 3.26), derived from the measured ones on demand
    Column("Fx_Fz", "-", "Fx / Fz, the load-normalised longitudinal force"),
    Column("Fy_Fz", "-", "Fy / Fz, the load-normalised side force (Eq. 3.26a)"),
    Column("Mz_Fz", "m", "Mz / Fz, the load-normalised aligning moment (Eq. 3.26b without the contact length)"),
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


#: Derived signal -> the measured signals it is computed from (numerator, load).
DERIVED: dict[str, tuple[str, str]] = {"Fx_Fz": ("Fx", "Fz"), "Fy_Fz": ("Fy", "Fz"), "Mz_Fz": ("Mz", "Fz")}


def base_columns(names: Iterable[str]) -> list[str]:
    """``names`` with every derived signal replaced by the measured signals it needs (in order, once)."""
    out: list[str] = []
    for name in names:
        out.extend(DERIVED.get(name, (name,)))
    return list(dict.fromkeys(out))


def derive(name: str, values: Mapping[str, Any]) -> Any:
    """The derived signal ``name`` from ``values`` (a mapping or DataFrame of its base signals).

    The load-normalised signals divide by Fz, which must be positive (a lifted wheel has no
    normalised force): :class:`~ga_nas.errors.DataError` otherwise.
    """
    import numpy as np

    numerator, load = DERIVED[name]
    Fz = np.asarray(values[load], dtype=np.float64)
    if np.any(~(Fz > 0)):
        raise DataError(f"{name} = {numerator} / {load} needs {load} > 0; {int(np.sum(~(Fz > 0)))} value(s) are not")
    return np.asarray(values[numerator], dtype=np.float64) / Fz


def with_derived(frame: Any, names: Iterable[str]) -> Any:
    """A copy of the DataFrame ``frame`` with the derived signals among ``names`` added (if absent)."""
    todo = [n for n in dict.fromkeys(names) if n in DERIVED and n not in frame.columns]
    if not todo:
        return frame
    missing = sorted({b for n in todo for b in DERIVED[n] if b not in frame.columns})
    if missing:
        raise DataError(f"the derived signal(s) {', '.join(todo)} need the column(s) {', '.join(missing)}")
    frame = frame.copy()
    for name in todo:
        frame[name] = derive(name, frame)
    return frame


def unit_of(name: str) -> str:
    """The unit of a known column, or ``""`` for a column ga-nas does not know."""
    col = COLUMNS.get(name)
    return col.unit if col else ""
