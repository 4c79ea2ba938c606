"""The weighted moving-average filter of Sec. 5.4.4: weights, threshold, buffer, batch == stream."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.errors import ConfigError
from ga_nas.estimator import FilterSettings, MovingAverageFilter, filter_batch

# (mu_hat, mu_u_hat, reliable) and, by hand, the filtered value and whether it was accepted,
# for N = 3, threshold 0.3, initial 1.0
HAND = [
    (0.9, 0.1, True, 1.0, False),  # below the threshold: the initial value
    (0.8, 0.5, True, 0.8, True),  # buffer (w, mu): (0.5, 0.8)
    (0.6, -0.4, True, (0.5 * 0.8 + 0.4 * 0.6) / 0.9, True),  # the weight is |mu_u|
    (0.2, 0.3, True, (0.5 * 0.8 + 0.4 * 0.6) / 0.9, False),  # not *above* the threshold: holds
    (0.5, 1.0, True, (0.4 + 0.24 + 0.5) / 1.9, True),  # buffer full
    (1.0, 0.6, True, (0.24 + 0.5 + 0.6) / 2.0, True),  # the oldest (0.5, 0.8) drops out
    (0.4, 0.9, False, (0.24 + 0.5 + 0.6) / 2.0, False),  # unreliable: holds
]
SETTINGS = FilterSettings(length=3, threshold=0.3, initial=1.0)


def test_hand_computed_example_online_and_batch():
    online = MovingAverageFilter(SETTINGS)
    got = [online.update(mu, mu_u, ok) for mu, mu_u, ok, _, _ in HAND]
    for (value, accepted), (*_, want, want_acc) in zip(got, HAND, strict=True):
        assert value == pytest.approx(want, rel=1e-15)
        assert accepted is want_acc
    mu, mu_u, ok = (np.array([h[i] for h in HAND]) for i in range(3))
    filtered, accepted = filter_batch(mu, mu_u, ok.astype(bool), SETTINGS)
    np.testing.assert_array_equal(filtered, [g[0] for g in got])
    np.testing.assert_array_equal(accepted, [h[4] for h in HAND])
    assert online.n_buffered == 3
    online.reset()
    assert online.value == 1.0 and online.n_buffered == 0


def test_holds_while_utilisation_stays_below_threshold():
    rng = np.random.default_rng(3)
    mu = rng.uniform(0.2, 1.2, 500)
    mu_u = np.r_[rng.uniform(0.4, 1.0, 50), rng.uniform(-0.3, 0.3, 400), rng.uniform(0.4, 1.0, 50)]
    filtered, accepted = filter_batch(mu, mu_u, None, FilterSettings(length=10))
    assert accepted[:50].all() and not accepted[50:450].any()
    assert np.all(filtered[50:450] == filtered[49])
    assert not np.all(filtered[450:] == filtered[49])
    # the value after 50 accepted samples is the |mu_u|-weighted mean of the last 10 of them
    w, m = np.abs(mu_u[40:50]), mu[40:50]
    assert filtered[49] == pytest.approx(np.sum(w * m) / np.sum(w), rel=1e-14)


def test_initial_value_before_anything_is_accepted():
    filtered, accepted = filter_batch(np.full(5, 0.4), np.full(5, 0.1), None, FilterSettings(initial=0.8))
    np.testing.assert_array_equal(filtered, 0.8)
    assert not accepted.any()
    empty, _ = filter_batch(np.zeros(0), np.zeros(0), None, FilterSettings())
    assert empty.shape == (0,)


def test_series_restart_the_filter():
    mu = np.array([0.8, 0.3, 0.8, 0.3, 0.8, 0.3])
    mu_u = np.full(6, 0.9)
    codes = np.array([0, 1, 0, 1, 0, 1])  # two wheels, interleaved
    filtered, _ = filter_batch(mu, mu_u, None, FilterSettings(length=5), codes=codes)
    np.testing.assert_allclose(filtered, mu, rtol=1e-15)  # each series sees only its own values
    mixed, _ = filter_batch(mu, mu_u, None, FilterSettings(length=5))
    assert not np.allclose(mixed, mu)


@settings(max_examples=150, deadline=None)
@given(
    length=st.integers(1, 40),
    threshold=st.sampled_from([0.0, 0.3, 0.6]),
    n=st.integers(0, 300),
    n_series=st.integers(1, 4),
    seed=st.integers(0, 2**32 - 1),
)
def test_batch_and_stream_agree_exactly(length, threshold, n, n_series, seed):
    rng = np.random.default_rng(seed)
    mu = rng.uniform(0.05, 1.5, n)
    mu_u = rng.uniform(-1.1, 1.1, n) * rng.choice([0.0, 1.0], n, p=[0.1, 0.9])
    reliable = rng.random(n) > 0.2
    codes = rng.integers(0, n_series, n)
    cfg = FilterSettings(length=length, threshold=threshold, initial=0.9)
    filtered, accepted = filter_batch(mu, mu_u, reliable, cfg, codes=codes)
    streams = {c: MovingAverageFilter(cfg) for c in range(n_series)}
    for i in range(n):
        value, acc = streams[int(codes[i])].update(float(mu[i]), float(mu_u[i]), bool(reliable[i]))
        assert value == filtered[i]  # bit for bit
        assert acc == accepted[i]


def test_filter_settings_from_the_command_line():
    from ga_nas.cli.parse import filter_settings

    assert filter_settings("15,0.25") == FilterSettings(length=15, threshold=0.25)
    assert filter_settings("7") == FilterSettings(length=7)
    for bad, message in (("x,0.3", "integer"), ("10,abc", "number"), ("0,0.3", "length"), ("1,2,3", "N,THRESHOLD"),
                         ("10,-1", "threshold")):
        with pytest.raises(ConfigError, match=message):
            filter_settings(bad)
