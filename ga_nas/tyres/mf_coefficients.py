"""The coefficients of a Magic Formula .tir file: which the model reads, their defaults, the
input ranges, and the checks on them (for :class:`ga_nas.tyres.MagicFormula`)."""

from __future__ import annotations

import math

from ga_nas.errors import TyreFileError
from ga_nas.tyres.tir import TirFile

_REQUIRED = None  # marker: no default, the file must give it

# (name, section, default) for every version; defaults are the neutral values of terms an
# older file may lack.
_COMMON: tuple[tuple[str, str, float | None], ...] = (
    ("UNLOADED_RADIUS", "DIMENSION", _REQUIRED),
    ("FNOMIN", "VERTICAL", _REQUIRED),
    # longitudinal force (Fx0, and Fx at kappa = 0 through SHx, SVx)
    *((n, "LONGITUDINAL_COEFFICIENTS", _REQUIRED) for n in (
        "PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
        "PHX1", "PHX2", "PVX1", "PVX2", "RBX1", "RBX2", "RCX1", "REX1", "REX2", "RHX1",
    )),
    *((n, "LONGITUDINAL_COEFFICIENTS", 0.0) for n in ("PDX3", "PPX1", "PPX2", "PPX3", "PPX4", "RBX3")),
    # lateral force
    *((n, "LATERAL_COEFFICIENTS", _REQUIRED) for n in (
        "PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PKY1", "PKY2", "PKY3",
        "PHY1", "PHY2", "PVY1", "PVY2", "PVY3", "PVY4",
        "RBY1", "RBY2", "RBY3", "RCY1", "REY1", "REY2", "RHY1", "RHY2",
        "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6",
    )),
    *((n, "LATERAL_COEFFICIENTS", 0.0) for n in ("PEY5", "PKY5", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5", "RBY4")),
    # aligning moment
    *((n, "ALIGNING_COEFFICIENTS", _REQUIRED) for n in (
        "QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1",
        "QDZ1", "QDZ2", "QDZ3", "QDZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9",
        "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3", "QHZ4",
        "SSZ1", "SSZ2", "SSZ3", "SSZ4",
    )),
    *((n, "ALIGNING_COEFFICIENTS", 0.0) for n in ("QDZ10", "QDZ11", "PPZ1", "PPZ2")),
    # scaling factors (1 = no scaling)
    *((n, "SCALING_COEFFICIENTS", 1.0) for n in (
        "LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY", "LHY", "LVY",
        "LTR", "LRES", "LXAL", "LYKA", "LVYKA", "LS",
    )),
    # vertical / contact patch (contact length only)
    ("PFZ1", "VERTICAL", 0.0),
    ("BOTTOM_OFFST", "VERTICAL", 0.0),
)
_MF6X: tuple[tuple[str, str, float | None], ...] = (
    ("NOMPRES", "OPERATING_CONDITIONS", _REQUIRED),
    ("PKY4", "LATERAL_COEFFICIENTS", _REQUIRED),
    ("PKY6", "LATERAL_COEFFICIENTS", _REQUIRED),
    ("PKY7", "LATERAL_COEFFICIENTS", _REQUIRED),
)
_MF52: tuple[tuple[str, str, float | None], ...] = (
    ("PHY3", "LATERAL_COEFFICIENTS", _REQUIRED),
    ("PKY4", "LATERAL_COEFFICIENTS", 2.0),  # fixed at 2 in MF 5.2
)
# Range limits: (input, min key, max key, section).
_RANGES: tuple[tuple[str, str, str, str], ...] = (
    ("Fz", "FZMIN", "FZMAX", "VERTICAL_FORCE_RANGE"),
    ("alpha", "ALPMIN", "ALPMAX", "SLIP_ANGLE_RANGE"),
    ("gamma", "CAMMIN", "CAMMAX", "INCLINATION_ANGLE_RANGE"),
    ("kappa", "KPUMIN", "KPUMAX", "LONG_SLIP_RANGE"),
    ("pressure", "PRESMIN", "PRESMAX", "INFLATION_PRESSURE_RANGE"),
)


def read_coefficients(tir: TirFile) -> dict[str, float]:
    """The coefficients of ``tir`` by name (defaults filled in), checked finite and in range."""
    spec = _COMMON + (_MF52 if tir.version == "5.2" else _MF6X)
    p = {name: tir.number(name, section=section, default=default) for name, section, default in spec}
    # MF 5.2 names the camber scaling factors LGAY/LGAZ; MF 6.x calls them LKYC/LKZC.
    p["LKYC"] = tir.number("LKYC", section="SCALING_COEFFICIENTS", default=tir.number(
        "LGAY", section="SCALING_COEFFICIENTS", default=1.0))
    p["LKZC"] = tir.number("LKZC", section="SCALING_COEFFICIENTS", default=tir.number(
        "LGAZ", section="SCALING_COEFFICIENTS", default=1.0))
    if tir.version == "5.2":
        p["NOMPRES"] = tir.number("NOMPRES", section="OPERATING_CONDITIONS", default=0.0)
    for name, value in p.items():
        if not math.isfinite(value):
            raise TyreFileError(f"tyre file {tir.source}: coefficient {name} must be finite; got {value}")
    for name in ("UNLOADED_RADIUS", "FNOMIN"):
        if p[name] <= 0:
            raise TyreFileError(f"tyre file {tir.source}: {name} must be > 0; got {p[name]}")
    if tir.version != "5.2" and p["NOMPRES"] <= 0:
        raise TyreFileError(f"tyre file {tir.source}: NOMPRES must be > 0 Pa; got {p['NOMPRES']}")
    return p


def read_limits(tir: TirFile) -> dict[str, tuple[float, float]]:
    """``{input: (low, high)}`` from the file's range sections (``-inf``/``inf`` where absent)."""
    limits: dict[str, tuple[float, float]] = {}
    for quantity, lo_key, hi_key, section in _RANGES:
        lo = tir.number(lo_key, section=section, default=-math.inf)
        hi = tir.number(hi_key, section=section, default=math.inf)
        if lo > hi:
            raise TyreFileError(f"tyre file {tir.source}: [{section}] {lo_key} = {lo} exceeds {hi_key} = {hi}")
        limits[quantity] = (lo, hi)
    return limits


__all__ = ["read_coefficients", "read_limits"]
