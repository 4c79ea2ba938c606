"""Measurement noise and bias on the measured signals of a dataset.

Only the columns named in the spec are touched: labels such as ``mu``, ``mu_u`` or ``alpha``
stay clean unless they are named too. For each named column::

    measured = clean + N(0, std^2) + bias

with ``std`` and ``bias`` in the column's unit or, with ``relative: true``, as fractions of the
column's range (max - min of its clean values over the whole dataset, so every part of a
dataset sees the same sensor). Column ``c`` draws its noise from the stream
``derive(seed, c)``: adding noise on another column leaves this column's noise unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ga_nas.columns import LABEL_COLUMNS, unit_of
from ga_nas.config.dataset import Bias, GaussianNoise
from ga_nas.errors import ConfigError
from ga_nas.streams import generator


@dataclass(frozen=True)
class AppliedError:
    """What was added to one column, in the column's unit: noise ``std`` and ``bias``."""

    column: str
    std: float
    bias: float
    unit: str

    def as_dict(self) -> dict[str, float | str]:
        return {"std": self.std, "bias": self.bias, "unit": self.unit}


def resolve_measurement_errors(
    frame: pd.DataFrame,
    noise: Mapping[str, GaussianNoise],
    bias: Mapping[str, Bias],
    *,
    source: str = "spec",
) -> dict[str, AppliedError]:
    """The absolute noise std and bias per named column of ``frame`` (the clean data).

    Raises :class:`ConfigError` (prefixed with ``source``) for a column that ``frame`` lacks, a
    label column, or a relative setting on a column whose values do not vary.
    """
    resolved: dict[str, AppliedError] = {}
    for column in sorted(set(noise) | set(bias)):
        keys = [f"{section}.{column}" for section, table in (("noise", noise), ("bias", bias)) if column in table]
        where = f"{source}: {' and '.join(keys)}"
        if column not in frame.columns:
            available = ", ".join(c for c in frame.columns if c not in LABEL_COLUMNS)
            raise ConfigError(f"{where}: the dataset has no column {column!r}; its measured columns are {available}")
        values = frame[column]
        if column in LABEL_COLUMNS or not pd.api.types.is_float_dtype(values):
            raise ConfigError(f"{where}: column {column!r} holds labels, not a measured signal")
        span = float(values.max() - values.min())
        std = offset = 0.0
        if column in noise:
            std = _absolute(noise[column].std, noise[column].relative, span, f"{source}: noise.{column}", values)
        if column in bias:
            offset = _absolute(bias[column].value, bias[column].relative, span, f"{source}: bias.{column}", values)
        resolved[column] = AppliedError(column, std, offset, unit_of(column))
    return resolved


def _absolute(value: float, relative: bool, span: float, where: str, values: pd.Series) -> float:
    if not relative:
        return float(value)
    if span == 0.0:
        raise ConfigError(
            f"{where}: relative to the range of {values.name!r}, but its values do not vary "
            f"(all {float(values.iloc[0]):g}); give an absolute value instead"
        )
    return float(value) * span


def apply_measurement_errors(
    frame: pd.DataFrame,
    errors: Mapping[str, AppliedError],
    seed: int | np.random.SeedSequence,
) -> pd.DataFrame:
    """A copy of ``frame`` with noise and bias added to the columns of ``errors``.

    ``errors`` comes from :func:`resolve_measurement_errors`; the noise of column ``c`` is drawn
    from ``derive(seed, c)``, so the result depends only on the seed and the data.
    """
    out = frame.copy()
    n = len(frame)
    for column, error in errors.items():
        values = frame[column].to_numpy(dtype=np.float64, copy=True)
        if error.std > 0:
            values += generator(seed, column).normal(0.0, error.std, n)
        if error.bias != 0:
            values += error.bias
        out[column] = values
    return out


__all__ = ["AppliedError", "apply_measurement_errors", "resolve_measurement_errors"]
