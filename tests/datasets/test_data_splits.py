"""Splits: exact counts, by-value splits that keep a load out of training, seeded hold-outs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ga_nas.config import validate
from ga_nas.config.splits import ByValueSplit, ExistingSplit, FixedSplit, RandomSplit
from ga_nas.datasets.splits import split_counts, split_labels, split_sizes
from ga_nas.errors import ConfigError, DataError


def random_split(*fractions) -> RandomSplit:
    return RandomSplit(kind="random", fractions=fractions)


def by_value(**kw) -> ByValueSplit:
    return validate(ByValueSplit, {"kind": "by_value", **kw})


@pytest.fixture
def loads() -> pd.DataFrame:
    Fz = np.repeat([2000.0, 4000.0, 6000.0], 200)
    return pd.DataFrame({"Fz": Fz, "alpha": np.tile(np.linspace(-0.2, 0.2, 200), 3)})


def test_split_counts_examples():
    assert split_counts(10, (0.7, 0.15, 0.15)) == (7, 2, 1)
    assert split_counts(100, (0.7, 0.15, 0.15)) == (70, 15, 15)
    assert split_counts(0, (0.7, 0.15, 0.15)) == (0, 0, 0)
    assert split_counts(3, (1.0, 0.0, 0.0)) == (3, 0, 0)


@given(
    n=st.integers(0, 5000),
    weights=st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0, 1)).filter(lambda w: sum(w) > 1e-3),
)
def test_split_counts_add_up_and_are_within_one_of_exact(n, weights):
    total = sum(weights)
    fractions = tuple(w / total for w in weights)
    counts = split_counts(n, fractions)
    assert sum(counts) == n
    for c, f in zip(counts, fractions, strict=True):
        assert abs(c - f * n) < 1 + 1e-6


def test_random_split_is_exact_and_reproducible(loads):
    spec = random_split(0.7, 0.15, 0.15)
    a = split_labels(loads, spec, seed=5)
    b = split_labels(loads, spec, seed=5)
    c = split_labels(loads, spec, seed=6)
    assert split_sizes(a) == {"train": 420, "val": 90, "test": 90}
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert a.shape == (len(loads),) and set(a) == {"train", "val", "test"}


def test_split_by_value_puts_4kN_in_test_only(loads):
    labels = split_labels(loads, by_value(column="Fz", test=[4000], val_fraction=0.15), seed=1)
    at_4kN = loads["Fz"].to_numpy() == 4000.0
    assert np.all(labels[at_4kN] == "test")
    assert not np.any(labels[~at_4kN] == "test")
    assert split_sizes(labels) == {"train": 340, "val": 60, "test": 200}  # 15 % of 400 train rows
    # the hold-out is seeded and comes from both train loads
    again = split_labels(loads, by_value(column="Fz", test=[4000], val_fraction=0.15), seed=1)
    other = split_labels(loads, by_value(column="Fz", test=[4000], val_fraction=0.15), seed=2)
    assert np.array_equal(labels, again) and not np.array_equal(labels, other)
    assert set(loads["Fz"][labels == "val"]) == {2000.0, 6000.0}


def test_split_by_value_with_train_list_and_tolerance(loads):
    noisy = loads.assign(Fz=loads["Fz"] + np.random.default_rng(0).normal(0, 20, len(loads)))
    spec = by_value(column="Fz", train=[2000, 6000], test=[4000], tolerance=100)
    labels = split_labels(noisy, spec, seed=0)
    assert np.array_equal(labels == "test", loads["Fz"].to_numpy() == 4000.0)
    with pytest.raises(DataError, match=r"in none of train, val, test \(3000\)"):
        split_labels(pd.DataFrame({"Fz": [2000.0, 3000.0]}), by_value(column="Fz", train=[2000], test=[4000]), seed=0)


def test_split_by_value_errors(loads):
    with pytest.raises(ConfigError, match="no column 'Fx'"):
        split_labels(loads, by_value(column="Fx", test=[1]), seed=0)
    with pytest.raises(ConfigError, match="not numeric"):
        split_labels(loads.assign(Fz="a"), by_value(column="Fz", test=[1]), seed=0)


def test_fixed_and_existing(loads):
    assert set(split_labels(loads, FixedSplit(kind="fixed", label="val"), seed=0)) == {"val"}
    given_labels = np.where(loads["alpha"] > 0, "train", "test")
    out = split_labels(loads.assign(split=given_labels), ExistingSplit(kind="existing"), seed=0)
    assert np.array_equal(out, given_labels)
    with pytest.raises(DataError, match="needs a 'split' column"):
        split_labels(loads, ExistingSplit(kind="existing"), seed=0)
    bad = loads.assign(split=np.where(loads["alpha"] > 0, "train", "testing"))
    with pytest.raises(DataError, match=r"only train, val, test; 300 rows hold something else \('testing'\), first at row 0"):
        split_labels(bad, ExistingSplit(kind="existing"), seed=0)
