"""The study's statistics (Wilson, quartiles) and its plan (seeds, identity, baselines)."""

from __future__ import annotations

import statistics

import pytest
from run_helpers import small_config

from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.errors import ConfigError
from ga_nas.study.plan import Baseline, baseline_config, study_hash, study_seeds
from ga_nas.study.stats import summary, wilson


@pytest.mark.parametrize("k, n, low, high", [
    (10, 10, 0.7224672, 1.0),       # the normal approximation would say [1, 1]
    (0, 10, 0.0, 0.2775328),
    (5, 10, 0.2365931, 0.7634069),
    (7, 10, 0.3967781, 0.8922087),
])
def test_wilson_interval(k, n, low, high):
    assert wilson(k / n, n) == pytest.approx((low, high), abs=1e-7)


@pytest.mark.parametrize("n", range(1, 41))
def test_the_interval_holds_the_share_exactly_at_zero_and_at_one(n):
    """10 of 10 gave high = 0.9999999999999999 < share = 1.0, which a study's figure could not
    draw (a negative error bar: the study ended with a traceback after its runs)."""
    from ga_nas.study.figures import inputs_figure  # noqa: F401  (the figure takes what the rows give)

    for k in range(n + 1):
        low, high = wilson(k / n, n)
        assert 0.0 <= low <= k / n <= high <= 1.0
    assert wilson(1.0, n)[1] == 1.0 and wilson(0.0, n)[0] == 0.0


def test_summary_is_the_type_7_quartiles_and_skips_missing_values():
    values = [0.3, 0.1, 0.7, 0.2, 0.9, None, float("nan")]
    s = summary(values)
    q1, median, q3 = statistics.quantiles([0.3, 0.1, 0.7, 0.2, 0.9], n=4, method="inclusive")
    assert (s["n"], s["q1"], s["median"], s["q3"], s["min"], s["max"]) == pytest.approx((5, q1, median, q3, 0.1, 0.9))
    assert summary([None])["median"] is None


def test_the_seeds_are_the_configs_seed_plus_i():
    assert study_seeds(small_config(), 4) == (11, 12, 13, 14)
    for bad in (0, -1, True, 2.0):
        with pytest.raises(ConfigError, match="'seeds' .*: a study needs at least one seed"):
            study_seeds(small_config(), bad)


def test_the_study_hash_ignores_where_the_work_runs_only():
    base = study_hash(small_config())
    assert study_hash(small_config(**{"runner.workers": 1, "runner.backend": "inline"})) == base
    assert study_hash(small_config(**{"ga.generations": 5})) != base  # unlike a run's resume
    assert study_hash(small_config(seed=12)) != base


def test_a_baseline_config_holds_one_network_and_trains_it_once():
    config = small_config()
    fixed = baseline_config(config, Baseline((3, 1), "logistic", "tanh"))
    layout = GenomeLayout.from_config(fixed.encoding, fixed.data.inputs, fixed.data.outputs)
    assert layout.length == 0 and layout.n_architectures == 1
    assert layout.decode("") == Architecture(["Fy", "Mz", "Fz"], ["alpha", "mu_u"], [3, 1], ["logistic", "logistic"], "tanh")
    assert (fixed.ga.population, fixed.ga.generations, fixed.seed) == (2, 1, config.seed)
    assert fixed.training == config.training and fixed.data.split == config.data.split
    subset = Baseline((2,), inputs=("Fy",))
    assert subset.slug(config) == "Fy-1-2tanh-2linear"
    assert baseline_config(config, subset).data.inputs == ["Fy"]
    with pytest.raises(ConfigError, match="input\\(s\\) Fx are not candidates"):
        Baseline((2,), inputs=("Fx",)).architecture(config)
