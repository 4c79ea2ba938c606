"""The filter's lag (issue 19, point 5): on a step of the surface, where the moving average is
known in closed form, the lag is the expected number of samples."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from estimator_helpers import OracleEstimator

from ga_nas.estimator import FilterSettings
from ga_nas.estimator.evaluation import evaluate_estimator
from ga_nas.estimator.lag import filter_lag, lag_summary, segments, settle_index


def expected_lag(length: int, step: float, tol: float) -> int:
    """The buffer of ``length`` equal-weighted estimates after the step: with ``m`` new ones the
    filtered value is off by ``(length - m) / length * step``; it stays within ``tol`` from the
    sample where ``m >= length (1 - tol / step)`` (the first new sample is the step's)."""
    return max(0, math.ceil(length * (1.0 - tol / step)) - 1)


def step_frame(before: int, after: int, low: float, high: float, *, every_other: bool = False) -> pd.DataFrame:
    """A surface step from ``high`` to ``low`` and back, estimated exactly (the oracle gives the
    true mu); ``every_other``: every second row has |mu_u| below the filter's threshold."""
    n = before + 2 * after
    surface = np.r_[np.full(before, high), np.full(after, low), np.full(after, high)]
    mu_u = np.full(n, 0.5)
    if every_other:
        mu_u[1::2] = 0.1
    return pd.DataFrame({"t": np.arange(n) * 0.01, "friction": surface, "mu": surface, "mu_u": mu_u,
                         "alpha": np.zeros(n), "split": "test"})


@pytest.mark.parametrize(("length", "tol"), [(10, 0.05), (10, 0.1), (20, 0.05), (20, 0.13), (7, 0.3), (5, 0.45)])
def test_the_lag_of_a_step_is_the_closed_form(length, tol):
    """(No case where ``length tol / step`` is a whole number: there the filtered error equals
    ``tol`` up to rounding.)"""
    frame = step_frame(60, 80, 0.4, 0.8)
    oracle = OracleEstimator(("alpha", "mu", "mu_u"))
    ev = evaluate_estimator(oracle, frame, split="test", filter=FilterSettings(length=length, threshold=0.3), series=())
    est = ev.estimates
    # the filtered signal is the closed form: (length - m) / length * 0.8 + m / length * 0.4
    m = np.minimum(np.arange(1, 81), length)
    np.testing.assert_allclose(est["mu_filtered"].to_numpy()[60:140], 0.8 - m / length * 0.4, rtol=0, atol=1e-15)
    lag = filter_lag(frame, est, None, tolerances=(tol,))
    first, down, up = lag["segments"]
    # the buffer starts empty: the first accepted estimate is the filtered value (1.0 only before it)
    assert first["kind"] == "start" and first["to"] == 0.8 and first["lag"][f"{tol:g}"]["samples"] == 0
    want = expected_lag(length, 0.4, tol)
    for seg, (a, b) in ((down, (0.8, 0.4)), (up, (0.4, 0.8))):
        assert (seg["kind"], seg["from"], seg["to"], seg["rows"]) == ("change", a, b, 80)
        assert seg["lag"][f"{tol:g}"]["samples"] == want
        assert seg["lag"][f"{tol:g}"]["s"] == pytest.approx(want * 0.01, abs=1e-12)
    assert lag_summary(lag)[f"{tol:g}"]["max_samples"] == want
    # steady state: exact after the lag
    assert [s["surface"] for s in lag["steady_state"]] == [0.4, 0.8]
    assert all(s["mu_filtered_mean_abs_error"] < tol for s in lag["steady_state"])


def test_samples_below_the_threshold_hold_the_filter_and_lengthen_the_lag():
    frame = step_frame(60, 80, 0.4, 0.8, every_other=True)
    est = OracleEstimator(("alpha", "mu", "mu_u")).predict(frame, filter=FilterSettings(length=10, threshold=0.3), series=())
    lag = filter_lag(frame, est, None, tolerances=(0.05, 0.1))
    # 60 is even: the new surface's accepted samples are rows 60, 62, ...; the m-th is row 60 + 2 (m - 1)
    for tol in (0.05, 0.1):
        assert lag["segments"][1]["lag"][f"{tol:g}"]["samples"] == 2 * expected_lag(10, 0.4, tol)


def test_the_start_value_holds_until_the_first_accepted_estimate():
    frame = step_frame(60, 80, 0.4, 0.8).iloc[60:140].reset_index(drop=True)  # starts on the low surface
    frame.loc[:4, "mu_u"] = 0.1  # the first five rows are not accepted
    est = OracleEstimator(("alpha", "mu", "mu_u")).predict(frame, filter=FilterSettings(length=10, threshold=0.3), series=())
    np.testing.assert_array_equal(est["mu_filtered"].to_numpy()[:5], 1.0)  # FilterSettings.initial
    lag = filter_lag(frame, est, None, tolerances=(0.05,))
    assert lag["segments"][0]["kind"] == "start" and lag["segments"][0]["lag"]["0.05"]["samples"] == 5


def test_settle_index_and_transitions():
    assert settle_index(np.array([0.3, 0.2, 0.01, 0.0]), 0.05) == 2
    assert settle_index(np.array([0.0, 0.2, 0.0]), 0.05) == 2
    assert settle_index(np.array([0.0, 0.0]), 0.05) == 0
    assert settle_index(np.array([0.0, 0.2]), 0.05) is None
    assert settle_index(np.array([np.nan, 0.0]), 0.05) == 1
    # a ramp between the lanes (runs shorter than min_run) belongs to the next plateau
    surface = np.r_[np.full(30, 0.9), [0.8, 0.7, 0.6, 0.5], np.full(30, 0.45), [0.6, 0.7], np.full(3, 0.9)]
    segs = segments(surface, None, min_run=25)
    assert [(int(r[0]), len(r)) for _, r in segs] == [(0, 30), (30, 34 + 5)]
    codes = np.r_[np.zeros(30, int), np.ones(len(surface) - 30, int)]
    assert [(c, int(r[0])) for c, r in segments(surface, codes, min_run=25)] == [(0, 0), (1, 30)]


def test_no_surface_column_no_lag():
    frame = step_frame(30, 30, 0.4, 0.8).drop(columns="friction")
    est = OracleEstimator(("alpha", "mu", "mu_u")).predict(frame, filter=FilterSettings(length=5), series=())
    assert filter_lag(frame, est, None) is None
