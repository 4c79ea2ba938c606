"""One integrity rule for every model folder: the SHA-256s cover model.json and the weights, and
every load checks them (predict, evaluate, estimate, the Python loaders); older folders still load."""

from __future__ import annotations

import json
import shutil
import warnings

import numpy as np
import pandas as pd
import pytest

from ga_nas.encoding import Architecture
from ga_nas.errors import ModelFileError
from ga_nas.models import Network, load_network, load_network_with_metadata, save_network
from ga_nas.models.integrity import (
    FILES_KEY,
    INTEGRITY_KEY,
    ModelIntegrityWarning,
    canonical_model_json,
    model_json_digest,
    sealed,
)
from ga_nas.models.scaling import Scaler


def _friction_network(seed=0):
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu_u"), (4,), ("tanh",), "linear")
    rng = np.random.default_rng(seed)
    x = np.column_stack([rng.uniform(-4000, 4000, 60), rng.uniform(-80, 80, 60), rng.uniform(2000, 6000, 60)])
    y = np.column_stack([rng.uniform(-0.2, 0.2, 60), rng.uniform(-1, 1, 60)])
    return Network.from_parameters(arch, Scaler.fit("minmax", x), Scaler.fit("minmax", y), rng.normal(size=arch.n_params))


@pytest.fixture
def model(tmp_path):
    """A saved friction network and data for it (a split column, true alpha and mu)."""
    folder = save_network(_friction_network(), tmp_path / "model", extra={"utilisation": "lateral"})
    rng = np.random.default_rng(3)
    n = 30
    frame = pd.DataFrame({"Fy": rng.uniform(-3000, 3000, n), "Mz": rng.uniform(-50, 50, n),
                          "Fz": rng.uniform(2500, 5500, n), "alpha": rng.uniform(-0.1, 0.1, n),
                          "mu": rng.uniform(0.3, 1.0, n), "split": ["train"] * 10 + ["val"] * 10 + ["test"] * 10})
    frame["mu_u"] = frame["Fy"] / (frame["mu"] * frame["Fz"])
    frame.to_csv(tmp_path / "data.csv", index=False)
    return folder, tmp_path / "data.csv"


def _one_error_line(code, err):
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert code == 2 and "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("ga-nas: error: "), err
    return lines[0]


def _flip_last_byte(path):
    data = bytearray(path.read_bytes())
    data[-3] ^= 0x7F  # inside the last weight: a valid file with another number
    path.write_bytes(bytes(data))


def _commands(folder, data, out):
    return {
        "predict": ("predict", folder, data, "--out", out / "p.csv"),
        "estimate": ("estimate", folder, data, "--out", out / "e.csv"),
        "evaluate": ("evaluate", folder, data, "--out", out / "ev"),
    }


def test_save_records_the_digest_of_model_json_and_of_the_weights(model):
    folder, _ = model
    doc = json.loads((folder / "model.json").read_text())
    assert set(doc[FILES_KEY]) == {"model.safetensors"}
    assert doc[INTEGRITY_KEY] == model_json_digest(doc)
    # the canonical form: the content without the digest, sorted keys, no spaces, UTF-8
    content = {k: v for k, v in doc.items() if k != INTEGRITY_KEY}
    assert canonical_model_json(doc) == json.dumps(content, sort_keys=True, separators=(",", ":"),
                                                   ensure_ascii=False).encode()
    # indentation and key order are not content: a reformatted model.json still loads, silently
    (folder / "model.json").write_text(json.dumps(dict(reversed(list(doc.items()))), indent=7))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_network(folder).same_as(_friction_network())


def test_a_flipped_byte_in_the_weights_is_refused_by_every_command(model, tmp_path, cli):
    folder, data = model
    _flip_last_byte(folder / "model.safetensors")
    with pytest.raises(ModelFileError, match=r"model\.safetensors: its SHA-256 is .*, model\.json records"):
        load_network(folder)
    out = tmp_path / "out"
    out.mkdir()
    for name, args in _commands(folder, data, out).items():
        line = _one_error_line(*cli(*args)[::2])
        assert "model.safetensors: its SHA-256 is" in line and "changed after ga-nas wrote it" in line, name
    assert list(out.iterdir()) == []


def test_an_edited_model_json_is_refused_by_every_command(model, tmp_path, cli):
    folder, data = model
    path = folder / "model.json"
    doc = json.loads(path.read_text())
    doc["scaling"]["outputs"]["max"][1] *= 1.5  # mu_u 1.5 times larger: a quiet, plausible error
    path.write_text(json.dumps(doc, indent=2))
    with pytest.raises(ModelFileError, match=r"model\.json: its content does not match the SHA-256 it records"):
        load_network(folder)
    out = tmp_path / "out"
    out.mkdir()
    for name, args in _commands(folder, data, out).items():
        line = _one_error_line(*cli(*args)[::2])
        assert f"{path}: its content does not match the SHA-256" in line, name
    assert list(out.iterdir()) == []
    # an edit of the digest list itself is an edit of model.json
    doc = json.loads(path.read_text())
    doc["scaling"]["outputs"]["max"][1] /= 1.5
    doc[FILES_KEY]["model.safetensors"] = "0" * 64
    path.write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match=r"model\.json: its content does not match"):
        load_network(folder)


def test_a_sealed_model_json_must_list_the_weights(model):
    folder, _ = model
    path = folder / "model.json"
    doc = json.loads(path.read_text())
    doc[FILES_KEY] = {}
    doc[INTEGRITY_KEY] = model_json_digest(doc)
    path.write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match=r"files lacks 'model.safetensors'"):
        load_network(folder)


def test_folders_written_before_the_rule_load_with_one_warning(model, tmp_path, cli):
    folder, data = model
    path = folder / "model.json"
    doc = json.loads(path.read_text())
    # an export of an earlier version: the files' digests, none of model.json
    older = {k: v for k, v in doc.items() if k != INTEGRITY_KEY}
    path.write_text(json.dumps(older))
    with pytest.warns(ModelIntegrityWarning, match=r"model\.json: written before .*; model\.json is not protected"):
        network, _ = load_network_with_metadata(folder)
    assert network.same_as(_friction_network())
    code, out, err = cli("predict", folder, data, "--out", tmp_path / "p.csv")
    assert code == 0 and (tmp_path / "p.csv").exists(), err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ga-nas: warning: ") and "not protected" in lines[0], err
    # its files are still checked
    damaged = tmp_path / "damaged"
    shutil.copytree(folder, damaged)
    _flip_last_byte(damaged / "model.safetensors")
    with pytest.raises(ModelFileError, match="model.safetensors: its SHA-256"):
        load_network(damaged)
    # a network saved by train or a run of an earlier version: nothing recorded
    path.write_text(json.dumps({k: v for k, v in older.items() if k != FILES_KEY}))
    with pytest.warns(ModelIntegrityWarning, match="neither model.json nor the weights are protected"):
        load_network(folder)
    # the loader that checks by other means may turn the warning off
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_network_with_metadata(folder, warn_unprotected=False)


def test_sealed_is_the_rule_save_network_follows(model):
    folder, _ = model
    doc = json.loads((folder / "model.json").read_text())
    again = sealed(doc, {"model.safetensors": (folder / "model.safetensors").read_bytes()})
    assert again == doc


def test_a_run_folder_given_as_a_model_says_to_export_first(tmp_path, cli):
    from ga_nas.storage import RunDirectory

    run = tmp_path / "run"
    RunDirectory(run).create("name: x\n", {"name": "x"})
    data = tmp_path / "d.csv"
    pd.DataFrame({"Fy": [1.0], "Mz": [0.0], "Fz": [4000.0], "alpha": [0.0], "mu": [1.0]}).to_csv(data, index=False)
    for args in (("predict", run, data, "--out", tmp_path / "p.csv"), ("estimate", run, data, "--out", tmp_path / "e.csv"),
                 ("evaluate", run, data)):
        line = _one_error_line(*cli(*args)[::2])
        assert f"{run}: is a run folder, not a model folder" in line and f"ga-nas export {run} --out DIR" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.csv", "run"]
    with pytest.raises(ModelFileError, match=r"ga-nas export .* 'out' DIR"):
        load_network(run)
