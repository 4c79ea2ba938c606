from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ga_nas.errors import DataError, TrainingError
from ga_nas.training import TrainingData


def _frame(n: int = 10) -> pd.DataFrame:
    rng = np.random.default_rng(0)
    return pd.DataFrame(
        {
            "Fy": rng.normal(size=n), "Mz": rng.normal(size=n), "Fz": np.full(n, 4000.0),
            "mu": rng.uniform(size=n), "alpha": rng.normal(size=n),
            "split": (["train"] * 6 + ["val"] * 2 + ["test"] * 2)[:n],
        }
    )


def test_from_frame_splits_rows_and_orders_columns():
    frame = _frame()
    data = TrainingData.from_frame(frame, ["Mz", "Fy"], ["mu"])
    assert data.input_names == ("Mz", "Fy") and data.output_names == ("mu",)
    assert (data.train.n, data.val.n, data.test.n) == (6, 2, 2)
    assert np.array_equal(data.train.X[:, 0], frame["Mz"].to_numpy()[:6])
    assert data.train.X.dtype == np.float64 and not data.train.X.flags.writeable


def test_select_inputs_subsets_and_reorders():
    data = TrainingData.from_frame(_frame(), ["Fy", "Mz", "Fz"], ["mu", "alpha"])
    sub = data.select_inputs(["Fz", "Fy"])
    assert sub.input_names == ("Fz", "Fy")
    assert np.array_equal(sub.val.X, data.val.X[:, [2, 0]])
    assert data.select_inputs(["Fy", "Mz", "Fz"]) is data
    with pytest.raises(DataError, match=r"unknown input column\(s\) \['kappa'\]"):
        data.select_inputs(["kappa"])


def test_without_a_split_column_every_row_trains():
    data = TrainingData.from_frame(_frame().drop(columns="split"), ["Fy"], ["mu"])
    assert (data.train.n, data.val.n, data.test.n) == (10, 0, 0) and not data.has_val


@pytest.mark.parametrize(
    "change, inputs, error, message",
    [
        (None, ["Fy", "kappa"], DataError, r"unknown input column\(s\) \['kappa'\]"),
        (lambda f: f.assign(split=["val"] * 10), ["Fy"], TrainingError, "train split is empty"),
        (lambda f: f.assign(Fy=[np.nan] + [0.0] * 9), ["Fy"], DataError, "'Fy' has 1 non-finite value"),
        (lambda f: f.assign(Mz=np.inf), ["Mz"], DataError, "'Mz' has"),
        (lambda f: f.assign(split=["train"] * 9 + ["holdout"]), ["Fy"], DataError, "holdout"),
        (lambda f: f.assign(Fy=["a"] * 10), ["Fy"], DataError, "not numeric"),
        (None, ["mu"], DataError, "both input and output"),
    ],
)
def test_bad_input_is_refused_with_a_clear_error(change, inputs, error, message):
    frame = _frame() if change is None else change(_frame())
    with pytest.raises(error, match=message):
        TrainingData.from_frame(frame, inputs, ["mu"])


def test_from_arrays_checks_shapes():
    with pytest.raises(DataError, match="same number of rows"):
        TrainingData.from_arrays(["a"], ["b"], (np.zeros((3, 1)), np.zeros((2, 1))))
    with pytest.raises(DataError, match="expected 2 and 1"):
        TrainingData.from_arrays(["a", "b"], ["c"], (np.zeros((3, 1)), np.zeros((3, 1))))
