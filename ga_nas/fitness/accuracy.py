"""Validation-accuracy measures for Eq. 4.14 (``acc``), from per-output RMSE and target spread.

Every measure takes the same two arrays, shape ``(n_outputs,)`` (or scalars for one output):

- ``rmse``: root-mean-square error of the network on the **validation** set, per output;
- ``target_std``: standard deviation of the validation targets, per output, with ``ddof=0``
  (the population form, ``sqrt(mean((y - mean(y))**2))``),

in the same units for each output (physical or scaled: the ratio ``rmse / target_std`` is
invariant under an affine scaling of the output, so a trainer may report either). The test set
never enters a measure: the runner records test figures beside the fitness, and selection sees
only the fitness.

The measures (all in ``[0, 1]``, 1 is a perfect fit, larger is better):

- ``inverse_nrmse`` (default): ``1 / (1 + NRMSE)``, ``NRMSE = mean_j(rmse_j / target_std_j)``.
- ``inverse_mse``: ``1 / (1 + mean_j(NRMSE_j**2))``: the inverse of one plus the mean squared
  error of the *standardised* outputs (each target divided by its standard deviation), which
  is the MSE the outputs would have if every target had unit variance.
- ``r2``: ``max(0, mean_j R2_j)`` with ``R2_j = 1 - rmse_j**2 / target_std_j**2``, the
  coefficient of determination on the validation set. It is floored at 0 (a network worse than
  predicting the mean scores the same as the mean) so that the fitness stays non-negative, as
  roulette selection needs, and so that the complexity bonus of Eq. 4.14 always rewards
  smaller networks.

A non-finite RMSE (a diverged training run: NaN or inf) scores 0, the worst value: a NaN would
make every fitness comparison false and corrupt the selection.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from ga_nas.errors import DataError

AccuracyMeasure = Literal["inverse_nrmse", "inverse_mse", "r2"]


def _check(rmse: ArrayLike, target_std: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    rmse_arr = np.atleast_1d(np.asarray(rmse, dtype=float))
    std_arr = np.atleast_1d(np.asarray(target_std, dtype=float))
    if rmse_arr.ndim != 1 or rmse_arr.shape != std_arr.shape or rmse_arr.size == 0:
        raise ValueError(
            f"rmse and target_std must be equal-length 1-D arrays (one value per output), "
            f"got shapes {rmse_arr.shape} and {std_arr.shape}"
        )
    if np.any(rmse_arr < 0):
        raise ValueError(f"rmse must be >= 0, got {rmse_arr.tolist()}")
    bad = [j for j, s in enumerate(std_arr) if not (np.isfinite(s) and s > 0)]
    if bad:
        raise DataError(
            f"validation target of output {bad[0]} has standard deviation {float(std_arr[bad[0]])!r}; "
            "a normalised error needs a finite spread > 0 (is the validation target constant?)"
        )
    # A diverged network: an infinite error scores 0 in every measure below.
    return np.where(np.isnan(rmse_arr), np.inf, rmse_arr), std_arr


def nrmse(rmse: ArrayLike, target_std: ArrayLike) -> np.ndarray:
    """Per-output normalised RMSE, ``rmse / target_std`` (inf for a diverged output), shape ``(n_outputs,)``."""
    rmse_arr, std_arr = _check(rmse, target_std)
    return rmse_arr / std_arr


def inverse_nrmse(rmse: ArrayLike, target_std: ArrayLike) -> float:
    """``1 / (1 + mean NRMSE)``; 1 for a perfect fit, 0.5 when the error equals the target's spread."""
    return float(1.0 / (1.0 + np.mean(nrmse(rmse, target_std))))


def inverse_mse(rmse: ArrayLike, target_std: ArrayLike) -> float:
    """``1 / (1 + mean NRMSE**2)``: the inverse of one plus the MSE of the standardised outputs."""
    return float(1.0 / (1.0 + np.mean(nrmse(rmse, target_std) ** 2)))


def r2(rmse: ArrayLike, target_std: ArrayLike) -> float:
    """``max(0, mean_j (1 - rmse_j**2 / target_std_j**2))``: validation R2, floored at 0."""
    r2_per_output = 1.0 - nrmse(rmse, target_std) ** 2
    return float(max(0.0, np.mean(r2_per_output)))


ACCURACY_MEASURES: dict[str, Callable[[ArrayLike, ArrayLike], float]] = {
    "inverse_nrmse": inverse_nrmse,
    "inverse_mse": inverse_mse,
    "r2": r2,
}


def accuracy(measure: str, rmse: ArrayLike, target_std: ArrayLike) -> float:
    """The accuracy ``measure`` (``fitness.accuracy`` of the config) of a validation result."""
    try:
        fn = ACCURACY_MEASURES[measure]
    except KeyError:
        raise ValueError(
            f"unknown accuracy measure {measure!r}; allowed: {', '.join(ACCURACY_MEASURES)}"
        ) from None
    return fn(rmse, target_std)
