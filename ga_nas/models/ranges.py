"""Inputs far outside the range a network was trained on: one warning per column, results unchanged.

A network's input scaling holds the statistics of its training split (``minmax``: each
column's min and max; ``standard``: its mean and std), so the network knows the range it was
trained on. An MLP's output beyond that range is an extrapolation, and far beyond it (a signal
in the wrong unit, another column under the same name) it is usually meaningless, yet finite.
``ga-nas predict``, ``evaluate`` and ``estimate`` (and :func:`ga_nas.prediction.predict_frame`,
:meth:`ga_nas.estimator.FrictionEstimator.predict`) therefore warn, one
:class:`InputRangeWarning` per such column, naming the column, its range in the data and the
training range. "Far" is:

- ``minmax``: a value below ``min - FAR_OUTSIDE (max - min)`` or above ``max + FAR_OUTSIDE (max - min)``;
- ``standard``: a value more than :data:`FAR_OUTSIDE_STD` standard deviations from the mean.

A constant input column (``max == min``) scales to 0 whatever its value and is not checked.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from ga_nas.errors import GaNasWarning

#: How far beyond a minmax training range a value must lie, as a share of the range's width.
FAR_OUTSIDE = 0.5
#: How many standard deviations from the training mean a value must lie (standard scaling).
FAR_OUTSIDE_STD = 5.0


class InputRangeWarning(GaNasWarning):
    """A column of the data lies far outside the range the network was trained on."""


def outside_training_range(network: Any, x: np.ndarray, names: Sequence[str] | None = None) -> list[str]:
    """One message per input column of ``x`` (``(n, n_inputs)``, the network's input order)
    with values far outside the training range (see the module docstring); empty if none."""
    scaler = network.input_scaler
    names = tuple(names if names is not None else network.architecture.inputs)
    x = np.asarray(x, dtype=np.float64).reshape(len(x), -1)
    out = []
    for j, name in enumerate(names):
        column = x[:, j]
        column = column[np.isfinite(column)]
        if scaler.constant[j] or column.size == 0:
            continue
        first, second = float(scaler.first[j]), float(scaler.second[j])
        if scaler.kind == "minmax":
            pad = FAR_OUTSIDE * (second - first)
            low, high, trained = first - pad, second + pad, f"[{first:.6g}, {second:.6g}]"
        else:
            low, high = first - FAR_OUTSIDE_STD * second, first + FAR_OUTSIDE_STD * second
            trained = f"mean {first:.6g}, std {second:.6g}"
        far = int(np.count_nonzero((column < low) | (column > high)))
        if far:
            out.append(
                f"column {name!r} spans [{column.min():.6g}, {column.max():.6g}], far outside the range the model "
                f"was trained on ({trained}; {far} of {column.size} rows); its outputs there are extrapolations"
            )
    return out


def warn_outside_training_range(network: Any, x: np.ndarray, data_name: str, names: Sequence[str] | None = None) -> None:
    """Warn (:class:`InputRangeWarning`) once per column :func:`outside_training_range` names."""
    for message in outside_training_range(network, x, names):
        warnings.warn(f"{data_name}: {message}", InputRangeWarning, stacklevel=3)


__all__ = ["FAR_OUTSIDE", "FAR_OUTSIDE_STD", "InputRangeWarning", "outside_training_range", "warn_outside_training_range"]
