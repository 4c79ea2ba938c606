"""Fixed-step RK4 simulation of a batch of manoeuvres with the two-track model.

All manoeuvres of a batch are integrated together (arrays of shape (n, ...)): the cost of a
step is dominated by numpy's per-call overhead on the small per-wheel arrays, so ten
manoeuvres cost hardly more than one. A shorter manoeuvre is simply cut from the longer
common run (a manoeuvre's result never depends on the others of its batch: each row of the
arrays is integrated independently).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ga_nas.datasets.vehicle.friction import CompiledFriction, FrictionField
from ga_nas.datasets.vehicle.model import (
    HEADING,
    POS_X,
    POS_Y,
    ROLL,
    SLIP,
    VY,
    YAW_RATE,
    TwoTrackModel,
)
from ga_nas.errors import ConfigError

#: Per-wheel signals of a :class:`Trajectory`, each of shape (n_samples, 4).
WHEEL_SIGNALS: tuple[str, ...] = (
    "alpha", "kappa", "gamma", "Fz", "Fx", "Fy", "Mz", "mu", "mu_u", "trail", "friction", "mu_road",
)
#: Vehicle signals of a :class:`Trajectory`, each of shape (n_samples,).
VEHICLE_SIGNALS: tuple[str, ...] = (
    "speed", "yaw_rate", "ay", "steer", "Vy", "roll", "X", "Y", "heading",
    "load_residual_front", "load_residual_rear", "drive_residual",
)


@dataclass(frozen=True)
class ManoeuvreInput:
    """What the simulation needs of one manoeuvre.

    Args:
        speed: forward speed [m/s].
        steer: a function of time t [s] (array) -> road-wheel steer [rad] (array).
        friction: the road.
        duration: simulated time [s].
    """

    speed: float
    steer: object
    friction: CompiledFriction
    duration: float


@dataclass(frozen=True)
class Trajectory:
    """The simulated time series of one manoeuvre, sampled at ``t`` (n_samples,).

    ``wheel[name]`` is (n_samples, 4) in wheel order FL, FR, RL, RR (see :data:`WHEEL_SIGNALS`),
    ``vehicle[name]`` is (n_samples,) (see :data:`VEHICLE_SIGNALS`). Wheel quantities are in
    each wheel's ISO-W axes as seen from the car (y to the car's left for all wheels).
    """

    t: np.ndarray
    wheel: dict[str, np.ndarray]
    vehicle: dict[str, np.ndarray]
    lift_off: np.ndarray = field(repr=False)

    @property
    def n_samples(self) -> int:
        return int(self.t.shape[0])


def simulate(
    model: TwoTrackModel,
    manoeuvres: Sequence[ManoeuvreInput],
    *,
    rate: float = 100.0,
    substeps: int = 1,
) -> list[Trajectory]:
    """Integrate the manoeuvres (fixed-step RK4, ``substeps`` steps per sample at ``rate`` Hz).

    Each manoeuvre starts in straight running at its speed at X = Y = 0, heading along +X.
    """
    if not rate > 0:
        raise ConfigError(f"rate must be > 0 Hz, got {rate!r}")
    if substeps < 1:
        raise ConfigError(f"substeps must be >= 1, got {substeps!r}")
    if not manoeuvres:
        return []
    dt = 1.0 / rate
    h = dt / substeps
    n_samples = [int(round(m.duration * rate)) + 1 for m in manoeuvres]
    n_steps = max(n_samples) - 1
    n = len(manoeuvres)
    speed = np.array([m.speed for m in manoeuvres], float)
    # Steering on the RK4 half-step grid: index 2k is step k's start, 2k+1 its middle.
    t_half = np.arange(2 * n_steps * substeps + 1) * (h / 2)
    steer_half = np.stack([np.asarray(m.steer(t_half), float) for m in manoeuvres])
    # (grid, n, ...) so that each stage takes a contiguous slice.
    terms = model.steer_terms(steer_half.T)
    field_ = FrictionField([m.friction for m in manoeuvres])

    state, guess = model.initial_state(speed)
    rec_wheel = {name: np.empty((n, n_steps + 1, 4)) for name in WHEEL_SIGNALS}
    rec_vehicle = {name: np.empty((n, n_steps + 1)) for name in VEHICLE_SIGNALS}
    rec_lift = np.zeros((n, n_steps + 1), bool)

    def record(i: int, state: np.ndarray, out, steer: np.ndarray) -> None:
        rec_wheel["alpha"][:, i] = state[:, SLIP]
        rec_wheel["kappa"][:, i] = out.kappa
        rec_wheel["gamma"][:, i] = out.gamma
        rec_wheel["Fz"][:, i] = out.Fz
        rec_wheel["Fx"][:, i] = out.Fx
        rec_wheel["Fy"][:, i] = out.Fy
        rec_wheel["Mz"][:, i] = out.Mz
        rec_wheel["friction"][:, i] = out.friction
        rec_wheel["mu_road"][:, i] = out.mu_road
        rec_vehicle["speed"][:, i] = speed
        rec_vehicle["yaw_rate"][:, i] = state[:, YAW_RATE]
        rec_vehicle["ay"][:, i] = out.ay
        rec_vehicle["steer"][:, i] = steer
        rec_vehicle["Vy"][:, i] = state[:, VY]
        rec_vehicle["roll"][:, i] = state[:, ROLL]
        rec_vehicle["X"][:, i] = state[:, POS_X]
        rec_vehicle["Y"][:, i] = state[:, POS_Y]
        rec_vehicle["heading"][:, i] = state[:, HEADING]
        rec_vehicle["load_residual_front"][:, i] = out.load_residual[:, 0]
        rec_vehicle["load_residual_rear"][:, i] = out.load_residual[:, 1]
        rec_vehicle["drive_residual"][:, i] = out.drive_residual
        rec_lift[:, i] = out.lift_off

    stage = model.stage
    for step in range(n_steps):
        for sub in range(substeps):
            j = 2 * (step * substeps + sub)
            k1, guess, out = stage(state, speed, terms[j], field_, guess)
            if sub == 0:
                record(step, state, out, steer_half[:, j])
            middle = terms[j + 1]
            k2, guess, _ = stage(state + (h / 2) * k1, speed, middle, field_, guess)
            k3, guess, _ = stage(state + (h / 2) * k2, speed, middle, field_, guess)
            k4, guess, _ = stage(state + h * k3, speed, terms[j + 2], field_, guess)
            state = state + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
    _, _, out = stage(state, speed, terms[len(t_half) - 1], field_, guess)
    record(n_steps, state, out, steer_half[:, -1])

    # The labels that the dynamics do not need, from one vectorised tyre evaluation per batch.
    _labels(model, rec_wheel)
    t = np.arange(n_steps + 1) * dt
    return [
        Trajectory(
            t=t[:k].copy(),
            wheel={name: rec_wheel[name][i, :k].copy() for name in WHEEL_SIGNALS},
            vehicle={name: rec_vehicle[name][i, :k].copy() for name in VEHICLE_SIGNALS},
            lift_off=rec_lift[i, :k].copy(),
        )
        for i, k in enumerate(n_samples)
    ]


def _labels(model: TwoTrackModel, rec: dict[str, np.ndarray]) -> None:
    """Fill mu, mu_u and trail, evaluating the tyres again at the recorded inputs (and check Fy)."""
    from ga_nas.datasets.vehicle.tyres import evaluate_wheels

    shape = rec["Fz"].shape
    flat = {k: rec[k].reshape(-1, 4) for k in ("alpha", "Fz", "gamma", "kappa", "friction")}
    out = evaluate_wheels(
        model.tyre, flat["alpha"], flat["Fz"], flat["gamma"], flat["kappa"], flat["friction"], full=True
    )
    for name in ("mu", "mu_u", "trail"):
        rec[name][...] = out[name].reshape(shape)
