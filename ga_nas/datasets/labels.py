"""Inexact friction labels, as a car has them (a dataset spec's ``labels`` section).

The thesis's car knew the road's friction only roughly: "approximately 0.4 and 0.8 ... only
approximate values can be given" (Pasterkamp Sec. 5.4.5). For each label column named in
``labels`` (:class:`ga_nas.config.dataset.LabelError`; ``mu``, ``mu_u``)::

    measured = exact + offset[group] + N(0, std^2)

with ``offset[group]`` drawn uniformly from [-offset, +offset] once per group of rows (``per:
surface``: each road friction level; ``per: manoeuvre``: each manoeuvre) and the noise once per
row. The column keeps its name and holds the measured label (what a network is trained and
scored against by default); the exact value moves to ``<label>_exact`` (:func:`exact_name`),
just before ``split``, so that evaluation can score against either (:func:`with_labels`).

Streams (:mod:`ga_nas.streams`): the offset of group ``g`` of label ``c`` from
``derive(seed, LABELS, c, g)`` (``g`` the manoeuvre's name, or the surface's friction level
written with 12 significant digits), the noise of ``c`` from ``derive(seed, LABELS, c)``:
the same seed gives the same offsets, and a label's offsets do not depend on the other labels.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
import pandas as pd

from ga_nas.config.dataset import LabelError
from ga_nas.errors import ConfigError, DataError
from ga_nas.streams import generator

#: First element of the label streams' spawn keys (after SAMPLING, NOISE, SPLIT and the vehicle's).
LABELS = 13
#: The suffix of the column that keeps a label's exact value.
EXACT_SUFFIX = "_exact"
#: The label sets ``ga-nas evaluate --labels`` can score against.
LABEL_SETS: tuple[str, ...] = ("measured", "exact")


def exact_name(column: str) -> str:
    """The column of the exact value of the label ``column`` (``mu`` -> ``mu_exact``)."""
    return column + EXACT_SUFFIX


def surface_key(level: float) -> str:
    """The name of a friction level in the label streams and the sidecar."""
    return f"{float(level):.12g}"


def apply_label_errors(
    frame: pd.DataFrame,
    labels: Mapping[str, LabelError],
    seed: int | np.random.SeedSequence,
    *,
    surface: np.ndarray | None = None,
    source: str = "spec",
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """A copy of ``frame`` with the labels of ``labels`` made inexact, their exact values kept
    as ``<label>_exact`` (before ``split``, if the frame has one); and the record of what was
    applied (per label: ``offset``, ``std``, ``per`` and the drawn ``offsets`` per group).

    ``surface``: the road friction level of every row (default: the ``friction`` column). A
    ``per: manoeuvre`` label needs a ``manoeuvre`` column; :class:`ConfigError` (prefixed with
    ``source``, naming the key) otherwise, and for a label ``frame`` lacks.
    """
    if not labels:
        return frame, {}
    out = frame.copy()
    record: dict[str, Any] = {}
    for column, setting in sorted(labels.items()):
        where = f"{source}: labels.{column}"
        if column not in frame.columns:
            raise ConfigError(f"{where}: the dataset has no column {column!r}")
        groups = _groups(frame, setting.per, surface, where)
        exact = frame[column].to_numpy(dtype=np.float64, copy=True)
        offsets = {
            key: float(generator(seed, LABELS, column, key).uniform(-setting.offset, setting.offset))
            for key in sorted(set(groups))
        }
        measured = exact + np.array([offsets[g] for g in groups], dtype=np.float64)
        if setting.std > 0:
            measured += generator(seed, LABELS, column).normal(0.0, setting.std, len(frame))
        out[column] = measured
        out[exact_name(column)] = exact
        record[column] = {"offset": setting.offset, "std": setting.std, "per": setting.per, "offsets": offsets}
    if "split" in out.columns:
        out = out[[c for c in out.columns if c != "split"] + ["split"]]
    return out, record


def _groups(frame: pd.DataFrame, per: str, surface: np.ndarray | None, where: str) -> list[str]:
    """The group name of every row."""
    if per == "manoeuvre":
        if "manoeuvre" not in frame.columns:
            raise ConfigError(
                f"{where}.per: manoeuvre, but the dataset has no manoeuvre column (tyre designs); use per: surface"
            )
        return [str(m) for m in frame["manoeuvre"]]
    if surface is None:
        if "friction" not in frame.columns:
            raise ConfigError(f"{where}.per: surface needs the friction column, which the dataset lacks")
        surface = frame["friction"].to_numpy(dtype=np.float64)
    return [surface_key(level) for level in np.asarray(surface, dtype=np.float64)]


def with_labels(frame: pd.DataFrame, labels: Literal["measured", "exact"], *, source: str = "data") -> pd.DataFrame:
    """``frame`` with the label set to score against: ``measured`` as it is; ``exact`` with every
    ``<label>_exact`` column in place of its label. ``exact`` on data without exact columns is
    refused (its labels are exact already only if it was made without a ``labels`` section)."""
    if labels not in LABEL_SETS:
        raise ConfigError(f"labels {labels!r}: allowed are {', '.join(LABEL_SETS)}")
    if labels == "measured":
        return frame
    kept = [c for c in frame.columns if c.endswith(EXACT_SUFFIX) and c[: -len(EXACT_SUFFIX)] in frame.columns]
    if not kept:
        raise DataError(
            f"{source}: labels exact, but the data has no <label>{EXACT_SUFFIX} column: its labels are as made "
            "(exact unless its spec had a labels section)"
        )
    out = frame.copy()
    for column in kept:
        out[column[: -len(EXACT_SUFFIX)]] = out[column]
    return out


__all__ = ["EXACT_SUFFIX", "LABELS", "LABEL_SETS", "apply_label_errors", "exact_name", "surface_key", "with_labels"]
