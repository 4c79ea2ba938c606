"""Outputs scaled into the range of the output activation (Pasterkamp Sec. 4.3.5), recorded in
model.json and inverted by the network, its torch modules and every export; old files load."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ga_nas.encoding import Architecture
from ga_nas.errors import ModelFileError
from ga_nas.models import Network, ParameterLayout, ScaledMLP, Scaler, load_network, save_network
from ga_nas.models.scaling import OUTPUT_RANGES, output_scaler

RNG = np.random.default_rng(4)
X = RNG.normal(size=(50, 2)) * np.array([2000.0, 30.0])
Y = RNG.uniform(0.05, 1.2, size=(50, 2))


@pytest.mark.parametrize(("activation", "lo", "hi"), [("logistic", 0.1, 0.9), ("tanh", -0.8, 0.8), ("linear", -1.0, 1.0)])
def test_training_targets_fill_the_activations_range(activation, lo, hi):
    scaler = output_scaler("minmax", Y, activation)
    s = scaler.transform(Y)
    np.testing.assert_allclose(s.min(axis=0), lo, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.max(axis=0), hi, rtol=0, atol=1e-15)
    np.testing.assert_allclose(scaler.inverse(s), Y, rtol=1e-15, atol=1e-15)
    assert scaler.range == (lo, hi) == OUTPUT_RANGES[activation]


def test_a_bounded_output_is_minmax_scaled_even_with_standard_inputs():
    assert output_scaler("standard", Y, "linear").kind == "standard"
    scaler = output_scaler("standard", Y, "logistic")
    assert scaler.kind == "minmax" and scaler.range == (0.1, 0.9)
    arch = Architecture(("Fy", "Mz"), ("mu", "alpha"), (4,), ("tanh",), "logistic")
    theta = RNG.normal(size=ParameterLayout.of(arch).n_params)
    net = Network.from_parameters(arch, Scaler.fit("standard", X), scaler, theta)
    with pytest.raises(ValueError, match="same kind"):
        Network.from_parameters(arch.__class__(arch.inputs, arch.outputs, (4,), ("tanh",), "linear"),
                                Scaler.fit("standard", X), scaler, theta)
    assert net.output_scaler.kind == "minmax"


def _logistic_network() -> Network:
    arch = Architecture(("Fy", "Mz"), ("mu", "alpha"), (5,), ("tanh",), "logistic")
    theta = RNG.normal(size=ParameterLayout.of(arch).n_params)
    return Network.from_parameters(arch, Scaler.fit("minmax", X), output_scaler("minmax", Y, "logistic"), theta)


def test_model_json_records_the_range_and_the_files_round_trip(tmp_path: Path):
    net = _logistic_network()
    save_network(net, tmp_path / "m")
    doc = json.loads((tmp_path / "m" / "model.json").read_text())
    assert doc["scaling"]["outputs"]["range"] == [0.1, 0.9] and doc["scaling"]["outputs_kind"] == "minmax"
    back = load_network(tmp_path / "m")
    assert back.same_as(net)
    np.testing.assert_array_equal(back.predict(X), net.predict(X))
    # by hand from model.json: s in (0.1, 0.9) maps back to [min, max] of the targets
    s = net.predict_scaled(net.input_scaler.transform(X))
    lo, hi = np.array(doc["scaling"]["outputs"]["min"]), np.array(doc["scaling"]["outputs"]["max"])
    np.testing.assert_allclose(net.predict(X), lo + (s - 0.1) / 0.8 * (hi - lo), rtol=1e-13)


def test_a_model_json_without_a_range_is_read_as_minus_one_to_one(tmp_path: Path):
    """Exports written before the range was recorded: [-1, 1] and the inputs' kind."""
    arch = Architecture(("Fy", "Mz"), ("mu",), (3,), ("tanh",), "logistic")
    theta = RNG.normal(size=ParameterLayout.of(arch).n_params)
    old = Network.from_parameters(arch, Scaler.fit("minmax", X), Scaler.fit("minmax", Y[:, :1]), theta)
    save_network(old, tmp_path / "m")
    path = tmp_path / "m" / "model.json"
    doc = json.loads(path.read_text())
    del doc["model_json_sha256"]  # nor did ga-nas record the digest of model.json then
    for group in ("inputs", "outputs"):
        del doc["scaling"][group]["range"]
    del doc["scaling"]["outputs_kind"]
    path.write_text(json.dumps(doc))
    back = load_network(tmp_path / "m")
    assert back.output_scaler.range == (-1.0, 1.0) and back.same_as(old)
    s = old.predict_scaled(old.input_scaler.transform(X))
    lo, hi = Y[:, :1].min(axis=0), Y[:, :1].max(axis=0)
    np.testing.assert_allclose(back.predict(X), (s + 1) / 2 * (hi - lo) + lo, rtol=1e-13)
    # a bad range is refused with the key named
    doc["scaling"]["outputs"]["range"] = [0.9, 0.1]
    path.write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match=r"scaling\.outputs: .*lo < hi"):
        load_network(tmp_path / "m")


@pytest.mark.filterwarnings("ignore:`torch.jit.load` is deprecated:DeprecationWarning")
def test_torch_torchscript_and_onnx_invert_the_range():
    import torch

    from ga_nas.export.onnx_graph import onnx_bytes, run_onnx
    from ga_nas.export.torchscript import run_torchscript, torchscript_bytes

    net = _logistic_network()
    y = net.predict(X)
    with torch.no_grad():
        np.testing.assert_allclose(ScaledMLP.from_network(net, dtype=torch.float64)(torch.from_numpy(X)).numpy(), y, rtol=1e-12)
    np.testing.assert_allclose(run_torchscript(torchscript_bytes(net, {}), X), y, rtol=1e-12)
    np.testing.assert_allclose(run_onnx(onnx_bytes(net, {}), X), y, rtol=1e-12)


def test_the_estimators_forward_pass_inverts_the_range():
    from ga_nas.estimator.forward import LeanMLP

    net = _logistic_network()
    np.testing.assert_allclose(LeanMLP.from_network(net).forward(X), net.predict(X), rtol=1e-12)
