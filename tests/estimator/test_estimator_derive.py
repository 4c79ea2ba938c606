"""Deriving mu from mu_u and back (Sec. 5.3.1), reliability, the fallback, batch == one sample."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from estimator_helpers import OracleEstimator, sweeps
from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.errors import DataError
from ga_nas.estimator.derive import candidates, derive_one, finish, last_where
from ga_nas.estimator.settings import ReliabilitySettings

LIMITS = ReliabilitySettings()


@pytest.fixture(scope="module")
def data() -> pd.DataFrame:
    return sweeps(n=61)


def test_true_mu_u_gives_back_the_true_mu(data):
    est = OracleEstimator(("alpha", "mu_u")).predict(data)
    ok = est["reliable"].to_numpy()
    # the derivation inverts the tyre model's own definition of mu_u; only rows where it is
    # ill-posed (|mu_u| < 0.05, no force) fall back
    assert ok.mean() > 0.9
    assert np.all(np.abs(data["mu_u"].to_numpy()[~ok]) < LIMITS.min_abs_mu_u + 1e-12)
    np.testing.assert_allclose(est["mu_hat"].to_numpy()[ok], data["mu"].to_numpy()[ok], rtol=1e-13)
    np.testing.assert_array_equal(est["mu_u_hat"], data["mu_u"])  # handed on as it came
    np.testing.assert_array_equal(est["alpha_hat"], data["alpha"])


def test_true_mu_gives_back_the_true_mu_u(data):
    est = OracleEstimator(("alpha", "mu")).predict(data)
    np.testing.assert_allclose(est["mu_u_hat"], data["mu_u"], rtol=1e-13, atol=0)
    np.testing.assert_array_equal(est["mu_hat"], data["mu"])
    # reliable exactly where |mu_u| and |F|/Fz are large enough
    expect = (np.abs(est["mu_u_hat"]) >= LIMITS.min_abs_mu_u) & (np.hypot(data["Fx"], data["Fy"]) / data["Fz"] >= LIMITS.min_force_ratio)
    np.testing.assert_array_equal(est["reliable"], expect)


def test_combined_slip_uses_the_definition_of_mu_u():
    """lateral (Eq. 3.22, the default): mu = |Fy| / (|mu_u| Fz), Fx is not used; resultant:
    mu = sqrt(Fx^2 + Fy^2) / (|mu_u| Fz)."""
    from ga_nas.tyres import MagicFormula

    kappa = np.linspace(-0.1, 0.1, 7)
    for utilisation in ("lateral", "resultant"):
        tyre = MagicFormula.from_tir("builtin:tvd3", utilisation=utilisation)
        out = pd.DataFrame(tyre.evaluate(np.full(7, 0.05), 4000.0, kappa=kappa))
        oracle = OracleEstimator(("alpha", "mu_u"))
        oracle.utilisation = utilisation
        est = oracle.predict(out)
        assert est["reliable"].all()
        np.testing.assert_allclose(est["mu_hat"], out["mu"], rtol=1e-13)
        without_fx = oracle.predict(out.drop(columns="Fx"))
        if utilisation == "lateral":
            np.testing.assert_array_equal(without_fx["mu_hat"], est["mu_hat"])  # Fx plays no part
        else:
            assert not np.allclose(without_fx["mu_hat"], out["mu"], rtol=1e-3)  # Fx matters here
        # the mismatched definition gets mu wrong where Fx is large
        other = OracleEstimator(("alpha", "mu_u"))
        other.utilisation = "resultant" if utilisation == "lateral" else "lateral"
        assert not np.allclose(other.predict(out)["mu_hat"], out["mu"], rtol=1e-3)


def test_ill_posed_rows_fall_back_to_the_last_reliable_value():
    frame = pd.DataFrame({
        "alpha": [0.1, 0.1, 0.0, 0.1, 0.1, 0.1],
        "mu_u": [-0.5, -0.5, 0.0, -1e-9, -0.5, -0.5],
        "Fy": [-2000.0, -1000.0, 0.0, -1e-6, -2000.0, -2000.0],
        "Fz": [4000.0, 4000.0, 4000.0, 4000.0, 0.0, -5.0],  # a lifted wheel at the end
    })
    est = OracleEstimator(("alpha", "mu_u"), reliability=ReliabilitySettings(initial_mu=0.7)).predict(frame)
    np.testing.assert_array_equal(est["reliable"], [True, True, False, False, False, False])
    np.testing.assert_allclose(est["mu_hat"], [1.0, 0.5, 0.5, 0.5, 0.5, 0.5])
    assert np.all(np.isfinite(est.to_numpy(dtype=float)))
    # before any reliable row: the documented initial value
    first = OracleEstimator(("alpha", "mu_u"), reliability=ReliabilitySettings(initial_mu=0.7)).predict(frame.iloc[2:])
    np.testing.assert_allclose(first["mu_hat"], 0.7)


def test_direct_mu_is_kept_unless_unusable():
    frame = pd.DataFrame({
        "alpha": [0.1, 0.1, 0.1, 0.1],
        "mu": [0.8, -0.2, 0.01, 7.0],  # fine, negative, below min_mu, above max_mu
        "Fy": [-2000.0, -2000.0, -20.0, -2000.0],
        "Fz": [4000.0] * 4,
    })
    est = OracleEstimator(("alpha", "mu")).predict(frame)
    np.testing.assert_array_equal(est["reliable"], [True, False, False, False])
    np.testing.assert_allclose(est["mu_hat"], [0.8, 0.8, 0.8, 0.8])
    np.testing.assert_allclose(est["mu_u_hat"], [-0.5 / 0.8, -0.5 / 0.8, -0.005 / 0.8, -0.5 / 0.8], rtol=1e-15)


def test_non_finite_raw_outputs_never_reach_the_result():
    frame = pd.DataFrame({"alpha": [0.1, 0.1], "mu": [0.8, 0.8], "Fy": [-2000.0, -1500.0], "Fz": [4000.0, 4000.0]})

    class Broken(OracleEstimator):
        def raw_estimates(self, signals):
            return {"alpha": np.array([0.1, np.nan]), "mu": np.array([0.8, np.inf]), "mu_u": np.array([-0.6, np.nan])}

    est = Broken(("alpha", "mu")).predict(frame)
    assert np.all(np.isfinite(est[["alpha_hat", "mu_u_hat", "mu_hat"]].to_numpy()))
    np.testing.assert_array_equal(est["reliable"], [True, False])
    assert est["alpha_hat"].iloc[1] == 0.0 and est["mu_hat"].iloc[1] == 0.8
    assert est["mu_u_hat"].iloc[1] == pytest.approx(-1500 / 4000 / 0.8)


def test_fallback_restarts_per_series_even_interleaved():
    reliable = np.array([True, False, False, True, False, False])
    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    codes = np.array([0, 1, 0, 1, 0, 1])  # two series, alternating rows
    np.testing.assert_array_equal(last_where(reliable, values, 9.0, codes), [1.0, 9.0, 1.0, 4.0, 1.0, 4.0])
    np.testing.assert_array_equal(last_where(reliable, values, 9.0, None), [1.0, 1.0, 1.0, 4.0, 4.0, 4.0])
    assert last_where(np.zeros(0, bool), np.zeros(0), 9.0, None).shape == (0,)


def test_missing_or_bad_signals_are_refused():
    frame = pd.DataFrame({"alpha": [0.1], "mu_u": [0.5], "Fy": [-100.0]})
    with pytest.raises(DataError, match=r"mydata: missing column 'Fz'.*oracle"):
        OracleEstimator().predict(frame, data_name="mydata")
    frame["Fz"] = [np.nan]
    with pytest.raises(DataError, match="'Fz' must hold finite numbers"):
        OracleEstimator().predict(frame)
    frame["Fz"] = ["heavy"]
    with pytest.raises(DataError, match="'Fz' must be numeric"):
        OracleEstimator().predict(frame)


def test_settings_are_checked():
    with pytest.raises(ValueError, match="initial_mu"):
        ReliabilitySettings(initial_mu=5.0)
    with pytest.raises(ValueError, match="min_mu"):
        ReliabilitySettings(min_mu=1.0, max_mu=0.5, initial_mu=0.7)
    with pytest.raises(ValueError):
        ReliabilitySettings(typo=1)


finite = st.floats(-1e6, 1e6, allow_nan=False)
anything = st.one_of(finite, st.sampled_from([0.0, -0.0, np.inf, -np.inf, np.nan, 1e-300, 0.049, 0.05, 0.3]))


@settings(max_examples=300, deadline=None)
@given(
    gives=st.sampled_from([("alpha", "mu"), ("alpha", "mu_u"), ("alpha", "mu", "mu_u")]),
    rows=st.lists(st.tuples(anything, anything, anything, finite, finite, st.floats(-100, 1e5)), min_size=1, max_size=12),
    valid=st.booleans(),
)
def test_batch_and_one_sample_agree_bit_for_bit_and_stay_finite(gives, rows, valid):
    arr = np.array(rows, dtype=np.float64)
    raw = {"alpha": arr[:, 0], "mu": arr[:, 1], "mu_u": arr[:, 2]}
    raw = {k: raw[k] for k in gives}
    Fx, Fy, Fz = np.abs(arr[:, 3]) * 0.01, arr[:, 4], arr[:, 5]
    valid_arr = np.full(len(rows), valid)
    cand = candidates(raw, Fx, Fy, Fz, LIMITS, valid_arr)
    fallback = last_where(cand.reliable, cand.mu, LIMITS.initial_mu)
    batch = finish(cand, fallback)
    last = LIMITS.initial_mu
    for i in range(len(rows)):
        one = derive_one({k: float(v[i]) for k, v in raw.items()}, float(Fx[i]), float(Fy[i]), float(Fz[i]),
                         LIMITS, last, valid)
        got = (batch["alpha_hat"][i], batch["mu_u_hat"][i], batch["mu_hat"][i], bool(batch["reliable"][i]))
        assert all(math.isfinite(v) for v in one[:3])
        assert one == got
        if one[3]:
            last = one[2]
