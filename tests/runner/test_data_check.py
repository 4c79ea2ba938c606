"""A resume's data check (ga_nas/runner/data_check.py): the same bits; the same data in other last
bits (what another CPU's numpy and libm give) within the digest's tolerance, said in one line; other
data refused; a run without a digest checked by its kept networks. And the machine note."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from run_helpers import small_config

import ga_nas.datasets.make as make
from ga_nas.errors import ConfigError
from ga_nas.runner import resume_run, start_run
from ga_nas.storage.journal import Journal

INLINE = {"runner.backend": "inline", "runner.workers": 1, "ga.generations": 2, "ga.population": 4}


class Lines:
    """A progress that keeps its messages."""

    def __init__(self):
        self.lines: list[str] = []

    def message(self, text):
        self.lines.append(text)

    def __getattr__(self, name):
        return lambda *a, **k: None


def _perturbing(monkeypatch, how):
    real = make.make_dataset

    def fake(*args, **kwargs):
        frame, sidecar = real(*args, **kwargs)
        for column in ("Fy", "Mz"):
            frame[column] = how(frame[column].to_numpy())
        return frame, sidecar

    monkeypatch.setattr(make, "make_dataset", fake)


@pytest.fixture
def run_dir(tmp_path):
    path = tmp_path / "run"
    start_run(small_config(**INLINE), path, handle_signals=False)
    return path


def test_a_run_records_its_machine_and_a_digest_of_its_data(run_dir):
    info = json.loads((run_dir / "run.json").read_text())
    assert info["machine"]["kernels"]["pinned"] and info["machine"]["cpu"]
    assert info["data_digest"]["rows"] == 240 and "Fy" in info["data_digest"]["columns"]


def test_data_in_other_last_bits_continue_under_the_runs_fingerprint_and_say_so(run_dir, tmp_path, monkeypatch):
    straight = tmp_path / "straight"
    start_run(small_config(**{**INLINE, "ga.generations": 3}), straight, handle_signals=False)
    _perturbing(monkeypatch, lambda x: np.nextafter(x, np.inf))
    shown = Lines()
    summary = resume_run(run_dir, generations=3, progress=shown, handle_signals=False)
    assert summary.generations == 3
    (line,) = [t for t in shown.lines if t.startswith("data:")]
    assert "differs from the run's data in its last bits" in line and "tolerance 1e-09" in line
    # the run goes on under its own fingerprint (checkpoints and kept networks name it)
    info = json.loads((run_dir / "run.json").read_text())
    latest = sorted((run_dir / "checkpoints").glob("gen-*.json"))[-1]
    assert json.loads(latest.read_text())["payload"]["data_fingerprint"] == info["data_fingerprint"]
    keys = sorted(r["key"] for r in Journal(run_dir / "evaluations.jsonl").records())
    assert keys == sorted(r["key"] for r in Journal(straight / "evaluations.jsonl").records())


def test_other_data_are_refused_naming_the_column(run_dir, monkeypatch):
    _perturbing(monkeypatch, lambda x: x * (1 + 1e-3 * (np.arange(len(x)) == 7)))
    before = (run_dir / "run.json").read_text()
    with pytest.raises(ConfigError, match=r"the data changed since the run started \(fingerprint .*\): column 'Fy' "
                                          r"differs by .* of its magnitude \(tolerance 1e-09\).*a run resumes only on the same data"):
        resume_run(run_dir, generations=3, handle_signals=False)
    assert (run_dir / "run.json").read_text() == before


def _without_digest(run_dir):
    info = json.loads((run_dir / "run.json").read_text())
    del info["data_digest"]
    (run_dir / "run.json").write_text(json.dumps(info))


def test_a_run_without_a_digest_is_checked_by_its_kept_networks(run_dir, monkeypatch):
    _without_digest(run_dir)
    _perturbing(monkeypatch, lambda x: np.nextafter(x, -np.inf))
    shown = Lines()
    resume_run(run_dir, generations=3, progress=shown, handle_signals=False)
    (line,) = [t for t in shown.lines if t.startswith("data:")]
    assert "kept network(s) on them agree with the recorded ones" in line


def test_a_run_without_a_digest_refuses_other_data_and_data_it_cannot_check(run_dir, monkeypatch):
    _without_digest(run_dir)
    _perturbing(monkeypatch, lambda x: x * 1.01)
    with pytest.raises(ConfigError, match="kept network"):
        resume_run(run_dir, generations=3, handle_signals=False)
    shutil.rmtree(run_dir / "weights")
    with pytest.raises(ConfigError, match="records no digest of its data .* keeps no network to check them by"):
        resume_run(run_dir, generations=3, handle_signals=False)


def test_a_resume_on_another_machine_says_so_in_one_line(run_dir, monkeypatch):
    import ga_nas.runner.run as run

    real = run.machine_record

    def elsewhere():
        record = real()
        return {**record, "cpu": "Intel(R) Xeon(R) Gold 6338", "vendor": "GenuineIntel"}

    monkeypatch.setattr(run, "machine_record", elsewhere)
    shown = Lines()
    resume_run(run_dir, generations=3, progress=shown, handle_signals=False)
    (line,) = [t for t in shown.lines if t.startswith("note: this run started on")]
    assert "this machine is Intel(R) Xeon(R) Gold 6338" in line and "cpu " in line
    assert "not necessarily to the bit" in line
