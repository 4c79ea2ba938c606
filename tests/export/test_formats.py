"""The TorchScript and ONNX forms of a network, for every activation and both scalings, constant
columns included: they must give ``Network.predict`` in float64."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.encoding import Architecture
from ga_nas.export import probe_inputs
from ga_nas.export.onnx_graph import onnx_bytes, run_onnx
from ga_nas.export.torchscript import run_torchscript, torchscript_bytes
from ga_nas.models import Network, ParameterLayout, Scaler

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def network(scaling: str, hidden, activations, output_activation, seed=0) -> Network:
    rng = np.random.default_rng(seed)
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), tuple(hidden), tuple(activations), output_activation)
    x = np.column_stack([rng.uniform(-6000, 6000, 50), rng.uniform(-60, 60, 50), np.full(50, 4000.0)])  # Fz constant
    y = np.column_stack([rng.uniform(-0.2, 0.2, 50), np.full(50, 0.8)])  # mu constant
    theta = rng.normal(scale=1.5, size=ParameterLayout.of(arch).n_params)
    return Network.from_parameters(arch, Scaler.fit(scaling, x), Scaler.fit(scaling, y), theta)


CASES = [
    ("minmax", (5,), ("tanh",), "linear"),
    ("minmax", (4, 3), ("logistic", "tanh"), "logistic"),
    ("standard", (6, 2), ("linear", "logistic"), "tanh"),
    ("standard", (), (), "linear"),
]


@pytest.mark.parametrize(("scaling", "hidden", "activations", "output"), CASES)
def test_torchscript_and_onnx_equal_the_numpy_network(scaling, hidden, activations, output):
    net = network(scaling, hidden, activations, output)
    assert net.input_scaler.constant.tolist() == [False, False, True]
    x = probe_inputs(net, n=300, seed=1)
    assert x.shape == (303, 3)
    y = net.predict(x)
    assert np.all(y[:, 1] == net.output_scaler.first[1])  # a constant output unscales to its constant
    for name, got in (
        ("torchscript", run_torchscript(torchscript_bytes(net, {"key": net.architecture.key}), x)),
        ("onnx", run_onnx(onnx_bytes(net, {"key": net.architecture.key}), x)),
    ):
        assert got.dtype == np.float64, name
        np.testing.assert_allclose(got, y, rtol=1e-13, atol=1e-13, err_msg=name)


def test_probe_inputs_span_the_training_range():
    net = network("minmax", (3,), ("tanh",), "linear")
    x = probe_inputs(net, n=2000, seed=0)
    lo, hi = net.input_scaler.first, net.input_scaler.second
    np.testing.assert_array_equal(x[0], lo)
    np.testing.assert_array_equal(x[1], hi)
    span = hi - lo
    assert np.all(x.min(axis=0) >= lo - 0.1 * span) and np.all(x.max(axis=0) <= hi + 0.1 * span)
    assert np.all(x[:, :2].min(axis=0) < lo[:2]) and np.all(x[:, :2].max(axis=0) > hi[:2])  # beyond it too
