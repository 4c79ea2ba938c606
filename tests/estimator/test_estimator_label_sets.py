"""``ga-nas evaluate --labels exact|measured`` (issue 19 point 4): data made with inexact friction
labels keeps the exact ones as ``<label>_exact``; evaluation scores against either."""

from __future__ import annotations

import json

import pytest
from estimator_helpers import sweeps, train_network


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    from ga_nas.models import save_network

    folder = tmp_path_factory.mktemp("labels")
    data = sweeps(n=41, seed=4)
    net = train_network(data, ("alpha", "mu_u"), hidden=4, epochs=40, seed=2)
    model = save_network(net, folder / "model")
    exact = folder / "exact.parquet"
    data.to_parquet(exact, index=False)
    measured = data.assign(mu_exact=data["mu"], mu=data["mu"] + 0.1)  # every label 0.1 too high
    inexact = folder / "inexact.parquet"
    measured.to_parquet(inexact, index=False)
    return model, exact, inexact


def _mu_bins(cli, *args):
    code, stdout, err = cli("evaluate", *map(str, args), "--json", "--no-filter")
    assert code == 0, err
    return [b["mu"] for b in json.loads(stdout)["bins"] if b["count"]]


def test_evaluate_scores_against_the_exact_or_the_measured_labels(cli, files):
    model, exact, inexact = files
    truth = _mu_bins(cli, model, exact)
    assert _mu_bins(cli, model, inexact, "--labels", "exact") == truth
    assert _mu_bins(cli, model, inexact, "--labels", "measured") != truth
    assert _mu_bins(cli, model, inexact) == _mu_bins(cli, model, inexact, "--labels", "measured")


def test_exact_labels_of_data_without_them_are_refused(cli, files):
    model, exact, _ = files
    code, _, err = cli("evaluate", str(model), str(exact), "--labels", "exact")
    assert code == 2 and "no <label>_exact column" in err
    code, _, err = cli("evaluate", str(model), str(exact), "--labels", "true")
    assert code == 2 and "allowed are measured, exact" in err
