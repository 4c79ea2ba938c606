"""The brush tyre model of Pasterkamp (1997) Sec. 3.2, in ISO-W axes.

Physics (thesis notation, Eqs. 3.1-3.21): a contact line of half length ``a`` with
``a^2 = Q^2 Fz`` (Eq. 3.1), elastic tread elements of lateral stiffness ``c_p`` per unit length
and a parabolic pressure distribution ``qz = 3 Fz / (4 a) (1 - (x/a)^2)`` (Eq. 3.10). With the
load- and friction-free slip parameter ``phi = (2/3) c_p Q^2 |tan(alpha)|`` (Eq. 3.13) and
``psi = phi / mu``:

- partial sliding, ``psi < 1``: ``|Fy| = mu Fz psi (3 - 3 psi + psi^2)`` (Eq. 3.15),
  ``|Mz| = mu Fz a psi (1 - psi)^3`` (Eq. 3.16), ``t = a (1 - psi)^3 / (3 - 3 psi + psi^2)``
  (Eq. 3.17), so ``t(0) = a/3`` (Eq. 3.6) and ``C_Falpha = 2 c_p a^2`` (Eq. 3.7);
- total sliding, ``psi >= 1`` (from ``tan(alpha_sl) = 3 mu / (2 c_p Q^2)``, Eq. 3.18 on):
  ``|Fy| = mu Fz``, ``Mz = 0``, ``t = 0`` (Eqs. 3.19-3.21).

The thesis uses the adapted-SAE sign of ``alpha`` (``Fy > 0`` for ``alpha > 0``); here the sign
is flipped to ISO-W like the .tir files: ``alpha > 0`` gives ``Fy < 0`` and ``Mz > 0``.

Combined slip (Sec. 3.2.5, Eqs. 3.61-3.74), isotropic ``c_p`` and ``mu``: with
``kappa > 0`` driving (Eq. 3.62), the slip vector (ISO-W signs, Eq. 3.64 with the sign flipped
so that the force points along it) is ``sigma_x = kappa / (1 + kappa)``,
``sigma_y = tan(alpha) / (1 + kappa)``, ``sigma = |(sigma_x, sigma_y)|``; ``psi = theta sigma``
with ``theta = 2 c_p Q^2 / (3 mu)`` (Eq. 3.65); the force magnitude ``F`` is Eq. 3.66
(``mu Fz`` beyond ``sigma_sl``, Eq. 3.67) and points along the slip (Eq. 3.68):
``Fx = F sigma_x / sigma``, ``Fy = -F sigma_y / sigma``. The aligning moment (Eq. 3.71) is::

    Mz = -t Fy + Fx Fy (eps_x / C_cx - eps_y / C_cy) + s Fx

with ``t`` of Eq. 3.70 (the same function of ``psi``), the carcass stiffnesses ``C_cx, C_cy``
and the offset ``s`` of the line of action of ``Fx``. The last two terms are moments of forces
about ``z`` and keep their form in the right-handed ISO-W axes. The rigid carcass
(``C_cx = C_cy = None``) and ``s = 0`` are the defaults; at ``kappa = 0`` ``Fx = 0`` and the
model is exactly the pure side slip model above. A locked wheel (``kappa = -1``) slides fully.

Camber (Sec. 3.2.6; the similarity method, Eq. 4.3) shifts the curves horizontally:
``Fy`` (and ``Fx``) are evaluated at ``alpha_F = alpha + camber_force_ratio * gamma`` and the
pneumatic moment ``-t Fy`` at ``alpha_M = alpha + camber_moment_ratio * gamma``, where
``camber_force_ratio = C_Fgamma / C_Falpha`` and ``camber_moment_ratio = C_Mgamma / C_Malpha``
are ratios of ISO-W derivatives (default 0: no camber effect). ``trail`` is then the trail of
the moment evaluation, ``t(alpha_M)``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ga_nas.errors import ConfigError, DataError
from ga_nas.tyres.base import (
    UTILISATIONS,
    assemble_output,
    prepare_inputs,
    require_in_range,
)


def force_ratio(psi: np.ndarray) -> np.ndarray:
    """``F / (mu Fz) = psi (3 - 3 psi + psi^2) = 1 - (1 - psi)^3`` for ``psi < 1``, else 1 (Eq. 3.28)."""
    p = np.minimum(psi, 1.0)
    return p * (3.0 - 3.0 * p + p * p)


def trail_ratio(psi: np.ndarray) -> np.ndarray:
    """``t* = t / a = (1 - psi)^3 / (3 - 3 psi + psi^2)`` for ``psi < 1``, else 0 (Eq. 3.27c)."""
    p = np.minimum(psi, 1.0)
    return (1.0 - p) ** 3 / (3.0 - 3.0 * p + p * p)


@dataclass(frozen=True, kw_only=True)
class BrushTyre:
    """Brush tyre model with a parabolic pressure distribution (see the module docstring).

    Parameters
    ----------
    c_p:
        Tread element stiffness per unit length of the contact line [N/m^2] (> 0).
    Q:
        Contact length constant [m/N^0.5] (> 0): half contact length ``a = Q sqrt(Fz)`` (Eq. 3.1).
    camber_force_ratio:
        ``C_Fgamma / C_Falpha`` [-]: ``Fy`` is evaluated at ``alpha + camber_force_ratio * gamma``.
    camber_moment_ratio:
        ``C_Mgamma / C_Malpha`` [-] (ISO-W derivatives): the moment ``-t Fy`` is evaluated at
        ``alpha + camber_moment_ratio * gamma``.
    carcass_stiffness_x, carcass_stiffness_y:
        Carcass stiffnesses ``C_cx``, ``C_cy`` [N/m] (> 0), or ``None`` for a rigid carcass.
    carcass_eps_x, carcass_eps_y:
        Rolling-effect factors ``eps_x``, ``eps_y`` of Eq. 3.71 [-] (0..1).
    fx_offset:
        Offset ``s`` [m] of the line of action of ``Fx`` (Eq. 3.71), ``Mz += s Fx``.
    utilisation:
        ``"lateral"`` (Eq. 3.22, ``mu_u = Fy / (mu Fz)``) or ``"resultant"``
        (``hypot(Fx, Fy) / (mu Fz)``).
    """

    c_p: float
    Q: float
    camber_force_ratio: float = 0.0
    camber_moment_ratio: float = 0.0
    carcass_stiffness_x: float | None = None
    carcass_stiffness_y: float | None = None
    carcass_eps_x: float = 1.0
    carcass_eps_y: float = 1.0
    fx_offset: float = 0.0
    utilisation: str = "lateral"

    name = "brush"

    def __post_init__(self) -> None:
        if self.utilisation not in UTILISATIONS:
            raise ConfigError(
                f"brush tyre parameter 'utilisation' must be one of {', '.join(UTILISATIONS)}; got {self.utilisation!r}"
            )
        for field in ("c_p", "Q"):
            value = getattr(self, field)
            if not _is_finite_number(value) or value <= 0:
                raise ConfigError(f"brush tyre parameter {field!r} must be a finite number > 0; got {value!r}")
        for field in ("camber_force_ratio", "camber_moment_ratio", "fx_offset"):
            value = getattr(self, field)
            if not _is_finite_number(value):
                raise ConfigError(f"brush tyre parameter {field!r} must be a finite number; got {value!r}")
        for field in ("carcass_stiffness_x", "carcass_stiffness_y"):
            value = getattr(self, field)
            if value is not None and (not _is_finite_number(value) or value <= 0):
                raise ConfigError(
                    f"brush tyre parameter {field!r} must be a finite number > 0 [N/m] "
                    f"or None (rigid carcass); got {value!r}"
                )
        for field in ("carcass_eps_x", "carcass_eps_y"):
            value = getattr(self, field)
            if not _is_finite_number(value) or not 0.0 <= value <= 1.0:
                raise ConfigError(f"brush tyre parameter {field!r} must lie in [0, 1]; got {value!r}")

    # ------------------------------------------------------------------ constructors

    @classmethod
    def from_stiffness(
        cls, *, cornering_stiffness: float, half_length: float, Fz_nominal: float, **kwargs: Any
    ) -> BrushTyre:
        """The brush tyre with cornering stiffness ``|C_Falpha| = cornering_stiffness`` [N/rad]
        and half contact length ``a = half_length`` [m] at the load ``Fz_nominal`` [N].

        ``Q = a / sqrt(Fz_nominal)``, ``c_p = C_Falpha / (2 a^2)`` (Eqs. 3.1, 3.7). Further keyword
        arguments go to the constructor. ``cornering_stiffness`` is the magnitude (> 0).
        """
        for field, value in (
            ("cornering_stiffness", cornering_stiffness),
            ("half_length", half_length),
            ("Fz_nominal", Fz_nominal),
        ):
            if not _is_finite_number(value) or value <= 0:
                raise ConfigError(
                    f"brush tyre parameter {field!r} must be a finite number > 0; got {value!r}"
                    + (" (give the magnitude |dFy/dalpha|)" if field == "cornering_stiffness" else "")
                )
        Q = half_length / math.sqrt(Fz_nominal)
        c_p = cornering_stiffness / (2.0 * half_length**2)
        return cls(c_p=c_p, Q=Q, **kwargs)

    # ------------------------------------------------------------------ evaluation

    def evaluate(
        self,
        alpha: ArrayLike,
        Fz: ArrayLike,
        *,
        gamma: ArrayLike = 0.0,
        kappa: ArrayLike = 0.0,
        friction: ArrayLike = 1.0,
    ) -> dict[str, np.ndarray]:
        """Steady-state forces and moment.

        Parameters (all broadcast together; scalars or arrays)
        ----------
        alpha: side slip angle [rad], ``|alpha| < pi/2``.
        Fz: vertical load [N], > 0.
        gamma: camber angle [rad] (acts through the camber ratios only).
        kappa: longitudinal slip [-], ``>= -1`` (``-1`` = locked wheel); ``> 0`` driving.
        friction: the friction coefficient ``mu`` [-], > 0.

        Returns the ``TYRE_COLUMNS`` dict (float64 arrays of the broadcast shape); ``mu`` and
        ``friction`` are both the given ``mu``. Raises :class:`DataError` naming the argument.
        """
        x = prepare_inputs(alpha=alpha, kappa=kappa, gamma=gamma, Fz=Fz, friction=friction)
        half_pi = 0.5 * math.pi
        require_in_range("alpha", x["alpha"], -half_pi, half_pi, inclusive=False)
        if np.any(x["kappa"] < -1.0):
            bad = x["kappa"][x["kappa"] < -1.0].flat[0]
            raise DataError(f"tyre model input 'kappa' must be >= -1 (locked wheel); got {bad}")
        mu = x["friction"]
        Fz_ = x["Fz"]
        theta = 2.0 * self.c_p * self.Q**2 / (3.0 * mu)  # theta_y of Eq. 3.65 per unit slip

        alpha_f = x["alpha"] + self.camber_force_ratio * x["gamma"]
        Fx, Fy, _ = self._slip_forces(alpha_f, x["kappa"], Fz_, mu, theta)
        if self.camber_moment_ratio == self.camber_force_ratio:
            alpha_m = alpha_f
        else:
            alpha_m = x["alpha"] + self.camber_moment_ratio * x["gamma"]
        _, Fy_m, psi_m = self._slip_forces(alpha_m, x["kappa"], Fz_, mu, theta)

        trail = self.contact_half_length(Fz_) * trail_ratio(psi_m)  # Eq. 3.70
        Mz = -trail * Fy_m + Fx * Fy * self._carcass_compliance + self.fx_offset * Fx  # Eq. 3.71
        return assemble_output(x, Fx=Fx, Fy=Fy, Mz=Mz, mu=mu, trail=trail, friction=mu, utilisation=self.utilisation)

    @staticmethod
    def _slip_forces(
        alpha: np.ndarray, kappa: np.ndarray, Fz: np.ndarray, mu: np.ndarray, theta: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Fx, Fy, psi) of Eqs. 3.64-3.68 in ISO-W signs."""
        if np.any(np.abs(alpha) >= 0.5 * math.pi):
            raise DataError(
                "tyre model input 'gamma' shifts the camber-equivalent slip angle alpha + ratio*gamma "
                "outside (-pi/2, pi/2)"
            )
        tan_a = np.tan(alpha)
        one_k = 1.0 + kappa
        # Direction of the slip vector (kappa, tan alpha) / (1 + kappa): the factor 1/(1+kappa)
        # scales its length only, and a locked wheel (1 + kappa = 0) slides fully.
        norm = np.hypot(kappa, tan_a)
        with np.errstate(divide="ignore", invalid="ignore"):
            ux = np.where(norm > 0, kappa / norm, 0.0)
            uy = np.where(norm > 0, tan_a / norm, 0.0)
            sigma = np.where(one_k > 0, norm / one_k, np.inf)
        psi = theta * sigma
        F = mu * Fz * force_ratio(psi)  # Eq. 3.66
        # Eq. 3.68, ISO-W: Fy opposes tan(alpha); + 0.0 turns -0.0 into 0.0
        return F * ux + 0.0, -F * uy + 0.0, psi

    # ------------------------------------------------------------------ properties

    @property
    def _carcass_compliance(self) -> float:
        """``eps_x / C_cx - eps_y / C_cy`` [m/N] of Eq. 3.71 (0 for a rigid carcass)."""
        cx = 0.0 if self.carcass_stiffness_x is None else self.carcass_eps_x / self.carcass_stiffness_x
        cy = 0.0 if self.carcass_stiffness_y is None else self.carcass_eps_y / self.carcass_stiffness_y
        return cx - cy

    def contact_half_length(self, Fz: ArrayLike) -> np.ndarray:
        """``a = Q sqrt(Fz)`` [m] (Eq. 3.1), same shape as ``Fz`` [N] (> 0)."""
        x = prepare_inputs(Fz=Fz)
        return self.Q * np.sqrt(x["Fz"])

    def sliding_angle(self, friction: ArrayLike = 1.0) -> np.ndarray:
        """Slip angle [rad] (> 0) at which total sliding starts in pure side slip:
        ``tan(alpha_sl) = 3 mu / (2 c_p Q^2)`` (Eq. 3.18); independent of the load."""
        x = prepare_inputs(friction=friction)
        return np.arctan(3.0 * x["friction"] / (2.0 * self.c_p * self.Q**2))

    def stiffnesses(self, Fz: ArrayLike, *, friction: ArrayLike = 1.0) -> dict[str, np.ndarray]:
        """Slopes at zero slip and camber in ISO-W signs (independent of ``friction``):

        ``C_Falpha = -2 c_p a^2`` [N/rad] (Eq. 3.7), ``C_Malpha = (2/3) c_p a^3`` [N m/rad] (Eq. 3.8),
        ``C_Fgamma = camber_force_ratio * C_Falpha``, ``C_Mgamma = camber_moment_ratio * C_Malpha``.
        """
        x = prepare_inputs(Fz=Fz, friction=friction)
        a = self.Q * np.sqrt(x["Fz"])
        c_fa = -2.0 * self.c_p * a**2
        c_ma = (2.0 / 3.0) * self.c_p * a**3
        return {
            "C_Falpha": c_fa,
            "C_Malpha": c_ma,
            "C_Fgamma": self.camber_force_ratio * c_fa + 0.0,
            "C_Mgamma": self.camber_moment_ratio * c_ma + 0.0,
        }

    def describe(self) -> dict[str, Any]:
        """JSON-ready description: ``{"kind": "brush", <constructor parameters>}``."""
        return {"kind": self.name, **asdict(self)}


def _is_finite_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


__all__ = ["BrushTyre", "force_ratio", "trail_ratio"]
