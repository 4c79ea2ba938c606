"""Train / validation / test splits.

:func:`split_labels` labels the rows of any frame, generated or a user's, by a split spec:

- ``{kind: random, fractions: [0.7, 0.15, 0.15]}`` - a seeded random permutation; the counts
  are the fractions times the number of rows, rounded by largest remainder so they add up;
- ``{kind: by_value, column: Fz, test: [4000], val_fraction: 0.15}`` - by the values of one
  column (train on 2 and 6 kN, test on 4 kN, Pasterkamp Sec. 5.3.1), with an optional
  random hold-out of the train rows as val;
- ``{kind: fixed, label: test}`` (``split: test``) - every row the same label;
- ``{kind: existing}`` - the frame's own ``split`` column, checked.

:class:`RowSplit` is the split of every row of a data source as a table (``split.csv`` of a run
that made its split, and of its export), so that the rows can be found again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ga_nas.config.splits import (
    SPLIT_LABELS,
    ByValueSplit,
    ExistingSplit,
    FixedSplit,
    RandomSplit,
)
from ga_nas.errors import ConfigError, DataError
from ga_nas.streams import generator

SplitSpecType = RandomSplit | ByValueSplit | FixedSplit | ExistingSplit


def split_counts(n: int, fractions: tuple[float, float, float]) -> tuple[int, int, int]:
    """Row counts ``(train, val, test)`` for ``n`` rows: ``floor(f n)`` each, then the rows left
    over go one by one to the largest remainders (ties: train before val before test)."""
    raw = [f * n for f in fractions]
    counts = [int(np.floor(r + 1e-9)) for r in raw]
    leftover = n - sum(counts)
    order = sorted(range(3), key=lambda i: (-(raw[i] - counts[i]), i))
    for i in order[:leftover]:
        counts[i] += 1
    return counts[0], counts[1], counts[2]


def _random_labels(n: int, fractions: tuple[float, float, float], rng: np.random.Generator) -> np.ndarray:
    labels = np.empty(n, dtype=object)
    order = rng.permutation(n)
    start = 0
    for label, count in zip(SPLIT_LABELS, split_counts(n, fractions), strict=True):
        labels[order[start : start + count]] = label
        start += count
    return labels


def _numeric_column(frame: pd.DataFrame, column: str) -> np.ndarray:
    if column not in frame.columns:
        raise ConfigError(
            f"split.column: the data has no column {column!r}; its columns are {', '.join(map(str, frame.columns))}"
        )
    values = frame[column]
    if not pd.api.types.is_numeric_dtype(values) or pd.api.types.is_bool_dtype(values):
        raise ConfigError(f"split.column: column {column!r} is not numeric; a by_value split needs numbers")
    return values.to_numpy(dtype=np.float64)


def _matches(values: np.ndarray, targets: list[float], tolerance: float) -> np.ndarray:
    if not targets:
        return np.zeros(len(values), dtype=bool)
    t = np.asarray(targets, dtype=np.float64)
    limit = tolerance + 1e-9 * np.maximum(np.abs(values[:, None]), np.abs(t[None, :]))
    return (np.abs(values[:, None] - t[None, :]) <= limit).any(axis=1)


def _by_value_labels(frame: pd.DataFrame, spec: ByValueSplit, rng: np.random.Generator) -> np.ndarray:
    values = _numeric_column(frame, spec.column)
    labels = np.empty(len(values), dtype=object)
    assigned = np.zeros(len(values), dtype=bool)
    for label in SPLIT_LABELS:
        targets = getattr(spec, label)
        if label == "train" and targets is None:
            continue
        hit = _matches(values, targets, spec.tolerance)
        labels[hit] = label
        assigned |= hit
    if spec.train is None:
        labels[~assigned] = "train"
    elif not assigned.all():
        rest = np.unique(values[~assigned])
        shown = ", ".join(f"{v:g}" for v in rest[:8]) + (", ..." if len(rest) > 8 else "")
        raise DataError(
            f"split: {int((~assigned).sum())} rows have a {spec.column} value in none of train, val, test "
            f"({shown}); list them, raise the tolerance ({spec.tolerance:g}), or leave out train to make "
            "every other row train"
        )
    if spec.val_fraction > 0:
        train_rows = np.flatnonzero(labels == "train")
        n_val = int(round(spec.val_fraction * len(train_rows)))
        held_out = rng.choice(train_rows, size=n_val, replace=False)
        labels[held_out] = "val"
    return labels


def check_split_column(values: pd.Series | np.ndarray, *, source: str = "data") -> np.ndarray:
    """The values of a ``split`` column as an object array, or :class:`DataError` naming
    ``source``, the bad value, how many rows hold bad values and the first of them."""
    arr = np.asarray(values, dtype=object)
    ok = np.isin(arr, np.asarray(SPLIT_LABELS, dtype=object))
    if not ok.all():
        bad_rows = np.flatnonzero(~ok)
        first = int(bad_rows[0])
        bad_values = sorted({repr(v) for v in arr[bad_rows]})
        shown = ", ".join(bad_values[:5]) + (", ..." if len(bad_values) > 5 else "")
        raise DataError(
            f"{source}: column 'split' may hold only {', '.join(SPLIT_LABELS)}; {len(bad_rows)} rows hold "
            f"something else ({shown}), first at row {first}"
        )
    return arr


def split_labels(
    frame: pd.DataFrame, spec: SplitSpecType, *, seed: int | np.random.SeedSequence
) -> np.ndarray:
    """Labels ``"train"``, ``"val"`` or ``"test"`` for the rows of ``frame``, by ``spec``.

    Parameters
    ----------
    frame: the data (its index is ignored; row order counts).
    spec: a split spec from :mod:`ga_nas.config.dataset`.
    seed: the random splits draw from ``numpy.random.SeedSequence(seed)`` (or the given
        sequence); the same frame, spec and seed give the same labels.

    Returns an object array of shape ``(len(frame),)``. Raises :class:`ConfigError` for a
    column the frame lacks, :class:`DataError` for values no list matches or a bad
    ``split`` column.
    """
    n = len(frame)
    if isinstance(spec, RandomSplit):
        return _random_labels(n, spec.fractions, generator(seed))
    if isinstance(spec, ByValueSplit):
        return _by_value_labels(frame, spec, generator(seed))
    if isinstance(spec, FixedSplit):
        return np.full(n, spec.label, dtype=object)
    if isinstance(spec, ExistingSplit):
        if "split" not in frame.columns:
            raise DataError("split: kind existing needs a 'split' column in the data; it has none")
        return check_split_column(frame["split"]).copy()
    raise TypeError(f"not a split spec: {spec!r}")


#: The header of a split table (:class:`RowSplit`).
SPLIT_TABLE_HEADER = "row,split"


@dataclass(frozen=True, eq=False)
class RowSplit:
    """The split of every row of a data source: which rows a run trained, validated and tested on.

    ``labels[i]`` is ``"train"``, ``"val"`` or ``"test"`` for the ``i``-th row of the data as
    read (the data file's row order, 0-based), or ``""`` for a row the run left out
    (``data.where``, ``data.every``). As a file (``split.csv`` of a run directory and of an
    exported model folder)::

        row,split
        0,train
        1,test
        2,
        ...

    one line per row of the data, in order; an empty split is a row left out.
    """

    labels: np.ndarray

    def __post_init__(self) -> None:
        labels = np.asarray(self.labels, dtype=object)
        bad = ~np.isin(labels, np.asarray((*SPLIT_LABELS, ""), dtype=object))
        if labels.ndim != 1 or bad.any():
            raise ValueError(f"RowSplit: labels must be a 1-D array of {', '.join(SPLIT_LABELS)} or ''")
        labels.setflags(write=False)
        object.__setattr__(self, "labels", labels)

    @property
    def n_rows(self) -> int:
        return int(self.labels.size)

    def counts(self) -> dict[str, int]:
        """Rows per split label (left-out rows not counted)."""
        return split_sizes(self.labels)

    def column(self) -> np.ndarray:
        """The labels as a ``split`` column: ``None`` for a row left out."""
        out = self.labels.copy()
        out[out == ""] = None
        return out

    def to_csv(self) -> str:
        rows = "\n".join(f"{i},{label}" for i, label in enumerate(self.labels))
        return f"{SPLIT_TABLE_HEADER}\n{rows}\n" if rows else f"{SPLIT_TABLE_HEADER}\n"

    @classmethod
    def from_csv(cls, text: str, *, source: str = "split.csv") -> RowSplit:
        """Read :meth:`to_csv`'s form; :class:`DataError` naming ``source`` and the line otherwise."""
        lines = text.splitlines()
        if not lines or lines[0].strip() != SPLIT_TABLE_HEADER:
            raise DataError(f"{source}: not a split table (its first line must be {SPLIT_TABLE_HEADER!r})")
        labels = []
        for number, line in enumerate(lines[1:], start=2):
            row, _, label = line.partition(",")
            if row.strip() != str(number - 2) or label not in (*SPLIT_LABELS, ""):
                raise DataError(
                    f"{source}: line {number} is {line!r}; expected row {number - 2} and a split of "
                    f"{', '.join(SPLIT_LABELS)} or nothing"
                )
            labels.append(label)
        return cls(np.asarray(labels, dtype=object))


def split_sizes(labels: np.ndarray | pd.Series) -> dict[str, int]:
    """``{"train": n, "val": n, "test": n}`` (every label present, zeros included)."""
    arr = np.asarray(labels, dtype=object)
    return {label: int((arr == label).sum()) for label in SPLIT_LABELS}


__all__ = ["SPLIT_TABLE_HEADER", "RowSplit", "check_split_column", "split_counts", "split_labels", "split_sizes"]
