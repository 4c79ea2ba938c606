"""The contract every tyre model of ga-nas meets, and the input checks they share.

Axes and units
--------------
ISO-W (TYDEX W) axes as in .tir files: x forward, y to the left, z up. A positive slip angle
``alpha`` gives a negative side force ``Fy`` and a positive (restoring) aligning moment ``Mz``;
a positive longitudinal slip ``kappa`` (driving) gives a positive ``Fx``. SI units, angles in
radians.

Outputs
-------
``evaluate`` returns a ``dict[str, numpy.ndarray]`` keyed exactly by
:data:`ga_nas.columns.TYRE_COLUMNS`, every array float64 and of the broadcast shape
of the inputs:

========== ====== =============================================================================
key        unit   meaning
========== ====== =============================================================================
alpha      rad    side slip angle (as given, broadcast)
kappa      \\-     longitudinal slip (as given, broadcast)
gamma      rad    camber angle (as given, broadcast)
Fz         N      vertical load (as given, broadcast)
Fx         N      longitudinal force
Fy         N      lateral force
Mz         N m    aligning moment
mu         \\-     the actual (peak) friction coefficient at this load, camber, pressure
mu_u       \\-     utilised friction: ``Fy / (mu Fz)`` (``utilisation = "lateral"``, the
                  default, Pasterkamp Eq. 3.22) or ``hypot(Fx, Fy) / (mu Fz)`` with the
                  sign of ``Fy`` (``+`` where ``Fy == 0``) (``"resultant"``)
trail      m      pneumatic trail ``t``
friction   \\-     the friction level of the design (brush: ``mu``; Magic Formula: the LMUY factor)
========== ====== =============================================================================

Stiffnesses
-----------
``stiffnesses(Fz)`` returns the slopes at zero slip and zero camber of the model's own
outputs, in ISO-W signs (so for a normal tyre ``C_Falpha < 0`` and ``C_Malpha > 0``):
``C_Falpha = dFy/dalpha``, ``C_Malpha = dMz/dalpha``, ``C_Fgamma = dFy/dgamma``,
``C_Mgamma = dMz/dgamma`` [N/rad, N m/rad]. With these plain derivatives the camber-equivalent
slip angles of the similarity method (Pasterkamp Eq. 4.3) are
``alpha + (C_Fgamma/C_Falpha) gamma`` for ``Fy`` and ``alpha + (C_Mgamma/C_Malpha) gamma`` for
``Mz`` (:func:`camber_equivalent_slip`). The thesis writes ``alpha - (C_Mgamma/C_Malpha) gamma``
because its ``C_Malpha`` (Eq. 3.8) is the stiffness of ``-Mz``; the two are the same relation.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from ga_nas.columns import TYRE_COLUMNS
from ga_nas.errors import DataError

#: Definitions of the utilised friction ``mu_u`` (a tyre model's ``utilisation``): ``lateral``
#: is Pasterkamp's Eq. 3.22, ``mu_u = Fy / (mu Fz)``; ``resultant`` uses the planar force,
#: ``sgn(Fy) hypot(Fx, Fy) / (mu Fz)``. They differ only where ``Fx != 0``.
UTILISATIONS: tuple[str, ...] = ("lateral", "resultant")


def check_utilisation(value: str) -> str:
    """``value`` if it is one of :data:`UTILISATIONS`, else :class:`DataError` naming them."""
    if value not in UTILISATIONS:
        raise DataError(f"utilisation must be one of {', '.join(UTILISATIONS)}; got {value!r}")
    return value


#: Keys of the mapping returned by ``stiffnesses``.
STIFFNESS_KEYS: tuple[str, ...] = ("C_Falpha", "C_Malpha", "C_Fgamma", "C_Mgamma")


@runtime_checkable
class TyreModel(Protocol):
    """A steady-state tyre model evaluated on numpy arrays (see the module docstring).

    Implementations: :class:`~ga_nas.tyres.BrushTyre`,
    :class:`~ga_nas.tyres.MagicFormula`.
    """

    #: Short identifier of the model family, e.g. ``"brush"`` or ``"magic_formula"``.
    name: str

    def evaluate(
        self,
        alpha: ArrayLike,
        Fz: ArrayLike,
        *,
        gamma: ArrayLike = 0.0,
        kappa: ArrayLike = 0.0,
        friction: ArrayLike = 1.0,
    ) -> dict[str, np.ndarray]:
        """Forces and moment for broadcastable inputs (alpha [rad], Fz [N] > 0, gamma [rad],
        kappa [-], friction [-] > 0), keyed by ``TYRE_COLUMNS``.

        Raises :class:`ga_nas.errors.DataError` naming the argument for non-finite values,
        ``Fz <= 0``, ``friction <= 0`` or shapes that do not broadcast.
        """
        ...

    def stiffnesses(self, Fz: ArrayLike, *, friction: ArrayLike = 1.0) -> dict[str, np.ndarray]:
        """``C_Falpha, C_Malpha, C_Fgamma, C_Mgamma`` at load ``Fz`` (ISO-W derivatives, per rad)."""
        ...

    def contact_half_length(self, Fz: ArrayLike) -> np.ndarray:
        """Half the contact length ``a`` [m] at load ``Fz`` [N]."""
        ...

    def describe(self) -> dict[str, Any]:
        """JSON-ready description of the model (kind and parameters) for dataset sidecars."""
        ...


def camber_equivalent_slip(
    alpha: ArrayLike, gamma: ArrayLike, stiffnesses: Mapping[str, ArrayLike]
) -> tuple[np.ndarray, np.ndarray]:
    """Camber-equivalent slip angles (alpha_F, alpha_M) [rad] of Pasterkamp Eq. 4.3 (without the
    load/friction scaling), from the ISO-W derivatives returned by ``stiffnesses``::

        alpha_F = alpha + (C_Fgamma / C_Falpha) * gamma
        alpha_M = alpha + (C_Mgamma / C_Malpha) * gamma
    """
    alpha = np.asarray(alpha, dtype=np.float64)
    gamma = np.asarray(gamma, dtype=np.float64)
    s = {k: np.asarray(stiffnesses[k], dtype=np.float64) for k in STIFFNESS_KEYS}
    alpha_f = alpha + s["C_Fgamma"] / s["C_Falpha"] * gamma
    alpha_m = alpha + s["C_Mgamma"] / s["C_Malpha"] * gamma
    return alpha_f, alpha_m


# --------------------------------------------------------------------------- input checks


def as_finite_array(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as a float64 array; :class:`DataError` naming ``name`` if it is not numeric or
    holds a non-finite value."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"tyre model input {name!r} must be numeric; got {value!r}") from exc
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].flat[0]
        where = np.argwhere(~np.isfinite(arr))[0] if arr.ndim else ()
        at = f" at index {tuple(int(i) for i in where)}" if arr.ndim else ""
        raise DataError(f"tyre model input {name!r} must be finite; got {bad}{at}")
    return arr


def require_positive(name: str, arr: np.ndarray, unit: str = "") -> None:
    """:class:`DataError` naming ``name`` unless every element of ``arr`` is > 0."""
    if np.any(arr <= 0):
        bad = arr[arr <= 0].flat[0]
        u = f" {unit}" if unit else ""
        raise DataError(f"tyre model input {name!r} must be > 0; got {bad}{u}")


def require_in_range(name: str, arr: np.ndarray, low: float, high: float, *, inclusive: bool) -> None:
    """:class:`DataError` naming ``name`` unless ``low <= arr <= high`` (``<`` if not inclusive)."""
    ok = (arr >= low) & (arr <= high) if inclusive else (arr > low) & (arr < high)
    if not np.all(ok):
        bad = arr[~ok].flat[0]
        br = ("[", "]") if inclusive else ("(", ")")
        raise DataError(f"tyre model input {name!r} must lie in {br[0]}{low}, {high}{br[1]}; got {bad}")


def prepare_inputs(**values: ArrayLike) -> dict[str, np.ndarray]:
    """Check (finite, numeric) and broadcast the named inputs to one common shape.

    ``Fz`` and ``friction``, if given, must also be > 0. Returns read-only broadcast views
    (copy before writing into them).
    """
    arrays = {name: as_finite_array(name, v) for name, v in values.items()}
    if "Fz" in arrays:
        require_positive("Fz", arrays["Fz"], "N")
    if "friction" in arrays:
        require_positive("friction", arrays["friction"])
    try:
        broadcast = np.broadcast_arrays(*arrays.values())
    except ValueError as exc:
        shapes = ", ".join(f"{k}{a.shape}" for k, a in arrays.items())
        raise DataError(f"tyre model inputs do not broadcast to one shape: {shapes}") from exc
    return dict(zip(arrays, broadcast, strict=True))


def sign_plus(x: np.ndarray) -> np.ndarray:
    """``sgn(x)`` with ``sgn(0) = +1`` (the convention of the Magic Formula's eps terms)."""
    return np.where(x < 0, -1.0, 1.0)


def assemble_output(
    inputs: Mapping[str, np.ndarray],
    *,
    Fx: np.ndarray,
    Fy: np.ndarray,
    Mz: np.ndarray,
    mu: np.ndarray,
    trail: np.ndarray,
    friction: np.ndarray,
    utilisation: str = "lateral",
) -> dict[str, np.ndarray]:
    """The ``evaluate`` result keyed by ``TYRE_COLUMNS``: inputs, outputs and ``mu_u``.

    ``utilisation``: ``"lateral"`` (Eq. 3.22), ``mu_u = Fy / (mu Fz)``, or ``"resultant"``,
    ``mu_u = hypot(Fx, Fy) / (mu Fz)`` with the sign of ``Fy`` (``+`` where ``Fy == 0``).
    """
    Fz = inputs["Fz"]
    if check_utilisation(utilisation) == "lateral":
        mu_u = Fy / (mu * Fz)
    else:
        mu_u = np.hypot(Fx, Fy) / (mu * Fz) * sign_plus(Fy)
    values = {
        "alpha": inputs["alpha"],
        "kappa": inputs["kappa"],
        "gamma": inputs["gamma"],
        "Fz": Fz,
        "Fx": Fx,
        "Fy": Fy,
        "Mz": Mz,
        "mu": mu,
        "mu_u": mu_u,
        "trail": trail,
        "friction": friction,
    }
    shape = np.broadcast_shapes(*(np.shape(v) for v in values.values()))
    return {
        key: np.array(np.broadcast_to(np.asarray(values[key], dtype=np.float64), shape))
        for key in TYRE_COLUMNS
    }


__all__ = [
    "STIFFNESS_KEYS",
    "UTILISATIONS",
    "TyreModel",
    "check_utilisation",
    "as_finite_array",
    "assemble_output",
    "camber_equivalent_slip",
    "prepare_inputs",
    "require_in_range",
    "require_positive",
    "sign_plus",
]
