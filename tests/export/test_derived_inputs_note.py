"""An exported graph with a derived input (Fy_Fz) says the caller computes it; predict does."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd


def test_the_onnx_export_lists_its_derived_inputs_and_predict_computes_them(cli, tmp_path, monkeypatch):
    from ga_nas.export.onnx_graph import run_onnx

    rng = np.random.default_rng(0)
    n = 120
    Fz = rng.uniform(2000, 6000, n)
    Fy = rng.uniform(-0.9, 0.9, n) * Fz
    pd.DataFrame({"Fy": Fy, "Fz": Fz, "y": 2.0 * Fy / Fz}).to_csv(tmp_path / "d.csv", index=False)
    (tmp_path / "c.yaml").write_text(
        "name: derived\nseed: 1\n"
        "data: {path: d.csv, inputs: [Fy_Fz], outputs: [y], split: {fractions: [0.6, 0.2, 0.2]}}\n"
        "encoding: {select_inputs: false, hidden1: {max: 0}, hidden2: {max: 0}, activations: {output: [linear]}}\n"
        "training: {epochs: 20}\nga: {population: 2, generations: 1, immigrants: 0}\nrunner: {backend: inline}\n"
    )
    monkeypatch.chdir(tmp_path)
    assert cli("run", "c.yaml", "--run-dir", "r")[0] == 0
    code, out, err = cli("export", "r", "--out", "m", "--format", "safetensors,onnx")
    assert code == 0, err
    assert "takes Fy_Fz = Fy / Fz as input" in out
    doc = json.loads((tmp_path / "m" / "model.json").read_text())
    assert doc["exports"]["onnx"]["derived_inputs"] == {"Fy_Fz": "Fy / Fz"}
    assert cli("predict", "m", "d.csv", "--out", "p.csv")[0] == 0
    predicted = pd.read_csv(tmp_path / "p.csv")["y_hat"].to_numpy()
    graph = (tmp_path / "m" / "model.onnx").read_bytes()
    by_hand = run_onnx(graph, (Fy / Fz)[:, None])[:, 0]  # the caller divides, as the note says
    np.testing.assert_allclose(predicted, by_hand, rtol=0, atol=1e-12)
