"""``export_member`` / ``ga-nas export``: the exported network is the run's network, in every format."""

from __future__ import annotations

import hashlib
import json
import pickle
import re
import shutil
import sys

import numpy as np
import pytest

from ga_nas.cli.app import flag_of
from ga_nas.errors import CheckpointError, ConfigError, ModelFileError, OutputExistsError
from ga_nas.export import EXPORT_FILES, export_member, parse_formats
from ga_nas.models import load_network
from ga_nas.report import read_run

SCHEMA_FIELDS = ("schema_version", "inputs", "outputs", "scaling", "layers", "genome", "fitness", "errors", "seed",
                 "data_fingerprint", "versions")


def run_inputs(run_dir, inputs):
    """Every row of the run's data (train, val and test), the columns ``inputs``, original units."""
    from ga_nas.runner.data import load_run_data
    from ga_nas.storage.identity import load_run_config

    config = load_run_config(run_dir)
    data = load_run_data(config.data, seed=config.seed, config_dir=run_dir).training.select_inputs(inputs)
    x = np.vstack([data.train.X, data.val.X, data.test.X])
    assert len(x) == 240
    return x


def numpy_forward(folder, x):
    """The network of ``folder`` from model.json and the raw tensors alone (no ga-nas code)."""
    from safetensors.numpy import load_file

    doc = json.loads((folder / "model.json").read_text())
    tensors = load_file(folder / doc.get("weights_file", "model.safetensors"))
    scaling = doc["scaling"]
    assert scaling["kind"] == "minmax"
    lo, hi = (np.array(scaling["inputs"][k]) for k in ("min", "max"))
    r_lo, r_hi = scaling["inputs"].get("range", [-1.0, 1.0])
    a = (r_hi - r_lo) * (x - lo) / (hi - lo) + r_lo
    for layer in doc["layers"]:
        w, b = tensors[layer["weight"]], tensors[layer["bias"]]
        assert w.shape == (b.shape[0], a.shape[1])  # (out, in), input side first
        z = a @ w.T + b
        a = {"linear": z, "tanh": np.tanh(z), "logistic": 1.0 / (1.0 + np.exp(-z))}[layer["activation"]]
    assert scaling.get("outputs_kind", "minmax") == "minmax"
    lo, hi = (np.array(scaling["outputs"][k]) for k in ("min", "max"))
    r_lo, r_hi = scaling["outputs"].get("range", [-1.0, 1.0])
    return (a - r_lo) / (r_hi - r_lo) * (hi - lo) + lo


def test_export_is_the_runs_network_and_reloads_without_pickle(finished_run, tmp_path, monkeypatch):
    snapshot = read_run(finished_run)
    best = snapshot.ranking()[0]
    result = export_member(finished_run, tmp_path / "out")
    out = tmp_path / "out"
    assert result.rank == 1 and result.key == best.key and result.source.startswith("weights/")
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["model.json", "model.safetensors", "fitness_history.csv", "fitness.png", "parameters.png", "accuracy_vs_size.png",
         "pareto_front.png"]
    )

    def no_pickle(*args, **kwargs):
        raise AssertionError("pickle used")

    with monkeypatch.context() as m:
        for name in ("load", "loads", "Unpickler"):
            m.setattr(pickle, name, no_pickle)
        exported = load_network(out)
        in_run = load_network(snapshot.weights[best.key])
    assert exported.same_as(in_run)
    x = run_inputs(finished_run, exported.architecture.inputs)
    y = in_run.predict(x)
    np.testing.assert_array_equal(exported.predict(x), y)
    np.testing.assert_allclose(numpy_forward(out, x), y, rtol=0, atol=1e-12)
    # and it is what the friction estimator takes
    from ga_nas.estimator import FrictionEstimator

    estimates = FrictionEstimator.load(out).raw_estimates([x[:, i] for i in range(x.shape[1])])
    np.testing.assert_allclose(np.column_stack([estimates["alpha"], estimates["mu_u"]]), y, rtol=0, atol=1e-12)

    doc = json.loads((out / "model.json").read_text())
    for key in SCHEMA_FIELDS:
        assert doc.get(key) not in (None, "", [], {}), key
    assert [i["name"] for i in doc["inputs"]] == list(exported.architecture.inputs)
    assert [o["unit"] for o in doc["outputs"]] == ["rad", "-"]  # alpha, mu_u
    assert set(doc["versions"]) >= {"ga_nas", "torch"}
    assert doc["genome"] == best.genome and doc["fitness"] == best.fitness and doc["seed"] == best.seed
    assert doc["errors"] == best.errors and set(doc["errors"]) == {"train", "val", "test"}
    assert doc["data_fingerprint"] == snapshot.info.data_fingerprint
    assert (doc["key"], doc["rank"], doc["generation"]) == (best.key, 1, best.generation)
    assert doc["run_name"] == "small" and doc["config_hash"] == snapshot.info.config_hash
    assert doc["trainer"]["kind"] == "lm" and doc["retrain"] is None
    for name, digest in doc["files"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, name
    assert (out / "fitness_history.csv").read_bytes() == (finished_run / "history.csv").read_bytes()
    for png in ("fitness.png", "parameters.png", "accuracy_vs_size.png", "pareto_front.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.filterwarnings("ignore:`torch.jit.load` is deprecated:DeprecationWarning")
def test_torchscript_and_onnx_give_the_networks_outputs_in_float64(finished_run, tmp_path):
    import onnxruntime
    import torch

    out = tmp_path / "out"
    result = export_member(finished_run, out, formats="safetensors,torchscript,onnx")
    assert {"model.pt", "model.onnx"} <= {p.name for p in result.files}
    network = load_network(out)
    x = run_inputs(finished_run, network.architecture.inputs)
    y = network.predict(x)

    module = torch.jit.load(str(out / "model.pt"))
    assert list(module.input_names) == list(network.architecture.inputs)
    with torch.no_grad():
        y_ts = module(torch.from_numpy(x)).numpy()
        y_ts32 = module(torch.from_numpy(x.astype(np.float32))).numpy()  # raw float32 inputs are accepted too
    assert y_ts.dtype == np.float64
    names = list(network.architecture.inputs)
    with pytest.raises(Exception, match=rf"expected inputs of shape \(n, {len(names)}\), columns {', '.join(names)}"):
        module(torch.zeros(4, len(names) + 1, dtype=torch.float64))
    extra = {"ga_nas.json": ""}
    torch.jit.load(str(out / "model.pt"), _extra_files=extra)
    meta = json.loads(extra["ga_nas.json"])
    units = {"Fy": "N", "Mz": "N m", "Fz": "N"}
    assert meta["key"] == result.key and meta["input_units"] == [units[n] for n in names]
    np.testing.assert_allclose(y_ts, y, rtol=0, atol=1e-6)
    assert np.abs(y_ts - y).max() < 1e-12  # float64 all the way: only summation order differs
    np.testing.assert_allclose(y_ts32, network.predict(x.astype(np.float32).astype(np.float64)), rtol=0, atol=1e-12)

    session = onnxruntime.InferenceSession(str(out / "model.onnx"), providers=["CPUExecutionProvider"])
    assert session.get_inputs()[0].type == "tensor(double)"
    y_onnx = session.run(None, {session.get_inputs()[0].name: x})[0]
    assert y_onnx.dtype == np.float64
    np.testing.assert_allclose(y_onnx, y, rtol=0, atol=1e-6)
    assert np.abs(y_onnx - y).max() < 1e-12
    meta = session.get_modelmeta().custom_metadata_map
    assert meta["key"] == result.key and meta["inputs"] == ",".join(network.architecture.inputs)

    doc = json.loads((out / "model.json").read_text())
    assert doc["exports"]["onnx"]["dtype"] == "float64" and doc["exports"]["torchscript"]["dtype"] == "float64"
    assert doc["exports"]["onnx"]["max_abs_diff"] < 1e-12


def test_retrain_reproduces_the_record_and_the_kept_weights_exactly(finished_run, tmp_path):
    snapshot = read_run(finished_run)
    best = snapshot.ranking()[0]
    result = export_member(finished_run, tmp_path / "out", retrain=True)
    report = result.retrain
    assert report is not None and report.matches and report.weights_compared
    compared = {c.field: c for c in report.comparisons}
    for split in ("train", "val", "test"):
        for output in ("alpha", "mu_u"):
            c = compared[f"errors.{split}.{output}"]
            assert c.recorded == best.errors[split][output] and c.retrained == c.recorded
    assert compared["fitness"].retrained == best.fitness
    assert compared["weights.layers.0.weight"].max_abs_diff == 0.0
    assert report.network.same_as(load_network(snapshot.weights[best.key]))
    doc = json.loads((tmp_path / "out" / "model.json").read_text())
    assert doc["retrain"]["reproduced"] is True and doc["retrain"]["weights_compared"] is True


def test_retrain_recovers_a_member_whose_weights_were_not_kept(finished_run, tmp_path):
    snapshot = read_run(finished_run)
    fourth = snapshot.ranking()[3]
    assert not snapshot.has_weights(fourth.key)
    with pytest.raises(ConfigError) as err:
        export_member(finished_run, tmp_path / "refused", member=4)
    assert re.search(r"--member 4: ranks with kept weights: 1-3 of \d+ trained; others need --retrain",
                     err.value.render(flag_of))  # as the CLI says it
    assert not (tmp_path / "refused").exists()

    result = export_member(finished_run, tmp_path / "out", member=fourth.key, retrain=True)
    assert result.rank == 4 and result.source == "retrained"
    assert result.retrain.matches and not result.retrain.weights_compared
    doc = json.loads((tmp_path / "out" / "model.json").read_text())
    assert doc["errors"] == fourth.errors and doc["weights_source"] == "retrained"
    # the retrained network gives the recorded test error on the run's test split
    from ga_nas.runner.data import load_run_data
    from ga_nas.storage.identity import load_run_config

    config = load_run_config(finished_run)
    network = load_network(tmp_path / "out")
    test = load_run_data(config.data, seed=config.seed, config_dir=finished_run).training.select_inputs(
        network.architecture.inputs).test
    rmse = np.sqrt(np.mean((network.predict(test.X) - test.Y) ** 2, axis=0))
    np.testing.assert_allclose(rmse, [fourth.errors["test"][o] for o in ("alpha", "mu_u")], rtol=1e-12)


def _edit_journal(run_dir, key, edit):
    path = run_dir / "evaluations.jsonl"
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        record = json.loads(line)
        if record["key"] == key:
            edit(record)
            if "sha256" in record:  # a forger who recomputes the journal's checksum: the checks below still see it
                from ga_nas.storage.journal import record_checksum

                record["sha256"] = record_checksum(record)
            lines[i] = json.dumps(record)
    path.write_text("\n".join(lines) + "\n")


def test_a_tampered_record_is_caught(run_copy, tmp_path, cli):
    snapshot = read_run(run_copy)
    fourth, best = snapshot.ranking()[3], snapshot.ranking()[0]

    # errors changed in the last digit: only retraining can tell
    def nudge(record):
        record["errors"]["val"]["alpha"] = float(np.nextafter(record["errors"]["val"]["alpha"], 1.0))

    _edit_journal(run_copy, fourth.key, nudge)
    code, out, err = cli("export", run_copy, "--member", "4", "--retrain", "--out", tmp_path / "a")
    assert code == 2 and "does not reproduce the run" in err and "errors.val.alpha: recorded" in err
    assert "errors.val.mu_u" not in err  # only what differs is listed
    assert not (tmp_path / "a").exists()

    # a kept member whose record no longer matches its weights' model.json: caught without retraining
    _edit_journal(run_copy, best.key, lambda r: r.update(fitness=r["fitness"] + 1e-9))
    with pytest.raises(ModelFileError, match=r"model.json: does not match the member's record.*fitness"):
        export_member(run_copy, tmp_path / "b")
    assert not (tmp_path / "b").exists()

    # a seed that is not the one the run gives this key
    _edit_journal(run_copy, fourth.key, lambda r: r.update(seed=r["seed"] + 1))
    code, _, err = cli("export", run_copy, "--member", fourth.key, "--retrain", "--out", tmp_path / "c")
    assert code == 2 and "is inconsistent: its seed is" in err
    assert not (tmp_path / "c").exists()


def test_member_by_rank_and_by_key(finished_run, tmp_path, cli):
    ranking = read_run(finished_run).ranking()
    code, out, err = cli("export", finished_run, "--member", "2", "--out", tmp_path / "two")
    assert code == 0, err
    assert "exported rank 2" in out
    assert json.loads((tmp_path / "two" / "model.json").read_text())["key"] == ranking[1].key

    code, out, err = cli("export", finished_run, "--member", ranking[2].key, "--out", tmp_path / "key", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["rank"] == 3 and doc["key"] == ranking[2].key
    assert load_network(tmp_path / "key").architecture.key == ranking[2].key


@pytest.mark.parametrize(
    ("member", "message"),
    [
        ("in=Fy|h=99:tanh|out=alpha+mu_u:linear", "no network of the run .* has this key"),
        ("0", "ranks start at 1"),
        ("99", r"--member 99: ranks with kept weights: 1-3"),
    ],
)
def test_an_unknown_member_writes_nothing(finished_run, tmp_path, cli, member, message):
    code, out, err = cli("export", finished_run, "--member", member, "--out", tmp_path / "out")
    assert code == 2 and out == ""
    assert re.search(message, err), err
    assert not (tmp_path / "out").exists()


def test_an_existing_export_is_kept_without_force(finished_run, tmp_path, cli):
    out = tmp_path / "out"
    assert cli("export", finished_run, "--out", out, "--format", "onnx")[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    code, _, err = cli("export", finished_run, "--member", "2", "--out", out)
    assert code == 2 and "already holds model.json" in err and "--force" in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before

    # --force replaces the export, and removes the ONNX file of the old one (another member)
    code, _, err = cli("export", finished_run, "--member", "2", "--out", out, "--force")
    assert code == 0, err
    names = {p.name for p in out.iterdir()}
    assert "model.onnx" not in names and names <= set(EXPORT_FILES)
    assert json.loads((out / "model.json").read_text())["rank"] == 2

    # an unrelated file in the folder is no obstacle and is left alone
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    assert cli("export", finished_run, "--out", other)[0] == 0
    assert (other / "notes.txt").read_text() == "mine"


def test_damaged_or_missing_weights(run_copy, tmp_path):
    snapshot = read_run(run_copy)
    best = snapshot.ranking()[0]
    folder = snapshot.weights[best.key]
    blob = (folder / "model.safetensors").read_bytes()
    (folder / "model.safetensors").write_bytes(blob[: len(blob) // 2])
    with pytest.raises(ModelFileError, match="model.safetensors: not a valid safetensors file"):
        export_member(run_copy, tmp_path / "a")
    assert not (tmp_path / "a").exists()
    (folder / "model.json").write_text("{not json")
    with pytest.raises(ModelFileError, match="model.json: not valid JSON"):
        export_member(run_copy, tmp_path / "a")
    assert not (tmp_path / "a").exists()

    shutil.rmtree(run_copy / "weights")
    with pytest.raises(CheckpointError) as err:
        export_member(run_copy, tmp_path / "a")
    assert re.search(r"keeps no network .*--retrain", err.value.render(flag_of))
    assert not (tmp_path / "a").exists()
    # retraining recovers the best member from its record
    result = export_member(run_copy, tmp_path / "a", retrain=True)
    assert result.rank == 1 and result.source == "retrained" and result.retrain.matches


def test_bad_formats_and_folders(finished_run, tmp_path, monkeypatch):
    assert parse_formats("onnx") == ("safetensors", "onnx")
    assert parse_formats(["torchscript,onnx"]) == ("safetensors", "torchscript", "onnx")
    with pytest.raises(ConfigError, match="unknown format.*tflite.*allowed: safetensors, torchscript, onnx"):
        export_member(finished_run, tmp_path / "out", formats="tflite")

    monkeypatch.setitem(sys.modules, "onnxruntime", None)  # as if the onnx extra were not installed
    with pytest.raises(ConfigError, match=r"onnxruntime is not installed.*pip install 'ga-nas\[onnx\]'"):
        export_member(finished_run, tmp_path / "out", formats="onnx")
    assert not (tmp_path / "out").exists()
    with pytest.raises(ConfigError, match="inside the run's weights/"):
        export_member(finished_run, finished_run / "weights" / "x")
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputExistsError, match="not a folder"):
        export_member(finished_run, tmp_path / "file")


def test_export_from_a_run_in_progress(run_copy, tmp_path):
    # generation 0 finished, generation 1 being evaluated: its records are not in the journal yet
    history = (run_copy / "history.csv").read_text().splitlines()
    (run_copy / "history.csv").write_text("\n".join(history[:2]) + "\n")
    generations = json.loads((run_copy / "generations.json").read_text())
    (run_copy / "generations.json").write_text(json.dumps(generations[:1]))
    (run_copy / "checkpoints" / "gen-000002.json").unlink()
    lines = (run_copy / "evaluations.jsonl").read_text().splitlines()
    first = [line for line in lines if json.loads(line)["generation"] == 0]
    (run_copy / "evaluations.jsonl").write_text("\n".join(first) + "\n" + lines[-1][:40])  # a line being written
    info = json.loads((run_copy / "run.json").read_text())
    (run_copy / "run.json").write_text(json.dumps({**info, "status": "running"}))
    snapshot = read_run(run_copy)
    kept = [r for r in snapshot.ranking() if snapshot.has_weights(r.key)]
    assert kept and all(r.generation == 0 for r in snapshot.ranking())
    result = export_member(run_copy, tmp_path / "out", member=kept[0].key, retrain=True)
    assert result.retrain.matches and result.retrain.weights_compared
    doc = json.loads((tmp_path / "out" / "model.json").read_text())
    assert doc["run"]["status"] == "interrupted" and doc["run"]["generations_done"] == 1
    assert (tmp_path / "out" / "fitness_history.csv").read_text().count("\n") == 2


def test_model_json_records_the_mu_u_definition_of_the_runs_data(finished_run, tmp_path):
    """The run's generated tyre data are labelled with Eq. 3.22 (lateral); the export says so."""
    assert read_run(finished_run).info.data_utilisation == "lateral"
    export_member(finished_run, tmp_path / "out")
    assert json.loads((tmp_path / "out" / "model.json").read_text())["utilisation"] == "lateral"
