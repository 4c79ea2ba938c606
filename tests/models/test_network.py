from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from ga_nas.encoding import Architecture
from ga_nas.errors import ModelFileError, OutputExistsError
from ga_nas.models import (
    MLP,
    Network,
    ParameterLayout,
    ScaledMLP,
    Scaler,
    batched_forward,
    load_network,
    load_network_with_metadata,
    save_network,
)

ARCH = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (6, 4), ("tanh", "logistic"), "linear")


def _network(arch: Architecture = ARCH, kind: str = "minmax", seed: int = 0) -> Network:
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(40, len(arch.inputs))) * 1000.0
    y = rng.normal(size=(40, len(arch.outputs)))
    theta = rng.normal(size=ParameterLayout.of(arch).n_params)
    return Network.from_parameters(arch, Scaler.fit(kind, x), Scaler.fit(kind, y), theta)


def _reference_forward(net: Network, x: np.ndarray) -> np.ndarray:
    """Eq. 4.5 written out layer by layer, with the scalings by hand (minmax)."""
    lo, hi = net.input_scaler.first, net.input_scaler.second
    a = 2.0 * (x - lo) / (hi - lo) - 1.0
    for layer in net.layers:
        z = a @ layer.weight.T + layer.bias
        a = {"linear": z, "tanh": np.tanh(z), "logistic": 1.0 / (1.0 + np.exp(-z))}[layer.activation]
    lo, hi = net.output_scaler.first, net.output_scaler.second
    return (a + 1.0) / 2.0 * (hi - lo) + lo


def test_layout_split_join_round_trip_and_parameter_count():
    layout = ParameterLayout.of(ARCH)
    assert layout.n_params == ARCH.n_params == (3 + 1) * 6 + (6 + 1) * 4 + (4 + 1) * 2
    theta = np.arange(layout.n_params, dtype=float)
    weights = [(np.asarray(w), np.asarray(b)) for w, b in layout.split(theta)]
    assert [w.shape for w, _ in weights] == [(6, 3), (4, 6), (2, 4)]
    assert np.array_equal(layout.join(weights), theta)


def test_predict_is_the_layered_forward_pass_in_original_units():
    net = _network()
    x = np.random.default_rng(5).normal(size=(25, 3)) * 1000.0
    assert np.allclose(net.predict(x), _reference_forward(net, x), rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="expected an array of shape"):
        net.predict(x[:, :2])


def test_torch_modules_agree_with_numpy():
    net = _network()
    x = np.random.default_rng(6).normal(size=(30, 3)) * 1000.0
    with torch.no_grad():
        y_torch = ScaledMLP.from_network(net)(torch.from_numpy(x)).numpy()
        ys_torch = MLP.from_network(net)(torch.from_numpy(net.input_scaler.transform(x))).numpy()
    assert np.allclose(y_torch, net.predict(x), rtol=1e-12, atol=1e-12)
    assert np.allclose(ys_torch, net.predict_scaled(net.input_scaler.transform(x)), rtol=1e-12, atol=1e-13)
    layout = ParameterLayout.of(ARCH)
    theta = torch.from_numpy(net.parameters())[None]
    xs = torch.from_numpy(net.input_scaler.transform(x))
    assert torch.allclose(batched_forward(layout, theta, xs)[0], torch.from_numpy(net.predict_scaled(xs.numpy())))
    assert isinstance(MLP(ARCH), torch.nn.Module)


def test_save_load_round_trip_is_exact(tmp_path):
    net = _network()
    save_network(net, tmp_path / "m", extra={"genome": "0110", "fitness": 0.5, "seed": 3,
                                              "errors": {"train": {"mu": 0.01}, "val": {}, "test": {}},
                                              "data_fingerprint": "abc"})
    back, doc = load_network_with_metadata(tmp_path / "m")
    assert back.same_as(net)
    x = np.random.default_rng(7).normal(size=(9, 3)) * 1000.0
    assert np.array_equal(back.predict(x), net.predict(x))
    assert doc["genome"] == "0110" and doc["fitness"] == 0.5 and doc["seed"] == 3
    assert doc["data_fingerprint"] == "abc" and doc["errors"]["train"] == {"mu": 0.01}
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == ["model.json", "model.safetensors"]


def test_model_json_follows_the_schema(tmp_path):
    save_network(_network(), tmp_path)
    doc = json.loads((tmp_path / "model.json").read_text())
    assert doc["schema_version"] == 1
    assert doc["inputs"] == [{"name": "Fy", "unit": "N"}, {"name": "Mz", "unit": "N m"}, {"name": "Fz", "unit": "N"}]
    assert doc["outputs"] == [{"name": "alpha", "unit": "rad"}, {"name": "mu", "unit": "-"}]
    assert doc["scaling"]["kind"] == "minmax"
    assert set(doc["scaling"]["inputs"]) == {"min", "max", "range"} and len(doc["scaling"]["inputs"]["min"]) == 3
    assert doc["scaling"]["inputs"]["range"] == [-1.0, 1.0] and doc["scaling"]["outputs_kind"] == "minmax"
    assert [layer["activation"] for layer in doc["layers"]] == ["tanh", "logistic", "linear"]
    assert set(doc["versions"]) >= {"ga_nas", "torch"}


def test_standard_scaling_is_saved_as_mean_and_std(tmp_path):
    net = _network(kind="standard")
    save_network(net, tmp_path)
    doc = json.loads((tmp_path / "model.json").read_text())
    assert set(doc["scaling"]["outputs"]) == {"mean", "std"}
    assert load_network(tmp_path).same_as(net)


def test_plain_numpy_forward_from_model_json_alone(tmp_path):
    """A reader that knows only the documented schema gets the same predictions."""
    from safetensors.numpy import load_file

    net = _network(seed=3)
    save_network(net, tmp_path)
    doc = json.loads((tmp_path / "model.json").read_text())
    tensors = load_file(tmp_path / "model.safetensors")
    x = np.random.default_rng(8).normal(size=(12, 3)) * 1000.0
    lo, hi = (np.array(doc["scaling"]["inputs"][k]) for k in ("min", "max"))
    a = np.where(hi > lo, 2.0 * (x - lo) / np.where(hi > lo, hi - lo, 1.0) - 1.0, 0.0)
    act = {"linear": lambda z: z, "tanh": np.tanh, "logistic": lambda z: 1.0 / (1.0 + np.exp(-z))}
    for layer in doc["layers"]:
        a = act[layer["activation"]](a @ tensors[layer["weight"]].T + tensors[layer["bias"]])
    lo, hi = (np.array(doc["scaling"]["outputs"][k]) for k in ("min", "max"))
    y = (a + 1.0) / 2.0 * (hi - lo) + lo
    assert np.allclose(y, net.predict(x), rtol=1e-12, atol=1e-12)


def test_saving_does_not_overwrite_without_permission(tmp_path):
    net = _network()
    save_network(net, tmp_path)
    before = (tmp_path / "model.json").read_bytes()
    with pytest.raises(OutputExistsError, match="already holds model.json"):
        save_network(_network(seed=9), tmp_path)
    assert (tmp_path / "model.json").read_bytes() == before
    save_network(_network(seed=9), tmp_path, overwrite=True)
    assert load_network(tmp_path).same_as(_network(seed=9))
    with pytest.raises(ValueError, match="core key"):
        save_network(net, tmp_path / "x", extra={"layers": []})
    with pytest.raises(ValueError, match="not finite"):
        save_network(net, tmp_path / "y", extra={"fitness": float("nan")})
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def _edit_json(path, edit):
    """Edit model.json and record the edit's SHA-256 (so that the schema, not the digest, is what refuses it)."""
    from ga_nas.models.integrity import INTEGRITY_KEY, model_json_digest

    doc = json.loads((path / "model.json").read_text())
    edit(doc)
    doc[INTEGRITY_KEY] = model_json_digest(doc)
    (path / "model.json").write_text(json.dumps(doc))


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d.update(schema_version=2), "schema_version 2 is not supported"),
        (lambda d: d.pop("layers"), "missing key 'layers'"),
        (lambda d: d["layers"][0].update(activation="relu"), "activation 'relu'"),
        (lambda d: d["layers"][1].update(weight="nope"), "tensor 'nope' is not in model.safetensors"),
        (lambda d: d["layers"][1].update(weight="layers.0.weight"), "takes 3 inputs"),
        (lambda d: d["layers"][0].update(bias="layers.1.bias"), "bias shape"),
        (lambda d: d["inputs"].pop(), "scaling.inputs.min has 3 entries, the inputs list has 2"),
        (lambda d: d["outputs"].append({"name": "x", "unit": ""}), "outputs list has 3"),
        (lambda d: d["scaling"].update(kind="zscore"), "scaling.kind 'zscore'"),
        (lambda d: d["scaling"]["inputs"].update(min=[0, 0, "a"]), "finite numbers"),
        (lambda d: d["inputs"][1].update(name="Fy"), "repeated name"),
        (lambda d: d["architecture"].update(hidden=[6, 5]), "does not match the layers"),
        (lambda d: d.update(weights_file="../w.safetensors"), "must be a file name"),
    ],
)
def test_broken_model_files_are_refused_naming_file_and_problem(tmp_path, edit, message):
    save_network(_network(), tmp_path)
    _edit_json(tmp_path, edit)
    with pytest.raises(ModelFileError, match=message) as info:
        load_network(tmp_path)
    assert str(tmp_path) in str(info.value)


def test_missing_or_corrupt_files_are_refused(tmp_path):
    with pytest.raises(ModelFileError, match="no such model folder"):
        load_network(tmp_path / "nothing")
    with pytest.raises(ModelFileError, match="model.json: missing"):
        load_network(tmp_path)
    save_network(_network(), tmp_path)
    (tmp_path / "model.safetensors").write_bytes(b"\x00\x01not safetensors")
    with pytest.raises(ModelFileError, match="not a valid safetensors file"):
        load_network(tmp_path)
    (tmp_path / "model.safetensors").unlink()
    with pytest.raises(ModelFileError, match="model.safetensors: missing"):
        load_network(tmp_path)
    (tmp_path / "model.json").write_text("{not json")
    with pytest.raises(ModelFileError, match="not valid JSON"):
        load_network(tmp_path)


def test_loading_never_unpickles(tmp_path):
    # A pickle in place of the weights is rejected as an invalid safetensors file, not run.
    import pickle

    save_network(_network(), tmp_path)
    (tmp_path / "model.safetensors").write_bytes(pickle.dumps({"layers.0.weight": np.zeros((6, 3))}))
    with pytest.raises(ModelFileError, match="not a valid safetensors file"):
        load_network(tmp_path)


def test_network_refuses_mismatched_parts():
    net = _network()
    with pytest.raises(ValueError, match="layer 0: weight shape"):
        Network(ARCH, net.input_scaler, net.output_scaler, (net.layers[1], net.layers[1], net.layers[2]))
    with pytest.raises(ValueError, match="input scaling has 2 columns"):
        Network(ARCH, Scaler.fit("minmax", np.ones((3, 2))), net.output_scaler, net.layers)
