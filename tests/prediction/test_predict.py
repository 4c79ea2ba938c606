"""ga-nas predict and the generic evaluate: any network, any signals; errors name file and column."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from ga_nas.encoding import Architecture
from ga_nas.models import Network, save_network
from ga_nas.models.scaling import Scaler
from ga_nas.prediction import evaluate_outputs, predict_frame, regression_metrics


def _network(inputs, outputs, seed=0):
    arch = Architecture(tuple(inputs), tuple(outputs), (3,), ("tanh",), "linear")
    rng = np.random.default_rng(seed)
    n_in, n_out = len(inputs), len(outputs)
    x = rng.uniform(-2, 2, size=(50, n_in))
    y = rng.uniform(-1, 1, size=(50, n_out))
    theta = rng.normal(size=arch.n_params)
    return Network.from_parameters(arch, Scaler.fit("minmax", x), Scaler.fit("minmax", y), theta)


@pytest.fixture
def files(tmp_path):
    net = _network(["x1", "Fy_Fz"], ["y"])
    save_network(net, tmp_path / "model")
    rng = np.random.default_rng(1)
    n = 40
    frame = pd.DataFrame({
        "x1": rng.uniform(-1, 1, n), "Fy": rng.uniform(-3000, 3000, n), "Fz": rng.uniform(2000, 6000, n),
        "y": rng.uniform(-1, 1, n), "split": ["train"] * 20 + ["val"] * 10 + ["test"] * 10,
    })
    frame.to_csv(tmp_path / "data.csv", index=False)
    return net, tmp_path / "model", tmp_path / "data.csv", frame


def test_regression_metrics_against_closed_forms():
    t = np.array([1.0, 2.0, 3.0, 4.0])
    p = np.array([1.5, 2.0, 2.0, 4.0])
    m = regression_metrics(t, p)
    assert m["n"] == 4
    assert m["rmse"] == pytest.approx(np.sqrt((0.25 + 1.0) / 4))
    assert m["mae"] == pytest.approx(1.5 / 4)
    assert m["r2"] == pytest.approx(1 - 1.25 / 5.0)  # SST = 2.25 + 0.25 + 0.25 + 2.25
    assert regression_metrics(t, t)["r2"] == 1.0 and regression_metrics(t, t)["rmse"] == 0.0
    assert regression_metrics([2.0, 2.0], [1.0, 3.0])["r2"] is None  # no variance to explain


def test_predict_writes_the_data_and_the_outputs_with_derived_inputs(cli, files, tmp_path):
    net, model, data, frame = files
    code, out, err = cli("predict", model, data, "--out", tmp_path / "p.parquet")
    assert code == 0, err
    written = pd.read_parquet(tmp_path / "p.parquet")
    assert list(written.columns) == [*frame.columns, "y_hat"]
    want = net.predict(np.column_stack([frame["x1"], frame["Fy"] / frame["Fz"]]))[:, 0]
    np.testing.assert_allclose(written["y_hat"], want, rtol=0, atol=1e-12)


def test_predict_refuses_bad_inputs_and_writes_nothing(cli, files, tmp_path):
    net, model, data, frame = files
    frame.drop(columns="Fz").to_csv(tmp_path / "lacking.csv", index=False)
    code, _, err = cli("predict", model, tmp_path / "lacking.csv", "--out", tmp_path / "p.csv")
    assert code == 2 and "missing column 'Fz'" in err and "lacking.csv" in err
    frame.assign(y_hat=0.0).to_csv(tmp_path / "clash.csv", index=False)
    code, _, err = cli("predict", model, tmp_path / "clash.csv", "--out", tmp_path / "p.csv")
    assert code == 2 and "'y_hat'" in err
    code, _, err = cli("predict", tmp_path / "nothing", data, "--out", tmp_path / "p.csv")
    assert code == 2 and "no such model folder" in err
    code, _, err = cli("predict", model, data, "--out", tmp_path / "p.txt")
    assert code == 2 and "p.txt" in err
    assert not (tmp_path / "p.csv").exists()
    (tmp_path / "p.csv").write_text("keep")
    code, _, err = cli("predict", model, data, "--out", tmp_path / "p.csv")
    assert code == 2 and "--force" in err and (tmp_path / "p.csv").read_text() == "keep"


def test_evaluate_any_network_per_output_and_split(cli, files, tmp_path):
    net, model, data, frame = files
    code, out, err = cli("evaluate", model, data, "--json", "--out", tmp_path / "ev")
    assert code == 0, err
    report = json.loads(out)
    assert report["kind"] == "network" and report["outputs"]["outputs"] == ["y"]
    assert list(report["outputs"]["metrics"]) == ["train", "val", "test", "all"]
    pred = predict_frame(net, frame)["y_hat"]
    for split, rows in (("train", slice(0, 20)), ("test", slice(30, 40)), ("all", slice(None))):
        want = regression_metrics(frame["y"][rows], pred[rows])
        assert report["outputs"]["metrics"][split]["y"] == pytest.approx(want)
    csv = pd.read_csv(tmp_path / "ev" / "metrics.csv")
    assert list(csv.columns) == ["split", "output", "unit", "n", "rmse", "mae", "r2"] and len(csv) == 4
    evaluation = evaluate_outputs(net, frame)
    assert evaluation.metrics == report["outputs"]["metrics"]
    code, _, err = cli("evaluate", model, data, "--baseline", "lookup")
    assert code == 2 and "friction models" in err
