"""Sampling designs: the operating points at which a tyre model is evaluated.

Three designs (``ga_nas.config.dataset``):

- **random** - ``n`` points, each variable drawn independently from its distribution;
- **grid** - every combination of the given values, once;
- **sweep** - quasi-static slip-angle sweeps (Pasterkamp Sec. 5.3.1): ``alpha`` from ``min`` to
  ``max`` (and back) at every combination of friction, load, camber and slip.

Operating variables: ``alpha`` [rad], ``kappa`` [-], ``gamma`` [rad], ``Fz`` [N], ``friction`` [-].
Grids and sweeps are deterministic; random draws use one stream per variable below the part's
seed, so changing the distribution of one variable leaves the draws of the others unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ga_nas.config.dataset import GridPart, PartBase, RandomPart, SweepPart
from ga_nas.config.distributions import OPERATING_VARIABLES, Distribution, Values
from ga_nas.streams import generator


@dataclass(frozen=True, eq=False)
class OperatingPoints:
    """``n`` operating points: float64 arrays of shape ``(n,)``.

    ``alpha`` [rad], ``kappa`` [-], ``gamma`` [rad], ``Fz`` [N], ``friction`` [-].
    """

    alpha: np.ndarray
    kappa: np.ndarray
    gamma: np.ndarray
    Fz: np.ndarray
    friction: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.alpha)
        for name in OPERATING_VARIABLES:
            arr = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            if arr.shape != (n,):
                raise ValueError(f"operating point array {name!r} has shape {arr.shape}; expected ({n},)")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def __len__(self) -> int:
        return len(self.alpha)

    def as_dict(self) -> dict[str, np.ndarray]:
        """``{variable: array}`` in the order of ``OPERATING_VARIABLES``."""
        return {name: getattr(self, name) for name in OPERATING_VARIABLES}


# --------------------------------------------------------------------------- primitives


def draw(distribution: Distribution, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` values from ``distribution`` (float64, shape ``(n,)``).

    Uniform and log-uniform draws lie in ``(min, max]``: ``min`` itself is never drawn.
    A truncated normal redraws the values that fall outside ``[min, max]``.
    """
    d = distribution
    if d.constant is not None:
        return np.full(n, d.constant, dtype=np.float64)
    if d.uniform is not None:
        low, high = d.uniform
        # high - (high - low) * U with U in [0, 1) lies in (low, high]; the floor guards the
        # rounding of intervals only a few ulps wide.
        return np.maximum(high - (high - low) * rng.random(n), np.nextafter(low, np.inf))
    if d.loguniform is not None:
        log_low, log_high = np.log(d.loguniform[0]), np.log(d.loguniform[1])
        values = np.exp(log_high - (log_high - log_low) * rng.random(n))
        # exp(log(x)) may miss x by an ulp; keep the documented interval exact.
        return np.clip(values, np.nextafter(d.loguniform[0], np.inf), d.loguniform[1])
    if d.choice is not None:
        return rng.choice(np.asarray(d.choice, dtype=np.float64), size=n)
    assert d.normal is not None
    return _truncated_normal(d.normal.mean, d.normal.std, d.normal.min, d.normal.max, n, rng)


def _truncated_normal(
    mean: float, std: float, low: float | None, high: float | None, n: int, rng: np.random.Generator
) -> np.ndarray:
    values = rng.normal(mean, std, n)
    low_ = -np.inf if low is None else low
    high_ = np.inf if high is None else high
    outside = (values < low_) | (values > high_)
    # The spec guarantees at least 1e-3 of the mass inside, so this ends (in ~log n rounds
    # for ordinary truncations).
    while outside.any():
        values[outside] = rng.normal(mean, std, int(outside.sum()))
        outside = (values < low_) | (values > high_)
    return values


def axis_values(values: Values) -> np.ndarray:
    """The values of one grid axis, in the order given (float64, shape ``(len(values),)``)."""
    if values.values is not None:
        return np.asarray(values.values, dtype=np.float64)
    assert values.linspace is not None
    low, high, n = values.linspace
    return np.linspace(low, high, n)


def sweep_angles(low: float, high: float, n: int, direction: str) -> np.ndarray:
    """Slip angles [rad] of one quasi-static sweep: ``n`` evenly spaced values from ``low`` to
    ``high`` (both included) and, for ``there_and_back``, back to ``low`` (``2 n - 1`` values)."""
    leg = np.linspace(low, high, n)
    if direction == "one_way":
        return leg
    if direction == "there_and_back":
        return np.concatenate([leg, leg[-2::-1]])
    raise ValueError(f"direction must be one_way or there_and_back; got {direction!r}")


def _full_grid(axes: dict[str, np.ndarray]) -> OperatingPoints:
    """Every combination, ``friction`` slowest, then ``Fz``, ``gamma``, ``kappa``, ``alpha`` fastest."""
    order = ("friction", "Fz", "gamma", "kappa", "alpha")
    mesh = np.meshgrid(*(axes[name] for name in order), indexing="ij")
    return OperatingPoints(**{name: m.ravel() for name, m in zip(order, mesh, strict=True)})


# --------------------------------------------------------------------------- designs


def random_points(part: RandomPart, seed: np.random.SeedSequence) -> OperatingPoints:
    """``part.n`` random points; variable ``v`` draws from the stream ``derive(seed, v)``."""
    columns = {
        name: draw(getattr(part, name), part.n, generator(seed, name))
        for name in OPERATING_VARIABLES
    }
    return OperatingPoints(**columns)


def grid_points(part: GridPart, seed: np.random.SeedSequence | None = None) -> OperatingPoints:
    """The full grid of ``part`` (``seed`` is not used: a grid is deterministic)."""
    return _full_grid({name: axis_values(getattr(part, name)) for name in OPERATING_VARIABLES})


def sweep_points(part: SweepPart, seed: np.random.SeedSequence | None = None) -> OperatingPoints:
    """The sweeps of ``part``, one after the other (``seed`` is not used)."""
    axes = {name: axis_values(getattr(part, name)) for name in ("friction", "Fz", "gamma", "kappa")}
    axes["alpha"] = sweep_angles(part.alpha[0], part.alpha[1], part.n, part.direction)
    points = _full_grid(axes)
    if part.load_variation:
        m = part.points_per_sweep
        phase = np.sin(2.0 * np.pi * part.load_cycles * np.arange(m) / m)
        factor = 1.0 + part.load_variation * np.tile(phase, part.n_sweeps)
        points = OperatingPoints(**{**{n: getattr(points, n) for n in OPERATING_VARIABLES}, "Fz": points.Fz * factor})
    return points


#: Design kind -> function(part, seed) -> OperatingPoints.
POINT_DESIGNS: dict[str, Callable[..., OperatingPoints]] = {
    "random": random_points,
    "grid": grid_points,
    "sweep": sweep_points,
}


def operating_points(part: PartBase, seed: np.random.SeedSequence) -> OperatingPoints:
    """The operating points of a tyre design part (random, grid or sweep)."""
    kind = getattr(part, "kind", None)
    if kind not in POINT_DESIGNS:
        raise ValueError(f"part kind {kind!r} has no operating-point design; known: {', '.join(POINT_DESIGNS)}")
    points = POINT_DESIGNS[kind](part, seed)
    assert len(points) == part.n_rows
    return points


__all__ = [
    "POINT_DESIGNS",
    "OperatingPoints",
    "axis_values",
    "draw",
    "grid_points",
    "operating_points",
    "random_points",
    "sweep_angles",
    "sweep_points",
]
