"""Settings of the friction estimator: when an estimate is reliable, the moving-average filter.

Both are :class:`~ga_nas.config.StrictModel` s (frozen, unknown keys refused, bounds checked),
so they can sit in a YAML configuration as they are.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from ga_nas.config import StrictModel


class ReliabilitySettings(StrictModel):
    """When an estimate of the friction coefficient counts as reliable, and what replaces it
    where it cannot be computed.

    Which test reads which signal depends on what the estimator gives
    (:mod:`ga_nas.estimator.derive`):

    - finiteness of the raw estimates (alpha, mu and/or mu_u): every estimator;
    - ``min_mu`` / ``max_mu`` on ``mu_hat`` (estimated, or derived from ``mu_u``): every estimator;
    - ``min_abs_mu_u`` on ``|mu_u_hat|`` (estimated, or derived from ``mu``): every estimator;
    - ``min_force_ratio`` on ``|F| / Fz`` and ``min_load`` on ``Fz``: only an estimator that lacks
      ``mu`` or ``mu_u`` and so reads ``F`` and ``Fz`` (measured, or estimated by a first
      network in series).

    A row is **reliable** when every raw estimate is finite and

    - ``|mu_u_hat| >= min_abs_mu_u`` (below it the tyre works almost in adhesion and the
      friction coefficient is not observable; deriving ``mu = |F| / (|mu_u| Fz)`` divides by
      almost zero),
    - ``min_mu <= mu_hat <= max_mu`` (a value outside is not a friction coefficient),

    and, where the estimator derives ``mu`` from ``mu_u`` (or ``mu_u`` from ``mu``) and therefore
    reads the planar force ``|F| = sqrt(Fx^2 + Fy^2)`` (``Fx = 0`` for the ``lateral``
    utilisation or where absent) and the load ``Fz``,

    - ``|F| / Fz >= min_force_ratio`` (no planar force, no information),
    - ``Fz >= min_load`` [N] (a lifted wheel).

    An estimator that gives both ``mu`` and ``mu_u`` (a car's network: six suspension signals
    in, alpha, mu_u and mu out) reads no force at all: its tests use only its own estimates.

    Where ``mu_hat`` is derived (the estimator gives ``mu_u``) and the row is not reliable, or
    where ``mu_hat`` is not finite or outside ``[min_mu, max_mu]``, ``mu_hat`` is replaced by the
    last reliable ``mu_hat`` of the same series, or by ``initial_mu`` before the first one.
    The outputs are therefore always finite.
    """

    min_abs_mu_u: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.05
    min_force_ratio: Annotated[float, Field(ge=0.0, lt=1.0)] = 0.01
    min_load: Annotated[float, Field(gt=0.0)] = 100.0
    min_mu: Annotated[float, Field(gt=0.0)] = 0.02
    max_mu: Annotated[float, Field(gt=0.0, le=10.0)] = 2.5
    initial_mu: Annotated[float, Field(gt=0.0)] = 1.0

    @model_validator(mode="after")
    def _ordered(self) -> ReliabilitySettings:
        if not self.min_mu < self.max_mu:
            raise ValueError(f"min_mu ({self.min_mu}) must be below max_mu ({self.max_mu})")
        if not self.min_mu <= self.initial_mu <= self.max_mu:
            raise ValueError(
                f"initial_mu ({self.initial_mu}) must lie in [min_mu, max_mu] = [{self.min_mu}, {self.max_mu}]"
            )
        return self


class FilterSettings(StrictModel):
    """The weighted moving-average filter of Pasterkamp (1997) Sec. 5.4.4.

    A buffer keeps the last ``length`` *accepted* friction estimates; the filtered value is
    their average weighted by ``|mu_u_hat|``. A sample is accepted when it is reliable and
    ``|mu_u_hat| > threshold`` (strictly), otherwise the buffer -- and the filtered value --
    stay as they are ("it is probably better to keep a reliable old estimate than replace it
    by an unreliable new estimate"). Before anything is accepted the filtered value is
    ``initial`` (1.0: the start value; the buffer starts empty, so the first accepted estimate
    replaces it at once).

    The defaults (``length`` 20, ``threshold`` 0.3, the thesis's) are on the accuracy-lag front
    of the thesis manoeuvres' training set (``bench/filter_sweep.py``; docs/thesis_comparison.md,
    "The filter's lag"); ``ga-nas evaluate`` reports the lag per change of surface.
    """

    length: Annotated[int, Field(ge=1, le=100_000)] = 20
    threshold: Annotated[float, Field(ge=0.0, lt=1.5)] = 0.3
    initial: Annotated[float, Field(gt=0.0, le=10.0)] = 1.0


class LookupSettings(StrictModel):
    """How the look-up table of Pasterkamp (1997) Sec. 4.2 is filled from a tyre model.

    The table maps ``(Fy, Mz)`` at the nominal load and zero camber to ``(alpha, mu)``. Inputs
    ``(alpha, friction)`` -- ``n_random`` random pairs (uniform) and a regular
    ``grid_alpha x grid_friction`` grid, ``|alpha| <= alpha_max``, ``friction`` in
    ``[friction_min, friction_max]`` (the model's friction level: the LMUY factor of a Magic
    Formula, ``mu`` of a brush model) -- are evaluated, and each output lands on the nearest
    node of a regular ``n_fy x n_mz`` grid spanning the outputs; a node holds the mean of its
    samples. Empty nodes with at least ``gap_min_neighbours`` of 8 neighbours filled are filled
    with their neighbours' mean, ``gap_sweeps`` times (gaps inside the reachable region); what
    stays empty is outside the table's domain (a look-up there is not reliable).

    ``nominal_load`` [N]: default the FNOMIN of a Magic Formula file, else 4000 N.
    ``load_range``: the loads (as multiples of the nominal load, within the .tir file's load
    range) at which the similarity method's stiffnesses are tabulated (``load_points`` of
    them); a measurement outside is clamped and flagged. ``camber``: use the camber angle ``gamma`` (a column of the data) in
    the similarity method; otherwise camber is taken as zero. ``seed``: of the random inputs.
    """

    nominal_load: Annotated[float | None, Field(gt=0.0)] = None
    alpha_max: Annotated[float, Field(gt=0.0, le=0.9)] = 0.2618  # 15 deg, as the thesis
    friction_min: Annotated[float, Field(gt=0.0)] = 0.05
    friction_max: Annotated[float, Field(gt=0.0, le=5.0)] = 1.2
    n_random: Annotated[int, Field(ge=0, le=10_000_000)] = 200_000
    grid_alpha: Annotated[int, Field(ge=2, le=10_000)] = 121
    grid_friction: Annotated[int, Field(ge=2, le=10_000)] = 56
    n_fy: Annotated[int, Field(ge=3, le=4000)] = 121
    n_mz: Annotated[int, Field(ge=3, le=4000)] = 121
    gap_sweeps: Annotated[int, Field(ge=0, le=100)] = 3
    gap_min_neighbours: Annotated[int, Field(ge=1, le=8)] = 3
    load_range: tuple[Annotated[float, Field(gt=0.0)], Annotated[float, Field(gt=0.0)]] = (0.25, 2.5)
    load_points: Annotated[int, Field(ge=2, le=1000)] = 46
    camber: bool = False
    seed: Annotated[int, Field(ge=0)] = 0

    @model_validator(mode="after")
    def _ranges(self) -> LookupSettings:
        if not self.friction_min < self.friction_max:
            raise ValueError(f"friction_min ({self.friction_min}) must be below friction_max ({self.friction_max})")
        lo, hi = self.load_range
        if not lo < 1.0 < hi:
            raise ValueError(f"load_range ({lo}, {hi}) must contain 1 (the nominal load) strictly inside")
        return self


__all__ = ["FilterSettings", "LookupSettings", "ReliabilitySettings"]
