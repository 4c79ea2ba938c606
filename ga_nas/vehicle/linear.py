"""The linear single-track ("bicycle") model of thesis Sec. 6.2.2 (Eqs. 6.1-6.5).

Two degrees of freedom, lateral velocity Vy and yaw rate r, at constant speed V; axle side
forces ``F_y = C alpha`` with the (negative, ISO-W) axle cornering stiffnesses C_f, C_r and the
slip angles of Eq. 6.4. Eq. 6.5 in state-space form, x = (Vy, r), u = (delta_f, delta_r)::

    dVy/dt = (C_f + C_r)/(m V) Vy + ((a C_f - b C_r)/(m V) - V) r - C_f/m delta_f - C_r/m delta_r
    dr/dt  = (a C_f - b C_r)/(I V) Vy + (a^2 C_f + b^2 C_r)/(I V) r - a C_f/I delta_f + b C_r/I delta_r

The thesis's equations hold in ISO axes as they stand (y, r, delta and C all change sign
together). Optionally the axle aligning stiffnesses ``C_M`` (``Mz = C_M alpha``, positive) are
added to the yaw equation, an extension of Eq. 6.5 for comparing with the two-track model,
whose yaw balance includes the tyres' aligning moments.

:meth:`LinearSingleTrack.from_model` builds it for a :class:`TwoTrackModel` from the model's
own tyres at the static loads and static camber, so that the two models share their linear
limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ga_nas.vehicle.tyres import evaluate_wheels


@dataclass(frozen=True)
class LinearSingleTrack:
    """Eq. 6.5. Stiffnesses per axle (both wheels) in ISO-W signs: ``C_f, C_r < 0`` [N/rad],
    ``CM_f, CM_r >= 0`` [N m/rad]; ``mass`` [kg], ``yaw_inertia`` [kg m^2], ``a, b`` [m]."""

    mass: float
    yaw_inertia: float
    a: float
    b: float
    C_f: float
    C_r: float
    CM_f: float = 0.0
    CM_r: float = 0.0

    @classmethod
    def from_model(cls, model, *, aligning: bool = False) -> LinearSingleTrack:
        """Axle stiffnesses from the model's tyres (left and right, mirrored) at the static loads and
        static camber, by central differences (1e-4 rad); ``aligning`` adds the aligning stiffnesses."""
        h = 1e-4
        alpha = np.array([[h] * 4, [-h] * 4])
        shape = alpha.shape
        out = evaluate_wheels(
            model.tyre, alpha,
            np.broadcast_to(model.Fz_static, shape).copy(),
            np.broadcast_to(model.gamma_static, shape).copy(),
            np.zeros(shape), np.ones(shape),
        )
        slope_f = (out["Fy"][0] - out["Fy"][1]) / (2 * h)
        slope_m = (out["Mz"][0] - out["Mz"][1]) / (2 * h)
        return cls(
            mass=model.m,
            yaw_inertia=model.I_z,
            a=model.a,
            b=model.b,
            C_f=float(slope_f[:2].sum()),
            C_r=float(slope_f[2:].sum()),
            CM_f=float(slope_m[:2].sum()) if aligning else 0.0,
            CM_r=float(slope_m[2:].sum()) if aligning else 0.0,
        )

    def matrices(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of ``dx/dt = A x + B u`` at ``speed`` [m/s] (Eq. 6.5, plus the aligning terms)."""
        m, I, a, b, V = self.mass, self.yaw_inertia, self.a, self.b, float(speed)
        Cf, Cr, Mf, Mr = self.C_f, self.C_r, self.CM_f, self.CM_r
        A = np.array([
            [(Cf + Cr) / (m * V), (a * Cf - b * Cr) / (m * V) - V],
            [(a * Cf - b * Cr + Mf + Mr) / (I * V), (a * a * Cf + b * b * Cr + a * Mf - b * Mr) / (I * V)],
        ])
        B = np.array([
            [-Cf / m, -Cr / m],
            [-(a * Cf + Mf) / I, (b * Cr - Mr) / I],
        ])
        return A, B

    def steady_state(self, speed: float, delta_f: float, delta_r: float = 0.0) -> tuple[float, float]:
        """Steady-state ``(Vy, r)`` [m/s, rad/s] for constant steering angles [rad]."""
        A, B = self.matrices(speed)
        x = -np.linalg.solve(A, B @ np.array([delta_f, delta_r], float))
        return float(x[0]), float(x[1])

    def yaw_rate_gain(self, speed: float) -> float:
        """Steady-state r / delta_f [1/s]."""
        return self.steady_state(speed, 1.0)[1]

    def curvature_gain(self, speed: float) -> float:
        """Steady-state path curvature per front steer, r / (V delta_f) [1/(m rad)]."""
        return self.yaw_rate_gain(speed) / float(speed)

    def understeer_gradient(self) -> float:
        """K [rad/(m/s^2)] in ``delta = L/R + K ay`` (without aligning moments): ``m (b/C_f' - a/C_r')/L``
        with ``C' = -C`` (positive stiffnesses)."""
        L = self.a + self.b
        return self.mass * (self.b / -self.C_f - self.a / -self.C_r) / L
