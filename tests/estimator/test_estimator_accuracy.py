"""Accuracy by utilisation (Fig. 5.33): the bins, their statistics, JSON, CSV and the plot."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from ga_nas.cli.app import flag_of
from ga_nas.errors import DataError
from ga_nas.estimator import accuracy_by_utilisation, plot_accuracy
from ga_nas.estimator.accuracy import tables_frame, true_utilisation, write_csv


def frames(mu_u, err_alpha, err_mu_u, err_mu, err_filtered=None):
    mu_u = np.asarray(mu_u, dtype=float)
    truth = pd.DataFrame({"alpha": np.zeros_like(mu_u), "mu": np.full_like(mu_u, 0.5), "mu_u": mu_u})
    est = pd.DataFrame({"alpha_hat": np.asarray(err_alpha, float), "mu_u_hat": mu_u + np.asarray(err_mu_u, float),
                        "mu_hat": 0.5 - np.asarray(err_mu, float)})
    if err_filtered is not None:
        est["mu_filtered"] = 0.5 + np.asarray(err_filtered, float)
    return truth, est


def test_bins_counts_means_and_stds():
    # |mu_u| = 0.05 (bin 0), 0.3 exactly (bin 3, closed below), -0.35 (bin 3), 0.99, 1.0 and 1.2
    # (the last bin takes everything >= 1)
    mu_u = [0.05, 0.3, -0.35, 0.99, 1.0, 1.2]
    truth, est = frames(mu_u, [0.01, 0.02, 0.04, 0.1, 0.2, 0.3], [0.0] * 6, [0.5, 0.1, 0.3, 0.0, 0.0, 0.03],
                        [0.2, 0.0, 0.0, 0.01, 0.01, 0.01])
    table = accuracy_by_utilisation(truth, est)
    f = table.frame
    assert f["count"].tolist() == [1, 0, 0, 2, 0, 0, 0, 0, 0, 3]
    np.testing.assert_allclose(f["lo"], np.arange(10) / 10)
    np.testing.assert_allclose(f["hi"], np.arange(1, 11) / 10)
    assert f.loc[3, "alpha_mean"] == pytest.approx(0.03) and f.loc[3, "alpha_std"] == pytest.approx(0.01)
    assert f.loc[9, "alpha_mean"] == pytest.approx(0.2) and f.loc[9, "alpha_std"] == pytest.approx(np.std([0.1, 0.2, 0.3]))
    assert f.loc[3, "mu_mean"] == pytest.approx(0.2) and f.loc[9, "mu_mean"] == pytest.approx(0.01)
    assert f.loc[0, "mu_filtered_mean"] == pytest.approx(0.2)
    assert np.isnan(f.loc[1, "alpha_mean"])  # empty bin
    assert table.overall["count"] == 6
    assert table.overall["alpha_mean"] == pytest.approx(np.mean([0.01, 0.02, 0.04, 0.1, 0.2, 0.3]))

    doc = json.loads(json.dumps(table.to_dict(), allow_nan=False))  # strict JSON: no NaN
    bins = doc["bins"]
    assert len(bins) == 10
    assert bins[3] == {
        "lo": 0.3, "hi": 0.4, "count": 2,
        "alpha": {"mean": pytest.approx(0.03), "std": pytest.approx(0.01)},
        "mu_u": {"mean": 0.0, "std": 0.0},
        "mu": {"mean": pytest.approx(0.2), "std": pytest.approx(0.1)},
        "filtered": {"mu": {"mean": 0.0, "std": 0.0}},
    }
    assert bins[1]["alpha"] == {"mean": None, "std": None}
    assert bins[9]["includes_above"] is True and "includes_above" not in bins[8]
    assert ">= 1" in doc["note"]


def test_unfiltered_tables_have_no_filtered_figures():
    truth, est = frames([0.5, 0.6], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    table = accuracy_by_utilisation(truth, est, n_bins=5)
    assert not table.filtered and "mu_filtered_mean" not in table.frame.columns
    assert "filtered" not in table.bins()[2] and len(table.bins()) == 5


def test_true_utilisation_from_the_forces_when_there_is_no_column():
    frame = pd.DataFrame({"Fx": [300.0, 0.0], "Fy": [-400.0, 200.0], "Fz": [1000.0, 1000.0], "mu": [1.0, 0.5]})
    np.testing.assert_allclose(true_utilisation(frame), [-0.5, 0.4])
    with pytest.raises(DataError, match="needs a 'mu_u' column, or 'Fy'"):
        true_utilisation(frame.drop(columns="Fy"), "d.csv")
    truth, est = frames([0.5], [0.0], [0.0], [0.0])
    with pytest.raises(DataError, match="missing column 'alpha'"):
        accuracy_by_utilisation(truth.drop(columns="alpha"), est)


def test_csv_and_png(tmp_path):
    rng = np.random.default_rng(0)
    mu_u = rng.uniform(-1.1, 1.1, 500)
    truth, est = frames(mu_u, rng.random(500) * 0.01, rng.random(500) * 0.05, rng.random(500) * 0.2,
                        rng.random(500) * 0.1)
    tables = {"net": accuracy_by_utilisation(truth, est), "lookup": accuracy_by_utilisation(truth, est)}
    write_csv(tables, tmp_path / "a.csv")
    back = pd.read_csv(tmp_path / "a.csv")
    assert back["estimator"].tolist() == ["net"] * 10 + ["lookup"] * 10
    pd.testing.assert_frame_equal(back.drop(columns="estimator"), tables_frame(tables).drop(columns="estimator"),
                                  check_dtype=False)
    plot_accuracy(tables, tmp_path / "a.png")
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "a.png"]  # no temporary files left


def test_split_selection():
    from ga_nas.errors import ConfigError
    from ga_nas.prediction.selection import select_split

    frame = pd.DataFrame({"x": [1, 2, 3], "split": ["train", "test", "test"]})
    assert select_split(frame, "test")["x"].tolist() == [2, 3]
    assert len(select_split(frame, "all")) == 3
    with pytest.raises(DataError, match="no rows labelled 'val'"):
        select_split(frame, "val")
    with pytest.raises(DataError, match="choose 'all' for 'split'") as info:
        select_split(frame.drop(columns="split"), "test", "d.csv")
    assert info.value.render(flag_of).endswith("choose 'all' for --split")
    with pytest.raises(ConfigError, match="allowed are train, val, test"):
        select_split(frame, "holdout")


def test_the_legend_covers_no_line_of_the_figure():
    """The errors grow with |mu_u|, so every panel's lines end at its top right, where a legend
    inside the mu panel sat; the legend is under the panels now."""
    from figure_checks import points_under_legends

    from ga_nas.estimator.accuracy import accuracy_figure

    rng = np.random.default_rng(1)
    mu_u = rng.uniform(-1.1, 1.1, 600)
    grow = np.abs(mu_u)
    truth, est = frames(mu_u, grow * 0.01, grow * 0.05, grow * 0.2 * rng.random(600), grow * 0.1)
    tables = {"runs/x/export": accuracy_by_utilisation(truth, est), "baseline: lookup": accuracy_by_utilisation(truth, est)}
    fig = accuracy_figure(tables, title="t")
    assert points_under_legends(fig) == []
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()][:4] == [
        "runs/x/export mean", "runs/x/export mean + std", "runs/x/export (filtered) mean",
        "runs/x/export (filtered) mean + std"]
    assert len(legend.get_texts()) == 8
