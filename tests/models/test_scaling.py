from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ga_nas.models import Scaler


def _mapminmax(x, xmin, xmax):
    """MATLAB's mapminmax apply with ymin = -1, ymax = 1 (non-constant rows)."""
    gain = 2.0 / (xmax - xmin)
    return (x - xmin) * gain + -1.0


def test_minmax_is_mapminmax_to_the_bit_and_spans_minus_one_to_one():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(50, 3)) * [1.0, 1e3, 1e-3] + [0.0, 4000.0, -2.0]
    s = Scaler.fit("minmax", x)
    y = s.transform(x)
    assert np.array_equal(y, _mapminmax(x, x.min(axis=0), x.max(axis=0)))
    assert np.allclose(y.min(axis=0), -1.0, atol=1e-15) and np.allclose(y.max(axis=0), 1.0, atol=1e-15)


def test_standard_scaling_has_zero_mean_unit_std():
    x = np.random.default_rng(1).normal(3.0, 7.0, size=(200, 2))
    y = Scaler.fit("standard", x).transform(x)
    assert np.allclose(y.mean(axis=0), 0.0, atol=1e-13) and np.allclose(y.std(axis=0), 1.0, atol=1e-13)


@settings(max_examples=60, deadline=None)
@given(
    kind=st.sampled_from(["minmax", "standard"]),
    x=arrays(np.float64, st.tuples(st.integers(1, 20), st.integers(1, 4)),
             elements=st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)),
)
def test_round_trip(kind, x):
    s = Scaler.fit(kind, x)
    back = s.inverse(s.transform(x))
    scale = np.maximum(np.abs(x).max(axis=0), 1.0)
    assert np.all(np.abs(back - x) <= 1e-12 * scale)


@pytest.mark.parametrize("kind", ["minmax", "standard"])
def test_constant_column_scales_to_zero_and_unscales_to_its_constant(kind):
    # As MATLAB's removeconstantrows + mapminmax: a constant input carries no information
    # (scaled 0 whatever its value), a constant output comes back as the constant.
    x = np.column_stack([np.linspace(0, 1, 5), np.full(5, 4000.0)])
    s = Scaler.fit(kind, x)
    assert s.constant.tolist() == [False, True]
    assert np.all(s.transform(x)[:, 1] == 0.0)
    assert np.all(s.transform(np.array([[0.5, 6000.0]]))[:, 1] == 0.0)
    assert np.all(s.inverse(np.array([[0.3, 0.7], [-5.0, 123.0]]))[:, 1] == 4000.0)
    assert np.all(np.isfinite(s.transform(x)))


def test_negligible_range_is_snapped_to_constant():
    x = np.array([[4000.0], [4000.0 * (1 + 1e-15)]])
    s = Scaler.fit("minmax", x)
    assert s.constant[0] and s.first[0] == s.second[0]


def test_affine_form_matches_transform():
    x = np.random.default_rng(2).uniform(-3, 9, size=(10, 3))
    x[:, 2] = 1.5
    s = Scaler.fit("minmax", x)
    gain, bias = s.affine()
    assert np.allclose(x * gain + bias, s.transform(x), atol=1e-15)


@pytest.mark.parametrize(
    "args, message",
    [
        (("minmax", [0.0, 1.0], [1.0]), "differ in length"),
        (("minmax", [0.0], [np.nan]), "finite"),
        (("minmax", [1.0], [0.0]), "max below min"),
        (("standard", [0.0], [-1.0]), "negative std"),
        (("zscore", [0.0], [1.0]), "unknown scaling kind"),
    ],
)
def test_invalid_statistics_are_refused(args, message):
    with pytest.raises(ValueError, match=message):
        Scaler(*args)
