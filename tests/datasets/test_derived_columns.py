"""Load-normalised signals (thesis Eq. 3.26) derived from the measured ones on demand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ga_nas.columns import COLUMNS, DERIVED, base_columns, derive, with_derived
from ga_nas.errors import DataError


def test_derived_signals_are_registered_with_units():
    assert COLUMNS["Fy_Fz"].unit == "-" and COLUMNS["Mz_Fz"].unit == "m" and COLUMNS["Fx_Fz"].unit == "-"
    assert set(DERIVED) == {"Fx_Fz", "Fy_Fz", "Mz_Fz"}


def test_base_columns_replace_derived_names_in_order():
    assert base_columns(["Fy_Fz", "Mz_Fz", "Fz", "alpha"]) == ["Fy", "Fz", "Mz", "alpha"]


def test_with_derived_adds_the_ratio_and_leaves_the_input_alone():
    frame = pd.DataFrame({"Fy": [-2000.0, 100.0], "Mz": [30.0, -1.0], "Fz": [4000.0, 2000.0]})
    out = with_derived(frame, ["Fy_Fz", "Mz_Fz", "Fz"])
    assert np.array_equal(out["Fy_Fz"], [-0.5, 0.05]) and np.array_equal(out["Mz_Fz"], [30.0 / 4000.0, -1.0 / 2000.0])
    assert list(frame.columns) == ["Fy", "Mz", "Fz"]


def test_derivation_needs_a_positive_load_and_its_base_signals():
    with pytest.raises(DataError, match="Fy_Fz = Fy / Fz needs Fz > 0"):
        derive("Fy_Fz", {"Fy": np.array([1.0, 2.0]), "Fz": np.array([1000.0, 0.0])})
    with pytest.raises(DataError, match="need the column.*Mz"):
        with_derived(pd.DataFrame({"Fz": [1.0]}), ["Mz_Fz"])
