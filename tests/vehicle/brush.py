"""A brush tyre (parabolic pressure, isotropic combined slip; ISO-W) as a test double.

The vehicle model is written against the small ``evaluate`` protocol; this tyre lets its tests
exercise the model with a second, closed-form tyre, including ply-steer-like offsets that the
right-hand wheels must mirror. Equations: ``/work/shared/reference/tyre-equations.md``.
"""

from __future__ import annotations

import numpy as np


class BrushTyre:
    """Brush model with contact half-length a = a0 sqrt(Fz / Fz0); ``friction`` is mu itself.

    Args:
        c_p: tread stiffness per unit length [N/m^2].
        a0: contact half-length at ``nominal_load`` [m].
        nominal_load: Fz0 [N].
        offset: a side force offset per unit load (like ply steer), added to Fy [-].
        camber_stiffness: d(Fy)/d(gamma) per unit load [1/rad] (ISO-W: negative).
    """

    def __init__(self, c_p=2.0e7, a0=0.075, nominal_load=4000.0, offset=0.0, camber_stiffness=0.0):
        self.c_p = c_p
        self.a0 = a0
        self.nominal_load = nominal_load
        self.offset = offset
        self.camber_stiffness = camber_stiffness

    def evaluate(self, alpha, Fz, *, gamma=0.0, kappa=0.0, friction=1.0):
        alpha, Fz, gamma, kappa, mu = np.broadcast_arrays(
            np.asarray(alpha, float), np.asarray(Fz, float), np.asarray(gamma, float),
            np.asarray(kappa, float), np.asarray(friction, float),
        )
        load = np.maximum(Fz, 1e-9)
        a = self.a0 * np.sqrt(load / self.nominal_load)
        # The camber and offset terms act as an extra lateral slip, so saturation still holds.
        extra = (self.offset + self.camber_stiffness * gamma) * load / (2 * self.c_p * a**2)
        sigma_x = kappa / (1 + kappa)
        sigma_y = (np.tan(alpha) - extra) / (1 + kappa)
        sigma = np.hypot(sigma_x, sigma_y)
        theta = 2 * self.c_p * a**2 / (3 * mu * load)
        ts = np.minimum(theta * sigma, 1.0)
        F = mu * load * (1 - (1 - ts) ** 3)
        safe = np.where(sigma > 0, sigma, 1.0)
        Fx = F * sigma_x / safe
        Fy = -F * sigma_y / safe
        Mz = mu * load * a * theta * sigma_y * (1 - ts) ** 3 / (1 + 0 * ts)
        Mz = np.where(ts >= 1, 0.0, Mz)
        with np.errstate(divide="ignore", invalid="ignore"):
            trail = np.where(np.abs(Fy) > 1e-9, -Mz / Fy, a / 3)
        mu_u = np.sign(Fy) * np.hypot(Fx, Fy) / (mu * load)
        return {
            "alpha": alpha, "kappa": kappa, "gamma": gamma, "Fz": Fz, "Fx": Fx, "Fy": Fy, "Mz": Mz,
            "mu": mu.copy(), "mu_u": mu_u, "trail": trail, "friction": mu.copy(),
        }


class SmoothTyre:
    """A smooth saturating tyre, ``Fy = -mu Fz tanh(C alpha / (mu Fz))`` with ``C = c Fz^0.8``,
    ``Mz = t0 C alpha / cosh^2(...)``, ``Fx = mu Fz tanh(Ck kappa / (mu Fz))``: infinitely
    differentiable, for checking the integrator's order."""

    nominal_load = 4000.0

    def evaluate(self, alpha, Fz, *, gamma=0.0, kappa=0.0, friction=1.0):
        alpha, Fz, gamma, kappa, mu = np.broadcast_arrays(
            np.asarray(alpha, float), np.asarray(Fz, float), np.asarray(gamma, float),
            np.asarray(kappa, float), np.asarray(friction, float),
        )
        C = 13.0 * Fz**0.8 * 4000.0**0.2
        x = (C * alpha - 0.9 * Fz * gamma) / (mu * Fz)
        Fy = -mu * Fz * np.tanh(x)
        Mz = 0.03 * C * alpha / np.cosh(x) ** 2
        Fx = mu * Fz * np.tanh(20.0 * kappa / mu)
        return {
            "alpha": alpha, "kappa": kappa, "gamma": gamma, "Fz": Fz, "Fx": Fx, "Fy": Fy, "Mz": Mz,
            "mu": mu.copy(), "mu_u": np.sign(Fy) * np.hypot(Fx, Fy) / (mu * Fz),
            "trail": 0.03 / np.cosh(x) ** 2, "friction": mu.copy(),
        }
