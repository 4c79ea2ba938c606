"""Inputs far outside the training range: one warning per column naming it, its range in the data
and the training range, in predict, evaluate and estimate; the results do not change."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from ga_nas.encoding import Architecture
from ga_nas.models import Network, save_network
from ga_nas.models.ranges import FAR_OUTSIDE, InputRangeWarning, outside_training_range
from ga_nas.models.scaling import Scaler


def _network(kind="minmax"):
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu_u"), (3,), ("tanh",), "linear")
    rng = np.random.default_rng(0)
    x = np.column_stack([np.linspace(-4000, 4000, 50), np.linspace(-80, 80, 50), np.full(50, 4000.0)])
    y = np.column_stack([rng.uniform(-0.2, 0.2, 50), rng.uniform(-1, 1, 50)])
    return Network.from_parameters(arch, Scaler.fit(kind, x), Scaler.fit(kind, y), rng.normal(size=arch.n_params))


def _data(n=20, scale=1.0):
    rng = np.random.default_rng(1)
    frame = pd.DataFrame({"Fy": rng.uniform(-3000, 3000, n) * scale, "Mz": rng.uniform(-50, 50, n),
                          "Fz": rng.uniform(3000, 5000, n), "alpha": rng.uniform(-0.1, 0.1, n),
                          "mu": np.full(n, 0.9), "split": ["test"] * n})
    frame["mu_u"] = frame["Fy"] / (0.9 * frame["Fz"])
    return frame


def test_only_columns_far_outside_are_named():
    net = _network()
    x = _data()[["Fy", "Mz", "Fz"]].to_numpy()
    assert outside_training_range(net, x) == []  # Fz is constant in training: never judged
    # just beyond the range is not far; beyond half the range's width is
    edge = x.copy()
    edge[0, 0] = 4000 + 0.99 * FAR_OUTSIDE * 8000
    assert outside_training_range(net, edge) == []
    edge[0, 0] = 4000 + 1.01 * FAR_OUTSIDE * 8000
    (message,) = outside_training_range(net, edge)
    assert message.startswith("column 'Fy' spans [") and "trained on ([-4000, 4000]; 1 of 20 rows)" in message
    big = x * np.array([1e6, 1e3, 1.0])
    messages = outside_training_range(net, big)
    assert [m.split()[1] for m in messages] == ["'Fy'", "'Mz'"]
    (standard,) = outside_training_range(_network("standard"), x * np.array([1e6, 1, 1]))
    assert "column 'Fy'" in standard and "mean " in standard and "std " in standard


def test_predict_evaluate_and_estimate_warn_once_per_column_and_give_the_same_numbers(tmp_path, cli):
    from ga_nas.estimator import FrictionEstimator
    from ga_nas.prediction import predict_frame

    folder = save_network(_network(), tmp_path / "model", extra={"utilisation": "lateral"})
    data = _data(scale=1e6)
    data.to_csv(tmp_path / "big.csv", index=False)
    net = _network()
    with pytest.warns(InputRangeWarning, match=r"big: column 'Fy' spans \[.*\], far outside .*\[-4000, 4000\]"):
        predicted = predict_frame(net, data, "big")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        np.testing.assert_array_equal(predicted["alpha_hat"], net.predict(data[["Fy", "Mz", "Fz"]].to_numpy())[:, 0])
    estimator = FrictionEstimator.load(folder)
    with pytest.warns(InputRangeWarning, match="column 'Fy'"):
        estimator.predict(data, data_name="big")
    for args in (("predict", folder, tmp_path / "big.csv", "--out", tmp_path / "p.csv"),
                 ("estimate", folder, tmp_path / "big.csv", "--out", tmp_path / "e.csv"),
                 ("evaluate", folder, tmp_path / "big.csv")):
        code, _, err = cli(*args)
        lines = err.strip().splitlines()
        assert code == 0 and len(lines) == 1, err
        assert lines[0].startswith(f"ga-nas: warning: {tmp_path / 'big.csv'}: column 'Fy' spans"), err
    written = pd.read_csv(tmp_path / "p.csv")
    np.testing.assert_allclose(written["alpha_hat"], predicted["alpha_hat"], rtol=1e-15, atol=0)
    # data inside the range: not a word
    _data().to_csv(tmp_path / "ok.csv", index=False)
    code, _, err = cli("predict", folder, tmp_path / "ok.csv", "--out", tmp_path / "q.csv")
    assert code == 0 and err == ""
