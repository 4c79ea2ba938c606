"""The data a trainer sees: named inputs and outputs, split into train / val / test."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ga_nas.errors import DataError, TrainingError

SPLIT_NAMES: tuple[str, ...] = ("train", "val", "test")


@dataclass(frozen=True, eq=False)
class Split:
    """One split: inputs ``X`` of shape ``(n, n_inputs)`` and targets ``Y`` of shape
    ``(n, n_outputs)``, float64, original units, read-only."""

    X: np.ndarray
    Y: np.ndarray

    def __post_init__(self) -> None:
        x = np.array(self.X, dtype=np.float64, copy=True, order="C")
        y = np.array(self.Y, dtype=np.float64, copy=True, order="C")
        if x.ndim != 2 or y.ndim != 2 or x.shape[0] != y.shape[0]:
            raise DataError(f"split: X {x.shape} and Y {y.shape} must be 2-D with the same number of rows")
        x.setflags(write=False)
        y.setflags(write=False)
        object.__setattr__(self, "X", x)
        object.__setattr__(self, "Y", y)

    @property
    def n(self) -> int:
        return int(self.X.shape[0])

    def __len__(self) -> int:
        return self.n


@dataclass(frozen=True, eq=False)
class TrainingData:
    """Named inputs and outputs with their splits.

    Attributes:
        input_names: column names of ``X``, in order.
        output_names: column names of ``Y``, in order.
        train: the training split (at least one row).
        val: the validation split (early stopping, choosing among restarts); may be empty.
        test: the test split (reported only); may be empty.
        fingerprint: the data set's fingerprint, if known (carried into saved models).
    """

    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    train: Split
    val: Split
    test: Split
    fingerprint: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "input_names", tuple(self.input_names))
        object.__setattr__(self, "output_names", tuple(self.output_names))
        for group in ("input_names", "output_names"):
            names = getattr(self, group)
            if not names:
                raise DataError(f"training data: {group} is empty")
            if len(set(names)) != len(names):
                raise DataError(f"training data: {group} repeats a name: {list(names)}")
        for name in SPLIT_NAMES:
            split = getattr(self, name)
            if split.X.shape[1] != len(self.input_names) or split.Y.shape[1] != len(self.output_names):
                raise DataError(
                    f"training data: the {name} split has {split.X.shape[1]} input and {split.Y.shape[1]} output "
                    f"columns; expected {len(self.input_names)} and {len(self.output_names)}"
                )
            for arr, names, what in ((split.X, self.input_names, "input"), (split.Y, self.output_names, "output")):
                bad = ~np.isfinite(arr)
                if bad.any():
                    col = int(np.nonzero(bad.any(axis=0))[0][0])
                    raise DataError(
                        f"training data: {what} column {names[col]!r} has {int(bad[:, col].sum())} "
                        f"non-finite value(s) (NaN or inf) in the {name} split"
                    )
        if self.train.n == 0:
            raise TrainingError("training data: the train split is empty (no rows labelled 'train')")

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        input_names: Sequence[str],
        output_names: Sequence[str],
        train: tuple[np.ndarray, np.ndarray],
        val: tuple[np.ndarray, np.ndarray] | None = None,
        test: tuple[np.ndarray, np.ndarray] | None = None,
        fingerprint: str | None = None,
    ) -> TrainingData:
        n_in, n_out = len(input_names), len(output_names)

        def split(pair: tuple[np.ndarray, np.ndarray] | None) -> Split:
            if pair is None:
                return Split(np.empty((0, n_in)), np.empty((0, n_out)))
            x, y = (np.asarray(a, dtype=np.float64) for a in pair)
            return Split(x.reshape(len(x), -1) if x.ndim == 1 else x, y.reshape(len(y), -1) if y.ndim == 1 else y)

        return cls(tuple(input_names), tuple(output_names), split(train), split(val), split(test), fingerprint)

    @classmethod
    def from_frame(
        cls,
        frame: Any,
        inputs: Sequence[str],
        outputs: Sequence[str],
        split_column: str = "split",
        fingerprint: str | None = None,
    ) -> TrainingData:
        """Take the named columns of a pandas ``frame``; rows go to the split named in
        ``split_column`` (``train``/``val``/``test``). Without that column every row is ``train``.

        Raises:
            DataError: an unknown or non-numeric column, NaN/inf values, an unknown split label,
                or a column that is both input and output.
            TrainingError: no training rows.
        """
        inputs, outputs = tuple(inputs), tuple(outputs)
        columns = list(frame.columns)
        for group, names in (("input", inputs), ("output", outputs)):
            if not names:
                raise DataError(f"training data: no {group} columns given")
            missing = [n for n in names if n not in columns]
            if missing:
                raise DataError(
                    f"training data: unknown {group} column(s) {missing}; the data has {columns}"
                )
        both = sorted(set(inputs) & set(outputs))
        if both:
            raise DataError(f"training data: column(s) {both} are both input and output")
        numeric: dict[str, np.ndarray] = {}
        for name in (*inputs, *outputs):
            values = frame[name].to_numpy()
            if values.dtype.kind not in "fiub":
                raise DataError(f"training data: column {name!r} is not numeric (dtype {values.dtype})")
            numeric[name] = values.astype(np.float64)
        if split_column in columns:
            labels = frame[split_column].astype(str).to_numpy()
            unknown = sorted(set(labels) - set(SPLIT_NAMES))
            if unknown:
                raise DataError(
                    f"training data: column {split_column!r} has label(s) {unknown[:5]}; allowed: {', '.join(SPLIT_NAMES)}"
                )
            masks = {name: labels == name for name in SPLIT_NAMES}
        else:
            n = len(frame)
            masks = {"train": np.ones(n, bool), "val": np.zeros(n, bool), "test": np.zeros(n, bool)}
        x_all = np.column_stack([numeric[n] for n in inputs]) if len(frame) else np.empty((0, len(inputs)))
        y_all = np.column_stack([numeric[n] for n in outputs]) if len(frame) else np.empty((0, len(outputs)))
        splits = {name: Split(x_all[mask], y_all[mask]) for name, mask in masks.items()}
        return cls(inputs, outputs, splits["train"], splits["val"], splits["test"], fingerprint)

    # -- views --------------------------------------------------------------------------
    def select_inputs(self, names: Sequence[str]) -> TrainingData:
        """The same data with only the input columns ``names``, in that order."""
        names = tuple(names)
        missing = [n for n in names if n not in self.input_names]
        if missing:
            raise DataError(f"training data: unknown input column(s) {missing}; available: {list(self.input_names)}")
        if names == self.input_names:
            return self
        cols = [self.input_names.index(n) for n in names]
        return TrainingData(
            names,
            self.output_names,
            *(Split(getattr(self, s).X[:, cols], getattr(self, s).Y) for s in SPLIT_NAMES),
            fingerprint=self.fingerprint,
        )

    def select_outputs(self, names: Sequence[str]) -> TrainingData:
        """The same data with only the output columns ``names``, in that order."""
        names = tuple(names)
        missing = [n for n in names if n not in self.output_names]
        if missing:
            raise DataError(f"training data: unknown output column(s) {missing}; available: {list(self.output_names)}")
        if names == self.output_names:
            return self
        cols = [self.output_names.index(n) for n in names]
        return TrainingData(
            self.input_names,
            names,
            *(Split(getattr(self, s).X, getattr(self, s).Y[:, cols]) for s in SPLIT_NAMES),
            fingerprint=self.fingerprint,
        )

    def split(self, name: str) -> Split:
        if name not in SPLIT_NAMES:
            raise KeyError(name)
        return getattr(self, name)

    @property
    def has_val(self) -> bool:
        return self.val.n > 0

    def describe(self) -> str:
        return (
            f"{len(self.input_names)} inputs {list(self.input_names)} -> {list(self.output_names)}; "
            f"train {self.train.n}, val {self.val.n}, test {self.test.n} rows"
        )
