"""The tyres of the vehicle: a small protocol, the mirror image for the right-hand wheels, loading.

The vehicle model needs nothing of a tyre model but ``evaluate`` (:class:`SteadyStateTyre`, a
subset of :class:`ga_nas.tyres.TyreModel`), so the Magic Formula, the brush model or a
test double all fit. A vehicle file's tyre is a Magic Formula .tir file (:func:`load_tyre`).

**Mirroring.** A tyre property file describes a tyre mounted on the left of the car. On the
right the same tyre is turned round, so its characteristic is the mirror image, as tyre
simulation tools do it (TNO MF-Tyre's ``TYRESIDE = RIGHT``)::

    Fy_R(alpha, gamma) = -Fy_L(-alpha, -gamma),   Mz_R(alpha, gamma) = -Mz_L(-alpha, -gamma)

(Fx, mu and the trail are unchanged; mu_u, signed like Fy, changes sign). With it the car is
left-right symmetric: the ply-steer and conicity offsets of the TVD3 tyre (PHY1, PVY1, ...)
cancel between the two wheels of an axle instead of pulling the car to one side, and the
response to a steer of -delta is the mirror image of that to +delta.

All wheel quantities that :func:`evaluate_wheels` takes and returns are in each wheel's ISO-W
axes as seen from the car: x forward along the wheel, y to the car's left, z up, for all four
wheels alike (a positive gamma leans the top of the wheel to the right).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class SteadyStateTyre(Protocol):
    """Steady-state tyre forces, vectorised (ISO-W axes, SI units, radians).

    ``evaluate(alpha, Fz, gamma=, kappa=, friction=)`` takes equal-shaped arrays and returns a
    mapping with at least ``Fx``, ``Fy``, ``Mz`` [N, N m], ``mu`` (the actual peak friction
    coefficient at that load), ``mu_u`` (utilised friction, signed like Fy) and ``trail`` [m].
    ``friction`` scales the friction (LMUY for the Magic Formula); mu must be proportional to it.
    """

    def evaluate(
        self,
        alpha: np.ndarray,
        Fz: np.ndarray,
        *,
        gamma: np.ndarray | float = 0.0,
        kappa: np.ndarray | float = 0.0,
        friction: np.ndarray | float = 1.0,
    ) -> Mapping[str, np.ndarray]: ...


#: +1 for the left wheels, -1 for the right (FL, FR, RL, RR).
SIDE = np.array([1.0, -1.0, 1.0, -1.0])


def evaluate_wheels(
    tyre: SteadyStateTyre,
    alpha: np.ndarray,
    Fz: np.ndarray,
    gamma: np.ndarray,
    kappa: np.ndarray,
    friction: np.ndarray,
    *,
    full: bool = False,
) -> dict[str, np.ndarray]:
    """The four tyres of a batch of cars; inputs of shape (n, 4) in wheel order FL, FR, RL, RR.

    Returns ``Fx``, ``Fy``, ``Mz`` (and with ``full`` also ``mu``, ``mu_u``, ``trail``) of shape (n, 4),
    in car-side ISO-W axes (see the module docstring), the right-hand wheels mirrored.
    """
    shape = alpha.shape
    side = np.broadcast_to(SIDE, shape).ravel()
    out = tyre.evaluate(
        alpha.ravel() * side,
        Fz.ravel(),
        gamma=gamma.ravel() * side,
        kappa=kappa.ravel(),
        friction=friction.ravel(),
    )
    result = {
        "Fx": np.asarray(out["Fx"], float).reshape(shape),
        "Fy": (np.asarray(out["Fy"], float) * side).reshape(shape),
        "Mz": (np.asarray(out["Mz"], float) * side).reshape(shape),
    }
    if full:
        result["mu"] = np.asarray(out["mu"], float).reshape(shape)
        result["mu_u"] = (np.asarray(out["mu_u"], float) * side).reshape(shape)
        result["trail"] = np.asarray(out["trail"], float).reshape(shape)
    return result


def nominal_load(tyre: Any) -> float | None:
    """The tyre's nominal load FNOMIN [N] if it tells it, else ``None``."""
    for name in ("nominal_load", "FNOMIN"):
        value = getattr(tyre, name, None)
        if isinstance(value, int | float) and value > 0:
            return float(value)
    coefficients = getattr(tyre, "coefficients", None)  # MagicFormula: the .tir coefficients
    if isinstance(coefficients, Mapping) and isinstance(coefficients.get("FNOMIN"), int | float):
        return float(coefficients["FNOMIN"])
    return None


def load_tyre(file: str | Path, *, residuals: str = "mfeval", utilisation: str = "lateral") -> SteadyStateTyre:
    """The Magic Formula tyre of a property file (``builtin:NAME`` or a path), with the given
    ``residuals`` (``"mfeval"`` or ``"thesis"``) and ``utilisation`` (``"lateral"`` or
    ``"resultant"``), see :class:`~ga_nas.tyres.MagicFormula`.

    The road's friction scales the longitudinal friction as well as the lateral one
    (``scale_lmux=True``): on a slippery road the drive force takes its share of a smaller
    friction budget, and ``mu_u`` stays at or below 1.
    """
    from ga_nas.tyres import MagicFormula

    return MagicFormula.from_tir(str(file), scale_lmux=True, residuals=residuals, utilisation=utilisation)
