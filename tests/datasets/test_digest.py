"""The data digest: last-bit differences agree, any real change does not (ga_nas/datasets/digest.py)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from ga_nas.datasets.digest import DIGEST_RTOL, compare_digests, data_digest


@pytest.fixture
def frame():
    rng = np.random.default_rng(3)
    n = 2000
    return pd.DataFrame({
        "Fy": rng.normal(0.0, 2000.0, n), "Fz": rng.uniform(2000.0, 6000.0, n), "mu": rng.uniform(0.2, 1.2, n),
        "split": rng.choice(["train", "val", "test"], n), "flag": rng.random(n) > 0.5,
    })


def test_the_same_frame_agrees_exactly_and_the_digest_is_json(frame):
    digest = data_digest(frame)
    assert json.loads(json.dumps(digest)) == digest
    result = compare_digests(digest, data_digest(frame.copy()))
    assert result.agrees and result.worst == 0.0 and result.worst_column is None


def test_last_bit_differences_agree_and_are_reported(frame):
    other = frame.copy()
    for column in ("Fy", "Fz"):
        other[column] = np.nextafter(other[column].to_numpy(), np.inf)  # one unit in the last place, every value
    result = compare_digests(data_digest(frame), data_digest(other))
    assert result.agrees and 0.0 < result.worst < 1e-14 and result.worst_column in ("Fy", "Fz")
    assert "tolerance 1e-09" in result.describe()


@pytest.mark.parametrize("row", [0, 999, 1999])
def test_one_value_changed_by_a_thousandth_is_found(frame, row):
    other = frame.copy()
    other.loc[row, "Fz"] *= 1.001
    result = compare_digests(data_digest(frame), data_digest(other))
    assert not result.agrees and result.worst > DIGEST_RTOL
    assert result.problems == (f"column 'Fz' differs by {result.worst:.2g} of its magnitude (tolerance 1e-09)",)


def test_rows_columns_kinds_text_and_nan_are_compared_exactly(frame):
    digest = data_digest(frame)
    cases = {
        "rows": frame.iloc[:-1],
        "columns": frame.rename(columns={"mu": "mu_u"}),
        "kinds": frame.assign(flag=frame["flag"].map({True: "yes", False: "no"})),
        "text": frame.assign(split=frame["split"].replace({"test": "val"})),
        "nan": frame.assign(mu=frame["mu"].where(frame.index != 5)),
        "swapped rows": frame.iloc[::-1].reset_index(drop=True),
    }
    found = {name: compare_digests(digest, data_digest(other)) for name, other in cases.items()}
    assert all(not r.agrees for r in found.values()), {k: r.describe() for k, r in found.items()}
    assert "1999 rows, the run had 2000" in found["rows"].describe()
    assert "columns" in found["columns"].describe()
    assert "column 'flag' is text, it was bool" in found["kinds"].describe()
    assert "column 'split' holds other values" in found["text"].describe()
    assert "column 'mu' has 1 NaN, it had 0" in found["nan"].describe()


def test_an_unknown_digest_version_is_refused(frame):
    digest = {**data_digest(frame), "version": 99}
    result = compare_digests(digest, data_digest(frame))
    assert not result.agrees and "digest version 99" in result.describe()
