"""The Magic Formula tyre model (MF 5.2 / PAC2002, MF 6.1, MF 6.2), steady state, as MFeval computes it.

Equation numbers (4.Ex) are those of Pacejka & Besselink, *Tire and Vehicle Dynamics*, 3rd ed.
(2012), Sec. 4.3.2; (Axx) are Besselink, Schmeitz & Pacejka (2010), VSD 48(S1), Appendix. The
choices follow TNO MF-Tyre as reproduced by MFeval 4.0 in ``useMode = 111`` (see
``/work/shared/reference/tyre-equations.md``):

- no ``alpha*``/``gamma*`` (``alpha* = alpha``, ``gamma* = gamma``), no turn slip (all zeta = 1);
- ``A_mu = 1`` (``LMUY' = LMUY*``), ``LMUV = 0`` (``LMUY* = LMUY``);
- TNO forms: ``Dt`` with signed ``QDZ3*gamma`` (A60), ``Bt`` with ``(1 + QBZ4*gamma + QBZ5*|gamma|)``
  (A58), ``alpha_eq`` via tangents (A54, A55), ``s`` with ``Fy/FNOMIN`` (A56), ``t *= LFZO``;
- the combined-slip solver is used at every ``kappa``: ``Fx = Gxa Fx0`` (non-zero at ``kappa = 0``
  through PHX/PVX), ``Fy = Gyk Fy0 + SVyk`` (``Gyk = 1`` and ``SVyk = 0`` at ``kappa = 0``) and
  ``Mz = -t Fy' + Mzr + s Fx`` (4.E71) with ``Fy' = Gyk Fy0(gamma = 0)`` (4.E74); MF 5.2 uses
  ``Mz = -t (Fy - SVyk) + Mzr + s Fx``;
- ``cos'alpha = cos(alpha)`` (forward rolling well above VXLOW: ``Vcx/Vc`` with ``Vcy = Vcx tan(alpha)``);
- limit checks (on by default, as MFeval's ``1xx`` modes): ``Fz`` is clipped to FZMAX (and to
  FZMIN from below in the ``Dt``, ``Dr`` of ``Mz``), ``alpha``, ``gamma``, ``kappa`` and the
  pressure to their ranges in the file; ``E`` factors are limited to ``<= 1``; ``muy`` is reported
  as ``|muy|``.

Friction: ``friction`` multiplies the file's LMUY (default 1: the file as is; with
``scale_lmux=True`` LMUX too). It scales the peak
``Dy``, ``SVy`` and ``Dr`` up and ``By``, ``Bt``, ``Br`` down, leaving the cornering stiffness
``Kya`` unchanged. ``mu`` in the output is the actual peak coefficient ``|muy|`` (4.E23) at the
load, camber and pressure, *with* that scaling -- not the LMUY factor, which is the ``friction``
column.

Inflation pressure: ``pressure`` [Pa] (default INFLPRES, else NOMPRES) enters through
``dpi = (p - NOMPRES)/NOMPRES`` (4.E2b) and the PPX/PPY/PPZ coefficients. A file without NOMPRES
(PAC2002) has no pressure model; passing a pressure for it is an error.

The model assumes steady forward rolling at a speed well above VXLOW (no low-speed model, no
speed-dependent friction); outputs do not depend on the speed then.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ga_nas.datasets.columns import TYRE_COLUMNS
from ga_nas.datasets.tyres.base import STIFFNESS_KEYS, assemble_output, prepare_inputs, require_positive
from ga_nas.datasets.tyres.base import sign_plus as sgn
from ga_nas.datasets.tyres.tir import TirFile, read_tir
from ga_nas.errors import DataError, TyreFileError


class TyreRangeWarning(UserWarning):
    """Inputs outside the ranges of the .tir file were clipped to them (limit checks)."""


# Small numbers against division by zero, with the sign of the quantity they protect (MFeval).
EPS_X = EPS_Y = EPS_K = 1e-6

# --------------------------------------------------------------------------- coefficients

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


def _read_coefficients(tir: TirFile) -> dict[str, float]:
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


def _read_limits(tir: TirFile) -> dict[str, tuple[float, float]]:
    """``{input: (low, high)}`` from the file's range sections (``-inf``/``inf`` where absent)."""
    limits: dict[str, tuple[float, float]] = {}
    for quantity, lo_key, hi_key, section in _RANGES:
        lo = tir.number(lo_key, section=section, default=-math.inf)
        hi = tir.number(hi_key, section=section, default=math.inf)
        if lo > hi:
            raise TyreFileError(f"tyre file {tir.source}: [{section}] {lo_key} = {lo} exceeds {hi_key} = {hi}")
        limits[quantity] = (lo, hi)
    return limits


# --------------------------------------------------------------------------- the model


@dataclass(frozen=True, eq=False)
class MagicFormula:
    """The Magic Formula of a .tir file, evaluated like MFeval 4.0 (see the module docstring).

    Build it with :meth:`from_tir`. ``limit_checks`` (default ``True``) clips the inputs to the
    ranges of the file and limits the ``E`` factors, as MFeval's ``useMode 1xx``.
    ``scale_lmux`` (default ``False``) lets ``friction`` multiply LMUX as well as LMUY, so that a
    low-friction road also lowers the longitudinal friction (use it for combined-slip data;
    with the default only the lateral friction changes, as in the MFeval oracle, and ``mu_u``
    can exceed 1 under braking or driving on low ``friction``).
    """

    tir: TirFile
    limit_checks: bool = True
    scale_lmux: bool = False

    name = "magic_formula"

    def __post_init__(self) -> None:
        object.__setattr__(self, "_p", _read_coefficients(self.tir))
        object.__setattr__(self, "_limits", _read_limits(self.tir))

    @classmethod
    def from_tir(cls, path: str | Path, *, limit_checks: bool = True, scale_lmux: bool = False) -> MagicFormula:
        """The model of a .tir file: a path, or ``builtin:tvd3`` / ``builtin:pac2002_185_80R14``.

        Raises :class:`TyreFileError` for an unreadable file, non-SI units, an unsupported
        FITTYP, or a missing or non-numeric coefficient (naming file, coefficient and section).
        """
        return cls(read_tir(path), limit_checks=limit_checks, scale_lmux=scale_lmux)

    # ------------------------------------------------------------------ identity

    @property
    def sha256(self) -> str:
        """SHA-256 (hex) of the .tir file."""
        return self.tir.sha256

    @property
    def fittyp(self) -> int:
        """The file's FITTYP (6 for a PAC2002 file without one)."""
        return self.tir.fittyp

    @property
    def version(self) -> str:
        """``"5.2"``, ``"6.1"`` or ``"6.2"``."""
        return self.tir.version

    @property
    def coefficients(self) -> Mapping[str, float]:
        """The coefficients the model uses (after defaults), by .tir name."""
        return dict(self._p)

    @property
    def limits(self) -> dict[str, tuple[float, float]]:
        """Input ranges of the file: ``{"Fz"|"alpha"|"gamma"|"kappa"|"pressure": (low, high)}``."""
        return dict(self._limits)

    @property
    def default_pressure(self) -> float | None:
        """INFLPRES, else NOMPRES [Pa]; ``None`` for a file without a pressure model."""
        if self._p["NOMPRES"] <= 0:
            return None
        return self.tir.number("INFLPRES", section="OPERATING_CONDITIONS", default=self._p["NOMPRES"])

    def __repr__(self) -> str:
        return (
            f"MagicFormula({self.tir.source!r}, MF {self.version}, FITTYP {self.fittyp}, "
            f"sha256 {self.sha256[:12]}..., limit_checks={self.limit_checks}, scale_lmux={self.scale_lmux})"
        )

    def describe(self) -> dict[str, Any]:
        """JSON-ready description for dataset sidecars."""
        return {
            "kind": self.name,
            "tir": self.tir.source,
            "sha256": self.sha256,
            "fittyp": self.fittyp,
            "version": self.version,
            "limit_checks": self.limit_checks,
            "pressure": self.default_pressure,
            "scale_lmux": self.scale_lmux,
            "friction": "multiplies LMUY of the file" + (" and LMUX" if self.scale_lmux else ""),
        }

    # ------------------------------------------------------------------ evaluation

    def evaluate(
        self,
        alpha: ArrayLike,
        Fz: ArrayLike,
        *,
        gamma: ArrayLike = 0.0,
        kappa: ArrayLike = 0.0,
        friction: ArrayLike = 1.0,
        pressure: ArrayLike | None = None,
    ) -> dict[str, np.ndarray]:
        """Steady-state forces and moment, keyed by ``TYRE_COLUMNS``.

        Parameters (broadcast together; scalars or arrays)
        ----------
        alpha: side slip angle [rad]. Fz: vertical load [N] (> 0). gamma: camber [rad].
        kappa: longitudinal slip [-] (> 0 driving). friction: factor on the file's LMUY (> 0).
        pressure: inflation pressure [Pa] (> 0); ``None`` = INFLPRES (else NOMPRES).

        ``mu`` is ``|muy|`` (4.E23), ``trail`` the pneumatic trail ``t`` (4.E73), ``friction``
        the LMUY factor. Raises :class:`DataError` naming the argument for bad input.
        """
        state = self.evaluate_detailed(alpha, Fz, gamma=gamma, kappa=kappa, friction=friction, pressure=pressure)
        return {key: state[key] for key in TYRE_COLUMNS}

    def evaluate_detailed(
        self,
        alpha: ArrayLike,
        Fz: ArrayLike,
        *,
        gamma: ArrayLike = 0.0,
        kappa: ArrayLike = 0.0,
        friction: ArrayLike = 1.0,
        pressure: ArrayLike | None = None,
    ) -> dict[str, np.ndarray]:
        """:meth:`evaluate` plus intermediate quantities of the formula: ``Fx0``, ``Fy0``,
        ``mux`` (4.E13), ``SVx`` [N] (4.E18),
        ``Kya`` [N/rad] (4.E25), ``Kyg0`` [N/rad] (4.E30), ``Kxk`` [N] (4.E15), ``SHy``, ``SVy``,
        ``Gxa``, ``Gyk``, ``SVyk``, ``Mzr`` [N m] (4.E75), ``s`` [m] (A56), ``pressure`` [Pa]."""
        values: dict[str, ArrayLike] = {
            "alpha": alpha, "kappa": kappa, "gamma": gamma, "Fz": Fz, "friction": friction,
        }
        if pressure is not None:
            if self.default_pressure is None:
                raise DataError(
                    f"tyre model input 'pressure' cannot be used with {self.tir.source}: the file has "
                    "no inflation pressure model (no NOMPRES); leave it out"
                )
            values["pressure"] = pressure
        x = prepare_inputs(**values)
        if pressure is not None:
            require_positive("pressure", x["pressure"], "Pa")
            p_in = x["pressure"]
        else:
            p_in = np.full(x["alpha"].shape, self.default_pressure or 0.0)
        state = self._solve(x["alpha"], x["Fz"], x["gamma"], x["kappa"], x["friction"], p_in)
        out = assemble_output(
            x,
            Fx=state["Fx"],
            Fy=state["Fy"],
            Mz=state["Mz"],
            mu=state["mu"],
            trail=state["trail"],
            friction=x["friction"],
        )
        for key, value in state.items():
            if key not in out:
                out[key] = np.array(np.broadcast_to(value, x["alpha"].shape), dtype=np.float64)
        out["pressure"] = np.array(p_in, dtype=np.float64)
        return out

    def _clip(self, name: str, value: np.ndarray, *, low: bool = True, high: bool = True) -> np.ndarray:
        """``value`` clipped to the file's range of input ``name`` (with limit checks on), with a
        :class:`TyreRangeWarning` saying how many values were changed."""
        if not self.limit_checks:
            return value
        lo, hi = self._limits[name]
        lo = lo if low else -math.inf
        hi = hi if high else math.inf
        outside = (value < lo) | (value > hi)
        if np.any(outside):
            warnings.warn(
                f"{self.tir.source}: {int(np.count_nonzero(outside))} value(s) of {name!r} outside the "
                f"file's range [{lo:g}, {hi:g}] were clipped to it (e.g. {value[outside].flat[0]:g})",
                TyreRangeWarning,
                stacklevel=4,
            )
            return np.clip(value, lo, hi)
        return value

    def _solve(
        self,
        alpha: np.ndarray,
        Fz_in: np.ndarray,
        gamma: np.ndarray,
        kappa: np.ndarray,
        friction: np.ndarray,
        pressure: np.ndarray,
    ) -> dict[str, np.ndarray]:
        """The combined-slip Magic Formula on checked, broadcast inputs (MFeval's solver order)."""
        p = self._p
        limit = self.limit_checks
        alpha = self._clip("alpha", alpha)
        gamma = self._clip("gamma", gamma)
        kappa = self._clip("kappa", kappa)
        Fz = self._clip("Fz", Fz_in, low=False)
        # Dt and Dr of the aligning moment use the load limited from below as well (MFeval).
        Fz_mz = self._clip("Fz", Fz, high=False)
        if p["NOMPRES"] > 0:
            pressure = self._clip("pressure", pressure)

        # (4.E1), (4.E2a,b); LMUV = 0 -> LMU* = LMU (4.E7); A_mu = 1 -> LMU' = LMU* (4.E8)
        Fz0p = p["FNOMIN"] * p["LFZO"]
        dfz = (Fz - Fz0p) / Fz0p
        dpi = (pressure - p["NOMPRES"]) / p["NOMPRES"] if p["NOMPRES"] > 0 else np.zeros_like(Fz)
        lmuy = p["LMUY"] * friction
        lmux = p["LMUX"] * friction if self.scale_lmux else p["LMUX"]

        fx = _fx0(p, Fz, kappa, gamma, dfz, dpi, lmux, limit)
        Kxk = fx["Kxk"]
        Gxa = _gxa(p, alpha, kappa, gamma, dfz, limit)
        Fx = Gxa * fx["Fx0"]  # (4.E50)

        fy = _fy0(p, self.version, Fz, alpha, gamma, dfz, dpi, lmuy, limit)
        Gyk, SVyk = _gyk(p, Fz, alpha, kappa, gamma, dfz, fy["muy"], limit)
        Fy = Gyk * fy["Fy0"] + SVyk  # (4.E58)

        # Aligning moment, (4.E71)-(4.E78) with (A54)-(A56)
        if np.any(gamma):
            fy_g0 = _fy0(p, self.version, Fz, alpha, np.zeros_like(gamma), dfz, dpi, lmuy, limit)
        else:
            fy_g0 = fy
        mz = _aligning(p, Fz_mz, alpha, kappa, gamma, dfz, dpi, lmuy, fy, Kxk, limit)
        s = p["UNLOADED_RADIUS"] * (p["SSZ1"] + p["SSZ2"] * (Fy / p["FNOMIN"]) + (p["SSZ3"] + p["SSZ4"] * dfz) * gamma) * p["LS"]
        if self.version == "5.2":
            # MF-Tyre 5.2 manual: the moment arm acts on Fy less the kappa-induced side force; the
            # SVyk here is MFeval's, evaluated with muy at gamma = 0.
            _, SVyk_g0 = _gyk(p, Fz, alpha, kappa, gamma, dfz, fy_g0["muy"], limit)
            Mz = -mz["t"] * (Fy - SVyk_g0) + mz["Mzr"] + s * Fx
        else:
            Fy_prime = Gyk * fy_g0["Fy0"]  # (4.E74), gamma = 0
            Mz = -mz["t"] * Fy_prime + mz["Mzr"] + s * Fx

        muy = np.abs(fy["muy"]) if limit else fy["muy"]
        return {
            "Fx": Fx,
            "Fy": Fy,
            "Mz": Mz,
            "mu": muy,
            "trail": mz["t"],
            "Fx0": fx["Fx0"],
            "mux": fx["mux"],
            "SVx": fx["SVx"],
            "Fy0": fy["Fy0"],
            "Kya": fy["Kya"],
            "Kyg0": fy["Kyg0"],
            "Kxk": Kxk,
            "SHy": fy["SHy"],
            "SVy": fy["SVy"],
            "Gxa": Gxa,
            "Gyk": Gyk,
            "SVyk": SVyk,
            "Mzr": mz["Mzr"],
            "s": s,
        }

    # ------------------------------------------------------------------ derived quantities

    def stiffnesses(
        self, Fz: ArrayLike, *, friction: ArrayLike = 1.0, pressure: ArrayLike | None = None
    ) -> dict[str, np.ndarray]:
        """Slopes of this model's ``Fy`` and ``Mz`` at ``alpha = gamma = kappa = 0`` [per rad],
        ISO-W signs (``C_Falpha < 0``, ``C_Malpha > 0`` for a normal tyre), by central differences
        (step 1e-5 rad). ``C_Falpha`` is close to, but not exactly, ``Kya`` (4.E25): the curve is
        shifted by SHy and SVy. Shape: the broadcast shape of ``Fz``, ``friction``, ``pressure``.
        """
        h = 1e-5
        x = prepare_inputs(Fz=Fz, friction=friction)
        Fz_, fr = x["Fz"], x["friction"]

        def at(alpha: float, gamma: float) -> dict[str, np.ndarray]:
            return self.evaluate(alpha, Fz_, gamma=gamma, friction=fr, pressure=pressure)

        a_up, a_dn, g_up, g_dn = at(h, 0.0), at(-h, 0.0), at(0.0, h), at(0.0, -h)
        return {
            "C_Falpha": (a_up["Fy"] - a_dn["Fy"]) / (2 * h),
            "C_Malpha": (a_up["Mz"] - a_dn["Mz"]) / (2 * h),
            "C_Fgamma": (g_up["Fy"] - g_dn["Fy"]) / (2 * h),
            "C_Mgamma": (g_up["Mz"] - g_dn["Mz"]) / (2 * h),
        }

    def contact_half_length(self, Fz: ArrayLike, *, pressure: ArrayLike | None = None) -> np.ndarray:
        """Half the contact length ``a`` [m] at load ``Fz`` [N], as MFeval's contact patch.

        MF 6.x: ``a = R0 (Q_RA2 rho/R0 + Q_RA1 sqrt(rho/R0))`` with ``rho = Fz / (Cz0 (1 + PFZ1 dpi))``;
        MF 5.2: ``a = R0 (Q_A2 Fz/Fz0 + Q_A1 sqrt(Fz/Fz0))`` (MFeval's empirical Q_A1, Q_A2 when the
        file has none). With limit checks the load is capped where the tyre would bottom on the rim.
        Needs VERTICAL_STIFFNESS (and Q_RA1, Q_RA2 for MF 6.x) in the file.
        """
        values: dict[str, ArrayLike] = {"Fz": Fz}
        if pressure is not None:
            values["pressure"] = pressure
        x = prepare_inputs(**values)
        p, tir = self._p, self.tir
        R0, Fz0 = p["UNLOADED_RADIUS"], p["FNOMIN"]
        Cz0 = tir.number("VERTICAL_STIFFNESS", section="VERTICAL")
        if pressure is not None and p["NOMPRES"] > 0:
            press = self._clip("pressure", x["pressure"])
        else:
            press = np.full(x["Fz"].shape, self.default_pressure or 0.0)
        dpi = (press - p["NOMPRES"]) / p["NOMPRES"] if p["NOMPRES"] > 0 else np.zeros_like(x["Fz"])
        NCz = Cz0 * (1 + p["PFZ1"] * dpi)
        Fz_ = x["Fz"]
        if self.limit_checks and "RIM_RADIUS" in tir:
            Rrim = tir.number("RIM_RADIUS", section="DIMENSION")
            max_fz = (R0 - Rrim - p["BOTTOM_OFFST"]) * NCz
            Fz_ = np.where(R0 - Fz_ / NCz - (Rrim + p["BOTTOM_OFFST"]) < 0, max_fz, Fz_)
        if self.version == "5.2":
            qa1 = tir.number("Q_A1", section="VERTICAL", default=0.0)
            qa2 = tir.number("Q_A2", section="VERTICAL", default=0.0)
            if qa1 == 0.0 and qa2 == 0.0:
                y = math.log10(R0 * Cz0 / Fz0)  # MFeval's empirical default
                qa1 = -0.0388 * y**3 + 0.2509 * y**2 - 0.6283 * y + 0.6279
                qa2 = 1.693 * qa1**2
            return R0 * (qa2 * Fz_ / Fz0 + qa1 * np.sqrt(Fz_ / Fz0))
        qra1 = tir.number("Q_RA1", section="CONTACT_PATCH")
        qra2 = tir.number("Q_RA2", section="CONTACT_PATCH")
        rho_r0 = Fz_ / (NCz * R0)
        return R0 * (qra2 * rho_r0 + qra1 * np.sqrt(rho_r0))


# --------------------------------------------------------------------------- equations


def _mf_sin(B: np.ndarray, C: float | np.ndarray, D: np.ndarray, E: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``D sin(C atan(B x - E (B x - atan(B x))))`` (4.E9, 4.E19)."""
    Bx = B * x
    return D * np.sin(C * np.arctan(Bx - E * (Bx - np.arctan(Bx))))


def _mf_cos(B: np.ndarray, C: float | np.ndarray, E: np.ndarray | float, x: np.ndarray) -> np.ndarray:
    """``cos(C atan(B x - E (B x - atan(B x))))`` (4.E33, 4.E51, 4.E59)."""
    Bx = B * x
    return np.cos(C * np.arctan(Bx - E * (Bx - np.arctan(Bx))))


def _limit_e(E: np.ndarray | float, limit: bool) -> np.ndarray | float:
    """Curvature factors E must not exceed 1 (4.E14, 4.E24, 4.E44, 4.E56, 4.E64)."""
    return np.minimum(E, 1.0) if limit else E


def _fx0(p, Fz, kappa, gamma, dfz, dpi, lmux, limit):
    """Pure longitudinal force Fx0 (4.E9)-(4.E18), slip stiffness Kxk (4.E15), mux (4.E13), SVx."""
    Cx = p["PCX1"] * p["LCX"]  # (4.E11)
    mux = (p["PDX1"] + p["PDX2"] * dfz) * (1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2) * (1 - p["PDX3"] * gamma**2) * lmux  # (4.E13)
    Dx = mux * Fz  # (4.E12)
    Kxk = Fz * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz) * (1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2) * p["LKX"]  # (4.E15)
    Bx = Kxk / (Cx * Dx + EPS_X * sgn(Dx))  # (4.E16)
    SHx = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]  # (4.E17)
    SVx = Fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * lmux  # (4.E18)
    kappa_x = kappa + SHx  # (4.E10)
    Ex = (p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2) * (1 - p["PEX4"] * sgn(kappa_x)) * p["LEX"]  # (4.E14)
    Ex = _limit_e(Ex, limit)
    return {"Fx0": _mf_sin(Bx, Cx, Dx, Ex, kappa_x) + SVx, "Kxk": Kxk, "mux": mux, "SVx": SVx}


def _gxa(p, alpha, kappa, gamma, dfz, limit):
    """Weighting of Fx by side slip, Gxa (4.E51)-(4.E57)."""
    Cxa = p["RCX1"]  # (4.E55)
    Exa = _limit_e(p["REX1"] + p["REX2"] * dfz, limit)  # (4.E56)
    SHxa = p["RHX1"]  # (4.E57)
    Bxa = (p["RBX1"] + p["RBX3"] * gamma**2) * np.cos(np.arctan(p["RBX2"] * kappa)) * p["LXAL"]  # (4.E54)
    Gxa0 = _mf_cos(Bxa, Cxa, Exa, np.full_like(alpha, SHxa))  # (4.E52)
    return _mf_cos(Bxa, Cxa, Exa, alpha + SHxa) / Gxa0  # (4.E51), (4.E53)


def _fy0(p, version, Fz, alpha, gamma, dfz, dpi, lmuy, limit):
    """Pure lateral force Fy0 (4.E19)-(4.E30), MF 5.2 variant of SHy/Kyg0 where it applies."""
    Fz0p = p["FNOMIN"] * p["LFZO"]
    Kya = (
        p["PKY1"] * Fz0p * (1 + p["PPY1"] * dpi) * (1 - p["PKY3"] * np.abs(gamma))
        * np.sin(p["PKY4"] * np.arctan((Fz / Fz0p) / ((p["PKY2"] + p["PKY5"] * gamma**2) * (1 + p["PPY2"] * dpi))))
        * p["LKY"]
    )  # (4.E25)
    Kya_prime = Kya + EPS_K * sgn(Kya)  # (4.E39)
    SVyg = Fz * (p["PVY3"] + p["PVY4"] * dfz) * gamma * p["LKYC"] * lmuy  # (4.E28)
    if version == "5.2":
        # MF-Tyre 5.2 equation manual (as in MFeval): camber shifts the curve through PHY3
        Kya0 = p["PKY1"] * Fz0p * np.sin(p["PKY4"] * np.arctan(Fz / (p["PKY2"] * Fz0p))) * p["LKYC"]
        Kyg0 = (p["PHY3"] * Kya0 + Fz * (p["PVY3"] + p["PVY4"] * dfz)) * p["LKYC"]
        SHy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + p["PHY3"] * gamma * p["LKYC"]
    else:
        Kyg0 = Fz * (p["PKY6"] + p["PKY7"] * dfz) * (1 + p["PPY5"] * dpi) * p["LKYC"]  # (4.E30)
        SHy = (p["PHY1"] + p["PHY2"] * dfz) * p["LHY"] + (Kyg0 * gamma - SVyg) / Kya_prime  # (4.E27)
    SVy = Fz * (p["PVY1"] + p["PVY2"] * dfz) * p["LVY"] * lmuy + SVyg  # (4.E29)
    alpha_y = alpha + SHy  # (4.E20)
    Cy = p["PCY1"] * p["LCY"]  # (4.E21)
    muy = (p["PDY1"] + p["PDY2"] * dfz) * (1 + p["PPY3"] * dpi + p["PPY4"] * dpi**2) * (1 - p["PDY3"] * gamma**2) * lmuy  # (4.E23)
    Dy = muy * Fz  # (4.E22)
    Ey = (p["PEY1"] + p["PEY2"] * dfz) * (1 + p["PEY5"] * gamma**2 - (p["PEY3"] + p["PEY4"] * gamma) * sgn(alpha_y)) * p["LEY"]  # (4.E24)
    Ey = _limit_e(Ey, limit)
    By = Kya / (Cy * Dy + EPS_Y * sgn(Dy))  # (4.E26)
    Fy0 = _mf_sin(By, Cy, Dy, Ey, alpha_y) + SVy  # (4.E19)
    return {"Fy0": Fy0, "muy": muy, "Kya": Kya, "Kya_prime": Kya_prime, "Kyg0": Kyg0,
            "SHy": SHy, "SVy": SVy, "By": By, "Cy": Cy}


def _gyk(p, Fz, alpha, kappa, gamma, dfz, muy, limit):
    """Weighting of Fy by longitudinal slip, Gyk, and the kappa-induced side force SVyk (4.E59)-(4.E67)."""
    DVyk = muy * Fz * (p["RVY1"] + p["RVY2"] * dfz + p["RVY3"] * gamma) * np.cos(np.arctan(p["RVY4"] * alpha))  # (4.E67)
    SVyk = DVyk * np.sin(p["RVY5"] * np.arctan(p["RVY6"] * kappa)) * p["LVYKA"]  # (4.E66)
    SHyk = p["RHY1"] + p["RHY2"] * dfz  # (4.E65)
    Eyk = _limit_e(p["REY1"] + p["REY2"] * dfz, limit)  # (4.E64)
    Cyk = p["RCY1"]  # (4.E63)
    Byk = (p["RBY1"] + p["RBY4"] * gamma**2) * np.cos(np.arctan(p["RBY2"] * (alpha - p["RBY3"]))) * p["LYKA"]  # (4.E62)
    Gyk0 = _mf_cos(Byk, Cyk, Eyk, np.broadcast_to(SHyk, np.shape(Byk)))  # (4.E60)
    Gyk = _mf_cos(Byk, Cyk, Eyk, kappa + SHyk) / Gyk0  # (4.E59), (4.E61)
    return Gyk, SVyk


def _aligning(p, Fz, alpha, kappa, gamma, dfz, dpi, lmuy, fy, Kxk, limit):
    """Pneumatic trail t (4.E73) and residual moment Mzr (4.E75), combined slip, with
    ``Dt`` (A60), ``Bt`` (A58), ``alpha_eq`` (A54, A55). ``Fz`` is the low-limited load."""
    R0 = p["UNLOADED_RADIUS"]
    Fz0p = p["FNOMIN"] * p["LFZO"]
    cos_alpha = np.cos(alpha)  # cos'alpha = Vcx / Vc (4.E6)
    SHt = p["QHZ1"] + p["QHZ2"] * dfz + (p["QHZ3"] + p["QHZ4"] * dfz) * gamma  # (4.E35)
    Kya_prime = fy["Kya_prime"]
    SHf = fy["SHy"] + fy["SVy"] / Kya_prime  # (4.E38)
    alpha_r = alpha + SHf  # (4.E37)
    alpha_t = alpha + SHt  # (4.E34)
    Dt = (
        (p["QDZ1"] + p["QDZ2"] * dfz) * (1 - p["PPZ1"] * dpi) * (1 + p["QDZ3"] * gamma + p["QDZ4"] * gamma**2)
        * Fz * (R0 / Fz0p) * p["LTR"]
    )  # (A60)
    Bt = (p["QBZ1"] + p["QBZ2"] * dfz + p["QBZ3"] * dfz**2) * (1 + p["QBZ4"] * gamma + p["QBZ5"] * np.abs(gamma)) * p["LKY"] / lmuy  # (A58)
    Ct = p["QCZ1"]  # (4.E41)
    Et = (p["QEZ1"] + p["QEZ2"] * dfz + p["QEZ3"] * dfz**2) * (1 + (p["QEZ4"] + p["QEZ5"] * gamma) * (2 / np.pi) * np.arctan(Bt * Ct * alpha_t))  # (4.E44)
    Et = _limit_e(Et, limit)
    Dr = (
        Fz * R0
        * ((p["QDZ6"] + p["QDZ7"] * dfz) * p["LRES"]
           + ((p["QDZ8"] + p["QDZ9"] * dfz) * (1 + p["PPZ2"] * dpi) + (p["QDZ10"] + p["QDZ11"] * dfz) * np.abs(gamma)) * gamma * p["LKZC"])
        * lmuy * cos_alpha
    )  # (4.E47)
    Br = p["QBZ9"] * p["LKY"] / lmuy + p["QBZ10"] * fy["By"] * fy["Cy"]  # (4.E45)
    Cr = 1.0  # (4.E46), no turn slip
    k_ratio_sq = (Kxk / Kya_prime) ** 2 * kappa**2
    alpha_r_eq = np.arctan(np.sqrt(np.tan(alpha_r) ** 2 + k_ratio_sq)) * sgn(alpha_r)  # (A54)
    alpha_t_eq = np.arctan(np.sqrt(np.tan(alpha_t) ** 2 + k_ratio_sq)) * sgn(alpha_t)  # (A55)
    Mzr = Dr * np.cos(Cr * np.arctan(Br * alpha_r_eq))  # (4.E75)
    t = Dt * _mf_cos(Bt, Ct, Et, alpha_t_eq) * cos_alpha * p["LFZO"]  # (4.E73); LFZO as TNO's dteval
    return {"t": t, "Mzr": Mzr}


__all__ = ["STIFFNESS_KEYS", "MagicFormula", "TyreRangeWarning"]
