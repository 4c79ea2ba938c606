"""model.json through one pydantic model (issue 23, point 1): what save_network writes is the
ModelDocument's form, byte for byte the hand-built document of before, and every loader reads
through it with the schema's words."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ga_nas.encoding import Architecture
from ga_nas.errors import ModelFileError
from ga_nas.models import Network, save_network
from ga_nas.models.document import ModelDocument, read_model_document
from ga_nas.models.io import network_to_json
from ga_nas.models.layout import ParameterLayout
from ga_nas.models.scaling import Scaler


def _doc(tmp_path):
    arch = Architecture(("Fy", "Fz"), ("alpha",), (3,), ("tanh",), "linear")
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(20, 2)) * 1000.0, rng.normal(size=(20, 1))
    net = Network.from_parameters(arch, Scaler.fit("minmax", x), Scaler.fit("minmax", y),
                                  rng.normal(size=ParameterLayout.of(arch).n_params))
    save_network(net, tmp_path / "m", extra={"genome": "0101", "fitness": 0.5, "seed": None})
    return net, json.loads((tmp_path / "m" / "model.json").read_text())


def test_the_written_document_is_the_models_form_with_extras_in_order(tmp_path):
    net, written = _doc(tmp_path)
    document = read_model_document(written, "model.json")
    assert document.input_names == ("Fy", "Fz") and document.output_names == ("alpha",)
    assert document.layers[0].activation == "tanh" and document.scaling.output_kind == document.scaling.kind
    assert document.to_json() == written  # extras (genome, fitness, seed: None, files, digest) kept as they are
    assert list(written)[:9] == ["schema_version", "inputs", "outputs", "scaling", "layers", "architecture", "n_params",
                                 "weights_file", "versions"]
    assert list(network_to_json(net, {"genome": "0101"}))[-1] == "genome"


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.update(schema_version=True), "schema_version True is not supported"),
    (lambda d: d.update(schema_version="1"), "schema_version '1' is not supported"),
    (lambda d: d.pop("schema_version"), "missing key 'schema_version'"),
    (lambda d: d["scaling"].pop("kind"), "missing key 'scaling.kind'"),
    (lambda d: d["layers"][0].pop("bias"), "missing key 'layers[0].bias'"),
    (lambda d: d.update(layers={}), "layers must be a list, got dict"),
    (lambda d: d.update(layers=[]), "layers: at least one entry is required"),
    (lambda d: d["inputs"].__setitem__(0, "Fy"), "inputs[0] must be an object with 'name' and 'unit'"),
    (lambda d: d["inputs"][0].update(name=""), "inputs[0].name must be a non-empty string"),
    (lambda d: d["outputs"][0].update(unit=3), "outputs[0].unit must be a str, got int"),
    (lambda d: d["scaling"].update(outputs_kind="zscore"), "scaling.outputs_kind 'zscore' is not one of"),
    (lambda d: d["scaling"]["outputs"].pop("max"), "scaling.outputs.max missing or not a list"),
    (lambda d: d.update(n_params="12"), "n_params must be a int, got str"),
])
def test_a_document_that_does_not_validate_names_its_first_problem(tmp_path, edit, message):
    _, doc = _doc(tmp_path)
    edit(doc)
    with pytest.raises(ModelFileError, match=f"^m/model.json: {message}".replace("[", r"\[").replace("(", r"\(")):
        read_model_document(doc, "m/model.json")


def test_the_top_level_must_be_an_object():
    with pytest.raises(ModelFileError, match="the top level must be a JSON object"):
        read_model_document([1, 2], "model.json")
    assert ModelDocument.model_fields["weights_file"].default == "model.safetensors"
