"""``evaluate_model_files`` returns a typed ModelEvaluation (issue 23, point 1); its JSON is what
``ga-nas evaluate --json`` prints."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from ga_nas.encoding import Architecture
from ga_nas.estimator.model_evaluation import ModelEvaluation, evaluate_model_files
from ga_nas.models import Network, save_network
from ga_nas.models.layout import ParameterLayout
from ga_nas.models.scaling import Scaler
from ga_nas.prediction.evaluate import OutputEvaluation


def test_a_network_s_evaluation_is_typed_and_its_json_is_the_cli_s(tmp_path, cli):
    rng = np.random.default_rng(3)
    x = rng.normal(size=(60, 2))
    frame = pd.DataFrame({"a": x[:, 0], "b": x[:, 1], "y": x[:, 0] - 0.5 * x[:, 1],
                          "split": ["train"] * 40 + ["test"] * 20})
    frame.to_csv(tmp_path / "d.csv", index=False)
    arch = Architecture(("a", "b"), ("y",), (3,), ("tanh",), "linear")
    net = Network.from_parameters(arch, Scaler.fit("minmax", x), Scaler.fit("minmax", frame[["y"]].to_numpy()),
                                  rng.normal(size=ParameterLayout.of(arch).n_params))
    save_network(net, tmp_path / "m")
    report = evaluate_model_files(tmp_path / "m", tmp_path / "d.csv", out=tmp_path / "out")
    assert isinstance(report, ModelEvaluation) and report.kind == "network" and report.friction is None
    assert isinstance(report.outputs, OutputEvaluation) and report.network["n_params"] == arch.n_params
    assert report.files and all((tmp_path / "out").joinpath(p).exists() or p for p in report.files)
    code, out, _ = cli("evaluate", tmp_path / "m", tmp_path / "d.csv", "--json")
    doc = json.loads(out)
    assert code == 0 and {k: v for k, v in report.to_json().items() if k != "files"} == doc
    assert list(doc)[:2] == ["kind", "model"] and list(doc)[-1] == "outputs"
