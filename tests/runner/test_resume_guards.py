"""What a resume refuses, skips or takes over: --generations below those done, a finished run
(a no-op), a lock of another host (--break-lock), journals and checkpoints of older versions;
infrastructure failures are evaluated again, member failures stay; a generation whose every
member fails for one reason stops the run."""

from __future__ import annotations

import csv
import json
import shutil

import pytest
from run_helpers import small_config

from ga_nas.errors import GaNasError
from ga_nas.runner import resume_run, run_status, start_run
from ga_nas.storage import payload_digest
from ga_nas.storage.history import TIMING_COLUMNS
from ga_nas.storage.journal import record_checksum


def history(run_dir):
    with open(run_dir / "history.csv") as fh:
        return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(fh)]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("guards") / "run"
    start_run(small_config(**{"ga.generations": 2, "runner.backend": "inline"}), run_dir, handle_signals=False)
    return run_dir


def _copy(finished, tmp_path, *, cut_to_generation=None):
    run_dir = tmp_path / "run"
    shutil.copytree(finished, run_dir)
    if cut_to_generation is not None:  # as if stopped while generation `cut_to_generation` was evaluated
        for path in (run_dir / "checkpoints").glob("gen-*.json"):
            if int(path.stem.split("-")[1]) > cut_to_generation:
                path.unlink()
        info = json.loads((run_dir / "run.json").read_text())
        info.update(status="stopped", finished=None)
        (run_dir / "run.json").write_text(json.dumps(info))
    return run_dir


def _snapshot(run_dir):
    return {str(p): (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(run_dir.rglob("*")) if p.is_file()}


def test_resuming_a_finished_run_changes_nothing_and_loads_no_data(finished, tmp_path, cli, monkeypatch):
    run_dir = _copy(finished, tmp_path)
    before = _snapshot(run_dir)

    def no_data(*a, **k):
        raise AssertionError("a no-op resume must not load (or generate) the data")

    monkeypatch.setattr("ga_nas.runner.setup.load_run_data", no_data)
    code, out, err = cli("resume", run_dir, "-q")
    assert code == 0, err
    assert "run finished" in out
    assert _snapshot(run_dir) == before


def test_generations_below_those_done_are_refused(finished, tmp_path, cli):
    run_dir = _copy(finished, tmp_path)
    before = _snapshot(run_dir)
    code, _, err = cli("resume", run_dir, "--generations", "1", "-q")
    assert code == 2 and "Traceback" not in err
    assert f"resume --generations 1: {run_dir} has 2 generation(s) done; give at least 2" in err
    assert _snapshot(run_dir) == before


def test_a_lock_of_another_host_is_reported_and_broken_only_when_asked(finished, tmp_path, cli):
    run_dir = _copy(finished, tmp_path, cut_to_generation=1)
    (run_dir / "run.lock").write_text(json.dumps(
        {"kind": "flock", "pid": 777, "host": "gone-container", "started": "2026-12-01T00:00:00+00:00"}))
    code, _, err = cli("resume", run_dir, "-q")
    assert code == 2 and "pid 777 on host gone-container, taken " in err and "--break-lock" in err
    assert json.loads((run_dir / "run.json").read_text())["status"] == "stopped"  # nothing started
    code, out, err = cli("resume", run_dir, "--break-lock", "-q")
    assert code == 0, err
    said = " ".join(err.split())  # the progress console wraps long lines
    assert "the run lock was taken by pid 777 on host gone-container" in said
    assert "taking the lock over (--break-lock)" in said and "run finished" in out
    assert history(run_dir) == history(finished)


def test_an_old_run_directory_without_checksums_still_resumes(finished, tmp_path):
    run_dir = _copy(finished, tmp_path, cut_to_generation=1)
    journal = run_dir / "evaluations.jsonl"
    lines = [json.loads(line) for line in journal.read_text().splitlines()]
    journal.write_text("".join(json.dumps({k: v for k, v in r.items() if k != "sha256"}) + "\n" for r in lines))
    for path in (run_dir / "checkpoints").glob("gen-*.json"):  # version 1: digest of the payload only
        doc = json.loads(path.read_text())
        doc.update(schema_version=1, sha256=payload_digest(doc["payload"]))
        path.write_text(json.dumps(doc))
    status = run_status(run_dir).to_json()
    assert status["generations_done"] == 1 and status["damaged_records"] == [] and status["damaged_checkpoints"] == []
    resume_run(run_dir, handle_signals=False)
    assert history(run_dir) == history(finished)
    # the appended records carry checksums; the old ones are still accepted before them
    assert run_status(run_dir).to_json()["damaged_records"] == []


@pytest.mark.parametrize("kind", ["infrastructure", "member"])
def test_infrastructure_failures_are_evaluated_again_on_resume_member_failures_stay(finished, tmp_path, kind):
    run_dir = _copy(finished, tmp_path, cut_to_generation=1)
    journal = run_dir / "evaluations.jsonl"
    records = [json.loads(line) for line in journal.read_text().splitlines()]
    failed = 0
    for r in records:
        if r["generation"] == 1:  # the interrupted generation: its members failed
            reason = "worker process died (exit code -9)" if kind == "infrastructure" else "raised RuntimeError: boom"
            r.update(status="failed", reason=reason, fitness=0.0, accuracy=0.0, failure_kind=kind)
            r["sha256"] = record_checksum(r)
            failed += 1
    assert failed >= 1
    journal.write_text("".join(json.dumps(r) + "\n" for r in records))
    resume_run(run_dir, handle_signals=False)
    if kind == "infrastructure":
        assert history(run_dir) == history(finished)
    else:
        assert history(run_dir)[-1]["failures"] == str(failed)
        assert history(run_dir) != history(finished)


class AlwaysRaises:
    def train(self, architecture, data, *, seed):
        raise RuntimeError("the scratch folder vanished")


def test_a_generation_whose_every_member_fails_for_one_reason_stops_the_run(tmp_path):
    config = small_config(**{"ga.generations": 2, "runner.backend": "inline", "runner.retries": 0})
    run_dir = tmp_path / "run"
    with pytest.raises(GaNasError, match=r"generation 0: all \d+ evaluations failed with the same reason: "
                                         r"raised RuntimeError: the scratch folder vanished; the run is stopped"):
        start_run(config, run_dir, trainer=AlwaysRaises(), handle_signals=False)
    assert not (run_dir / "evaluations.jsonl").exists()  # none journaled: a resume evaluates them
    status = run_status(run_dir).to_json()
    assert status["state"] == "resumable" and status["status"] == "interrupted"
    summary = resume_run(run_dir, handle_signals=False)  # the cause is gone: the run goes on
    assert summary.status == "finished"


def test_an_edit_of_the_config_inside_run_json_names_run_json(tmp_path, cli):
    """Before issue 24 it was reported as "config.yaml: ga.population changed"."""
    run_dir = tmp_path / "run"
    start_run(small_config(**{"ga.generations": 1, "runner.backend": "inline"}), run_dir, handle_signals=False)
    info = json.loads((run_dir / "run.json").read_text())
    info["config"]["ga"]["population"] = 7
    (run_dir / "run.json").write_text(json.dumps(info))
    before = {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}
    code, out, err = cli("resume", run_dir, "--generations", "2", "-q")
    assert code == 2
    assert err == (f"ga-nas: error: {run_dir / 'run.json'}: ga.population of the configuration it holds changed "
                   "since the run started (config.yaml and the recorded config hash still agree); restore run.json's "
                   "config from config.yaml\n")
    assert {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()} == before
    # an edit of config.yaml is still named as one
    (run_dir / "run.json").write_text(json.dumps({**info, "config": {**info["config"], "ga": {
        **info["config"]["ga"], "population": 6}}}))
    text = (run_dir / "config.yaml").read_text()
    (run_dir / "config.yaml").write_text(text.replace("epochs: 8", "epochs: 9"))
    code, out, err = cli("resume", run_dir, "--generations", "2", "-q")
    assert code == 2 and err.startswith(f"ga-nas: error: {run_dir / 'config.yaml'}: training.epochs changed"), err
