"""The export checks the kept network: its SHA-256s (as every load does) and that it reproduces the
journal's errors on the run's data; a damaged one is refused, exit 2, nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ga_nas.errors import ModelFileError
from ga_nas.export import export_member
from ga_nas.export.verify import RECORD_TOLERANCE, record_differences
from ga_nas.models.integrity import FILES_KEY, INTEGRITY_KEY, model_json_digest
from ga_nas.report import read_run


def _best_folder(run):
    snapshot = read_run(run)
    return snapshot.weights[snapshot.ranking()[0].key]


def _one_error_line(code, err):
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert code == 2 and "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("ga-nas: error: "), err
    return lines[0]


def _rewrite_weights(folder, change):
    """Change the kept weights as a tool other than ga-nas would (no digest updated)."""
    from safetensors.numpy import load, save

    tensors = dict(load((folder / "model.safetensors").read_bytes()))
    change(tensors)
    (folder / "model.safetensors").write_bytes(save(tensors))


def _as_older_run(folder):
    """model.json as runs of earlier versions kept it: no SHA-256 at all."""
    path = folder / "model.json"
    doc = json.loads(path.read_text())
    path.write_text(json.dumps({k: v for k, v in doc.items() if k not in (FILES_KEY, INTEGRITY_KEY)}))


def test_the_kept_network_records_its_digests_and_reproduces_its_record(finished_run):
    snapshot = read_run(finished_run)
    best = snapshot.ranking()[0]
    doc = json.loads((snapshot.weights[best.key] / "model.json").read_text())
    assert doc[INTEGRITY_KEY] == model_json_digest(doc) and "model.safetensors" in doc[FILES_KEY]
    from ga_nas.models import load_network
    from ga_nas.runner.setup import setup_of
    from ga_nas.storage.opened import open_run

    data = setup_of(open_run(finished_run)).context.data
    assert record_differences(load_network(snapshot.weights[best.key]), best, data) == []


def test_a_flipped_byte_in_the_kept_weights_is_refused(run_copy, tmp_path, cli):
    folder = _best_folder(run_copy)
    data = bytearray((folder / "model.safetensors").read_bytes())
    data[-3] ^= 0x7F
    (folder / "model.safetensors").write_bytes(bytes(data))
    line = _one_error_line(*cli("export", run_copy, "--out", tmp_path / "out")[::2])
    assert f"{folder / 'model.safetensors'}: its SHA-256 is" in line
    assert not (tmp_path / "out").exists()


def test_changed_weights_of_an_older_run_are_found_by_the_journal_check(run_copy, tmp_path, cli):
    folder = _best_folder(run_copy)
    _as_older_run(folder)

    def nudge(tensors):
        name = sorted(tensors)[-1]
        t = tensors[name].copy()
        t.flat[-1] *= 1.01
        tensors[name] = t

    _rewrite_weights(folder, nudge)
    with pytest.raises(ModelFileError) as info:
        export_member(run_copy, tmp_path / "out")
    message = str(info.value)
    assert message.startswith(f"{folder}: the network does not reproduce the errors evaluations.jsonl records")
    assert f"relative tolerance {RECORD_TOLERANCE:g}" in message and "errors.val." in message
    line = _one_error_line(*cli("export", run_copy, "--out", tmp_path / "out")[::2])
    assert "does not reproduce the errors" in line and "--retrain" in line
    assert not (tmp_path / "out").exists()


def test_an_edited_scaling_with_a_recomputed_digest_is_found_by_the_journal_check(run_copy, tmp_path):
    folder = _best_folder(run_copy)
    path = folder / "model.json"
    doc = json.loads(path.read_text())
    doc["scaling"]["outputs"]["max"][-1] *= 1.001
    doc[INTEGRITY_KEY] = model_json_digest(doc)  # someone who knows the rule
    path.write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match="does not reproduce the errors"):
        export_member(run_copy, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_an_older_run_exports_without_a_warning_when_its_network_reproduces(run_copy, tmp_path):
    import warnings

    folder = _best_folder(run_copy)
    _as_older_run(folder)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = export_member(run_copy, tmp_path / "out")
    doc = json.loads((tmp_path / "out" / "model.json").read_text())
    assert doc[INTEGRITY_KEY] == model_json_digest(doc) and set(doc[FILES_KEY]) == {
        p.name for p in result.files if p.name != "model.json"}
    assert np.isfinite(result.record.fitness)
