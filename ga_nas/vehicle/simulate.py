"""Fixed-step RK4 simulation of a batch of manoeuvres with the two-track model.

All manoeuvres of a batch are integrated together (arrays of shape (n, ...)): the cost of a
step is dominated by numpy's per-call overhead on the small per-wheel arrays, so ten
manoeuvres cost hardly more than one. A shorter manoeuvre is simply cut from the longer
common run (a manoeuvre's result never depends on the others of its batch: each row of the
arrays is integrated independently).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ga_nas.errors import ConfigError
from ga_nas.vehicle.friction import CompiledFriction, FrictionField
from ga_nas.vehicle.model import (
    HEADING,
    POS_X,
    POS_Y,
    ROLL,
    ROLL_RATE,
    SLIP,
    VY,
    YAW_RATE,
    TwoTrackModel,
)

#: Per-wheel time series of a :class:`Trajectory`, each of shape (n_samples, 4).
WHEEL_SERIES: tuple[str, ...] = (
    "alpha", "kappa", "gamma", "Fz", "Fx", "Fy", "Mz", "mu", "mu_u", "trail", "friction", "mu_road",
)
#: Vehicle time series of a :class:`Trajectory`, each of shape (n_samples,): speed [m/s], yaw_rate
#: [rad/s], ay [m/s^2], steer [rad], Vy [m/s] (at the origin), roll [rad], roll_rate [rad/s],
#: yaw_acceleration [rad/s^2], X, Y [m] and heading [rad] (earth axes), and the residuals of
#: the load transfer (front, rear) and of the drive force [N] left by the fixed-point passes.
VEHICLE_SERIES: tuple[str, ...] = (
    "speed", "yaw_rate", "ay", "steer", "Vy", "roll", "roll_rate", "yaw_acceleration", "X", "Y", "heading",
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

    ``wheel[name]`` is (n_samples, 4) in wheel order FL, FR, RL, RR (see :data:`WHEEL_SERIES`),
    ``vehicle[name]`` is (n_samples,) (see :data:`VEHICLE_SERIES`). Wheel quantities are in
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
    A step too long for RK4 on the tyre relaxation (time constant l_rel / V) is refused with
    the rate it would take (:class:`ConfigError`). Tyre inputs a Magic Formula had to clip to
    its file's ranges are summed up in one :class:`~ga_nas.tyres.TyreRangeWarning`.
    """
    if not rate > 0:
        raise ConfigError(f"rate must be > 0 Hz, got {rate!r}")
    if substeps < 1:
        raise ConfigError(f"substeps must be >= 1, got {substeps!r}")
    if not manoeuvres:
        return []
    dt = 1.0 / rate
    h = dt / substeps
    _check_step(model, manoeuvres, h, rate, substeps)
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
    record = _Recorder(n, n_steps, speed)
    stage = model.stage
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # The start need not be an equilibrium of the algebraic unknowns (tyre offsets on a
        # mu-split road pull to one side): converge them before the first step.
        for _ in range(SETTLE_PASSES):
            _, guess, _ = stage(state, speed, terms[0], field_, guess)
        _integrate(stage, state, guess, speed, terms, field_, steer_half, record, n_steps, substeps, h)
        # The labels that the dynamics do not need, from one vectorised tyre evaluation per batch.
        _labels(model, record.wheel)
    _summarise_warnings(caught)
    return record.trajectories(np.arange(n_steps + 1) * dt, n_samples)


class _Recorder:
    """The samples of a batch of manoeuvres: ``record(i, state, out, steer)`` keeps sample ``i``
    (arrays (n, samples, 4) per wheel series, (n, samples) per vehicle series)."""

    def __init__(self, n: int, n_steps: int, speed: np.ndarray) -> None:
        self.speed = speed
        self.wheel = {name: np.empty((n, n_steps + 1, 4)) for name in WHEEL_SERIES}
        self.vehicle = {name: np.empty((n, n_steps + 1)) for name in VEHICLE_SERIES}
        self.lift = np.zeros((n, n_steps + 1), bool)

    def __call__(self, i: int, state: np.ndarray, out, steer: np.ndarray) -> None:
        rec_wheel, rec_vehicle = self.wheel, self.vehicle
        rec_wheel["alpha"][:, i] = state[:, SLIP]
        rec_wheel["kappa"][:, i] = out.kappa
        rec_wheel["gamma"][:, i] = out.gamma
        rec_wheel["Fz"][:, i] = out.Fz
        rec_wheel["Fx"][:, i] = out.Fx
        rec_wheel["Fy"][:, i] = out.Fy
        rec_wheel["Mz"][:, i] = out.Mz
        rec_wheel["friction"][:, i] = out.friction
        rec_wheel["mu_road"][:, i] = out.mu_road
        rec_vehicle["speed"][:, i] = self.speed
        rec_vehicle["yaw_rate"][:, i] = state[:, YAW_RATE]
        rec_vehicle["ay"][:, i] = out.ay
        rec_vehicle["steer"][:, i] = steer
        rec_vehicle["Vy"][:, i] = state[:, VY]
        rec_vehicle["roll"][:, i] = state[:, ROLL]
        rec_vehicle["roll_rate"][:, i] = state[:, ROLL_RATE]
        rec_vehicle["yaw_acceleration"][:, i] = out.yaw_acceleration
        rec_vehicle["X"][:, i] = state[:, POS_X]
        rec_vehicle["Y"][:, i] = state[:, POS_Y]
        rec_vehicle["heading"][:, i] = state[:, HEADING]
        rec_vehicle["load_residual_front"][:, i] = out.load_residual[:, 0]
        rec_vehicle["load_residual_rear"][:, i] = out.load_residual[:, 1]
        rec_vehicle["drive_residual"][:, i] = out.drive_residual
        self.lift[:, i] = out.lift_off

    def trajectories(self, t: np.ndarray, n_samples: Sequence[int]) -> list[Trajectory]:
        """One trajectory per manoeuvre, the first ``n_samples[i]`` samples of manoeuvre ``i``."""
        return [
            Trajectory(
                t=t[:k].copy(),
                wheel={name: self.wheel[name][i, :k].copy() for name in WHEEL_SERIES},
                vehicle={name: self.vehicle[name][i, :k].copy() for name in VEHICLE_SERIES},
                lift_off=self.lift[i, :k].copy(),
            )
            for i, k in enumerate(n_samples)
        ]


def _integrate(stage, state, guess, speed, terms, field_, steer_half, record, n_steps, substeps, h) -> None:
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
    last = steer_half.shape[1] - 1
    _, _, out = stage(state, speed, terms[last], field_, guess)
    record(n_steps, state, out, steer_half[:, last])


#: Fixed-point passes on the loads and drive slip at the initial state.
SETTLE_PASSES = 10
#: RK4 is stable on dx/dt = -x / tau for h / tau below 2.78; keep a margin.
RK4_STABLE_STEP = 2.5


def _check_step(model: TwoTrackModel, manoeuvres: Sequence[ManoeuvreInput], h: float, rate: float, substeps: int) -> None:
    """Refuse a step too long for the tyre relaxation (time constant l_rel / V, Eq. 5.7): RK4 would
    blow up. The shortest l_rel counted is that of a wheel unloaded to a fifth of its static load."""
    fastest = max(m.speed for m in manoeuvres)
    shortest = float(model.relaxation_length(np.array([0.2 * model.Fz_static.min()]))[0])
    limit = RK4_STABLE_STEP * shortest / fastest
    if h > limit:
        need = int(np.ceil(1.0 / (limit * rate)))
        raise ConfigError(
            f"rate {rate:g} Hz with substeps {substeps}: an RK4 step of {h:g} s is too long for the tyre "
            f"relaxation at {fastest:g} m/s (time constant down to {shortest / fastest:.3g} s); the step must "
            f"be below {limit:.3g} s: raise the rate to {1.0 / limit:.0f} Hz or substeps to {need}"
        )


def _summarise_warnings(caught: list[warnings.WarningMessage]) -> None:
    """One warning for the tyre's clipped inputs (a Magic Formula warns per call); others re-issued."""
    from ga_nas.tyres import TyreRangeWarning

    clipped = [w for w in caught if issubclass(w.category, TyreRangeWarning)]
    for w in caught:
        if not issubclass(w.category, TyreRangeWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if clipped:
        warnings.warn(
            f"{len(clipped)} tyre evaluations during the simulation had inputs outside the tyre file's ranges "
            f"and were clipped; the first: {clipped[0].message}",
            TyreRangeWarning,
            stacklevel=3,
        )


def _labels(model: TwoTrackModel, rec: dict[str, np.ndarray]) -> None:
    """Fill mu, mu_u and trail, evaluating the tyres again at the recorded inputs (and check Fy)."""
    from ga_nas.vehicle.tyres import evaluate_wheels

    shape = rec["Fz"].shape
    flat = {k: rec[k].reshape(-1, 4) for k in ("alpha", "Fz", "gamma", "kappa", "friction")}
    out = evaluate_wheels(
        model.tyre, flat["alpha"], flat["Fz"], flat["gamma"], flat["kappa"], flat["friction"], full=True
    )
    for name in ("mu", "mu_u", "trail"):
        rec[name][...] = out[name].reshape(shape)
