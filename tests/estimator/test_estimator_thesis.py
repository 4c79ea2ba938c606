"""The findings of Pasterkamp (1997) Sec. 5.3.1 and Fig. 5.33, measured on generated data.

Quasi-static slip-angle sweeps of the TVD3 tyre at 2, 4 and 6 kN on a high (1.0) and a low
(0.35) friction level, sensor noise on Fy, Mz and Fz; a network is trained on 2 and 6 kN and
tested on 4 kN, estimating alpha and mu_u (mu derived from mu_u, as the thesis). The load of
each sweep varies +-25 % about its set value, as on a test trailer: with two exact loads the
network's load dependence between them is not determined by the data at all (test errors of
several radians then occur). The thesis found: the error of mu falls as |mu_u| rises (friction
is not observable in adhesion); the error of alpha rises toward total sliding (alpha is not
observable there); mu_u is estimated more accurately than mu; the filter helps. The look-up
table (Sec. 4.2) shows the same trends.
"""

from __future__ import annotations

import numpy as np
import pytest
from estimator_helpers import sweeps, train_network

from ga_nas.estimator import (
    FilterSettings,
    FrictionEstimator,
    LookupSettings,
    LookupTableEstimator,
    evaluate_estimator,
)

NOISE = (100.0, 3.0, 40.0)  # N, N m, N


def weighted(table, column: str, bins: slice) -> float:
    f = table.frame.iloc[bins]
    return float(np.sum(f[column] * f["count"]) / np.sum(f["count"]))


def check_thesis_trends(table, *, alpha_ratio: float) -> None:
    f = table.frame
    assert f["count"].sum() == table.overall["count"] and (f["count"] > 0).all()
    # mu: poor in adhesion, good toward sliding
    low, high = weighted(table, "mu_mean", slice(0, 3)), weighted(table, "mu_mean", slice(7, 10))
    assert low > 4 * high, (low, high)
    trend = np.corrcoef(np.arange(10), f["mu_mean"])[0, 1]
    assert trend < -0.8, f["mu_mean"].tolist()
    # alpha: good in partial sliding, poor toward total sliding
    partial, sliding = weighted(table, "alpha_mean", slice(2, 8)), weighted(table, "alpha_mean", slice(8, 10))
    assert sliding > alpha_ratio * partial, (partial, sliding)
    # mu_u is estimated better than mu where little friction is used
    assert weighted(table, "mu_u_mean", slice(0, 3)) < 0.7 * low
    # the filter improves the friction estimate overall
    assert table.overall["mu_filtered_mean"] < table.overall["mu_mean"]


@pytest.fixture(scope="module")
def data():
    return sweeps(n=201, alpha_max=0.25, load_variation=0.25, noise=NOISE, seed=1)


def test_network_estimator_shows_the_thesis_findings(data):
    net = train_network(data, ("alpha", "mu_u"), hidden=10, epochs=300, seed=1)
    ev = evaluate_estimator(FrictionEstimator(net), data, split="test", filter=FilterSettings())
    assert len(ev.estimates) == int((data["split"] == "test").sum())
    check_thesis_trends(ev.table, alpha_ratio=1.3)
    # and in absolute terms where each is observable
    assert weighted(ev.table, "mu_mean", slice(7, 10)) < 0.05
    assert weighted(ev.table, "alpha_mean", slice(2, 8)) < np.radians(1.5)


def test_lookup_table_shows_the_same_trends(data):
    table = LookupTableEstimator.build(
        "builtin:tvd3", LookupSettings(n_random=60_000, grid_alpha=81, grid_friction=31, n_fy=81, n_mz=81)
    )
    ev = evaluate_estimator(table, data, split="test", filter=FilterSettings())
    check_thesis_trends(ev.table, alpha_ratio=4.0)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_thirty_hidden_nodes_as_the_thesis(seed):
    # the network size the GA chose for the test vehicle (Sec. 5.4.5), on denser sweeps
    data = sweeps(n=401, alpha_max=0.25, load_variation=0.25, noise=NOISE, seed=seed)
    net = train_network(data, ("alpha", "mu_u"), hidden=30, epochs=400, restarts=3, seed=seed)
    ev = evaluate_estimator(FrictionEstimator(net), data, split="test", filter=FilterSettings())
    check_thesis_trends(ev.table, alpha_ratio=1.05)
