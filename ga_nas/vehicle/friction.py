"""Road friction maps: the road's mu at any point (X, Y) of the ground plane (earth axes).

Every map of a spec (uniform, lanes across the road, segments along it, rectangular
patches) compiles to one form: a base mu and an ordered list of rectangles, a later one
covering an earlier one. At an edge mu changes linearly over ``transition`` metres (about a
contact-patch length by default), so a tyre crossing onto another surface sees a short ramp
rather than a jump. :class:`FrictionField` evaluates the maps of a batch of manoeuvres at all
four wheels' contact points at once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ga_nas.config.vehicle import (
    FrictionMap,
    LaneFriction,
    PatchFriction,
    SegmentFriction,
    UniformFriction,
)

_FAR = np.inf


@dataclass(frozen=True)
class CompiledFriction:
    """``base`` mu, and ``rects``: rows (X_min, X_max, Y_min, Y_max, mu, transition) applied in order."""

    base: float
    rects: tuple[tuple[float, float, float, float, float, float], ...] = ()

    @property
    def levels(self) -> tuple[float, ...]:
        """The distinct mu values of the map, in increasing order."""
        return tuple(sorted({self.base, *(r[4] for r in self.rects)}))

    def __call__(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """mu at earth-axis points (X, Y) [m], any matching shapes."""
        return FrictionField([self])(np.asarray(X, float)[None, ...], np.asarray(Y, float)[None, ...])[0]


def compile_friction(spec: FrictionMap) -> CompiledFriction:
    """The compiled form of one friction map spec."""
    if isinstance(spec, UniformFriction):
        return CompiledFriction(float(spec.mu))
    if isinstance(spec, LaneFriction | SegmentFriction):
        # Band k covers everything beyond boundary k-1; later bands cover earlier ones.
        rects = []
        for edge, mu in zip(spec.boundaries, spec.mu[1:], strict=True):
            if isinstance(spec, LaneFriction):
                rects.append((-_FAR, _FAR, float(edge), _FAR, float(mu), float(spec.transition)))
            else:
                rects.append((float(edge), _FAR, -_FAR, _FAR, float(mu), float(spec.transition)))
        return CompiledFriction(float(spec.mu[0]), tuple(rects))
    if isinstance(spec, PatchFriction):
        rects = [
            (float(p.x[0]), float(p.x[1]), float(p.y[0]), float(p.y[1]), float(p.mu), float(spec.transition))
            for p in spec.patches
        ]
        return CompiledFriction(float(spec.base), tuple(rects))
    raise TypeError(f"not a friction map: {spec!r}")  # pragma: no cover - the spec union is closed


def _inside(coord: np.ndarray, low: np.ndarray, high: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Weight in [0, 1] of being inside [low, high], ramping linearly over ``width`` at each edge."""
    hard = ((coord >= low) & (coord < high)).astype(float)
    safe = np.where(width > 0, width, 1.0)
    with np.errstate(invalid="ignore"):
        ramp_low = np.clip((coord - low) / safe + 0.5, 0.0, 1.0)
        ramp_high = np.clip((high - coord) / safe + 0.5, 0.0, 1.0)
    return np.where(width > 0, ramp_low * ramp_high, hard)


class FrictionField:
    """The friction maps of a batch of manoeuvres, evaluated together.

    ``field(X, Y)`` takes contact points of shape (n_manoeuvres, ...) and returns mu of the
    same shape; row i is evaluated on map i.
    """

    def __init__(self, maps: Sequence[CompiledFriction]):
        n = len(maps)
        n_rects = max((len(m.rects) for m in maps), default=0)
        self.base = np.array([m.base for m in maps], float)
        # Padding rectangles lie beyond the road (X_min = +inf) and never apply.
        rects = np.tile(np.array([_FAR, _FAR, -_FAR, _FAR, 1.0, 0.0]), (n, n_rects, 1))
        for i, m in enumerate(maps):
            if m.rects:
                rects[i, : len(m.rects)] = np.array(m.rects, float)
        self.rects = rects
        self.uniform = n_rects == 0
        #: mu at all four wheels, (n, 4), when every map is uniform.
        self.base_per_wheel = np.repeat(self.base[:, None], 4, axis=1)

    def __call__(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        extra = (1,) * (X.ndim - 1)
        mu = np.broadcast_to(self.base.reshape(-1, *extra), X.shape).copy()
        if self.uniform:
            return mu
        for k in range(self.rects.shape[1]):
            r = self.rects[:, k, :].reshape(-1, *extra, 6)
            x0, x1, y0, y1, level, width = (r[..., j] for j in range(6))
            weight = _inside(X, x0, x1, width) * _inside(Y, y0, y1, width)
            mu += weight * (level - mu)
        return mu
