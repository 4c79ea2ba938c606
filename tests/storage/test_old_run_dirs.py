"""Run directories written before the storage owned typed records keep loading and continuing.

``tests/data/runs/v1_cache`` and ``v1_nocache`` were written by ga-nas at commit 6bdf35c (the
code before ``EvaluationRecord``, ``RunInfo``, ``RunState`` and ``GenerationRow``): the small run
of ``run_helpers`` on the inline backend, 2 generations, ``keep_best`` 2; the second with
``fitness.cache: false`` and population 4. They are kept as they were written; the tests work
on copies.

They were written on the development machine; resumed or exported on another machine (another
CPU, or the second setting of the instruction-set matrix, tests/test_isa_matrix.py), their first
two generations carry that machine's last bits. So a resumed old run is compared with a straight
run made here within :data:`ga_nas.machine.CROSS_MACHINE_RTOL` (words, counts, keys, genomes and
selection exactly), and the generation computed here to the bit.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
from pathlib import Path

import pytest
from run_helpers import small_config

from ga_nas.export import export_member
from ga_nas.machine import CROSS_MACHINE_RTOL, recorded_gram_kernel
from ga_nas.runner import resume_run, run_status, start_run
from ga_nas.storage import EvaluationRecord, RunInfo, RunState, RunStatus
from ga_nas.storage.checkpoint import CheckpointStore
from ga_nas.storage.history import LATER_COLUMNS, TIMING_COLUMNS, read_history
from ga_nas.storage.journal import CHECKSUM_FIELD, Journal
from ga_nas.storage.reader import read_run
from ga_nas.storage.records import HOW_FIELDS
from ga_nas.testing.documents import differences

OLD = Path(__file__).resolve().parents[1] / "data" / "runs"
SETTINGS = {
    "v1_cache": {"runner.backend": "inline", "runner.workers": 1, "storage.keep_best": 2},
    "v1_nocache": {"runner.backend": "inline", "runner.workers": 1, "storage.keep_best": 2,
                   "ga.population": 4, "fitness.cache": False},
}
#: Fields of a record that say how (where, how long) it ran, not what it is.
HOW = HOW_FIELDS
#: What the old runs did not record (issue 22's compute): left out of their generations' comparison.
UNRECORDED = ("epochs_spent",)


def _copy(name: str, tmp_path: Path) -> Path:
    return Path(shutil.copytree(OLD / name, tmp_path / name))


def _what(records) -> list[dict]:
    what = [{k: v for k, v in r.items() if k not in (*HOW, CHECKSUM_FIELD)} for r in records]
    # in an order that does not depend on the values' last bits
    return sorted(what, key=lambda r: json.dumps({k: v for k, v in r.items() if not isinstance(v, (float, dict))},
                                                 sort_keys=True))


def _history(run_dir: Path, old_generations: int = 0) -> list[dict]:
    """history.csv without the timing columns, and in its first ``old_generations`` rows without
    the columns the old runs did not write (read back empty)."""
    with open(run_dir / "history.csv", newline="") as fh:
        rows = [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(fh)]
    for row in rows[:old_generations]:
        for column in LATER_COLUMNS:
            row.pop(column, None)
    return rows


def _unrecorded_dropped(records: list[dict], old_keys: set[str]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in UNRECORDED} if r["key"] in old_keys else r for r in records]


def _csv(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_every_file_of_an_old_run_round_trips_through_its_type_unchanged(name):
    run_dir = OLD / name
    lines = Journal(run_dir / "evaluations.jsonl").records()
    assert lines
    for line in lines:
        record = EvaluationRecord.from_json(line)
        assert record.to_json() == {k: v for k, v in line.items() if k != CHECKSUM_FIELD}
    info_doc = json.loads((run_dir / "run.json").read_text())
    assert RunInfo.from_json(info_doc).to_json() == info_doc
    for path in CheckpointStore(run_dir / "checkpoints").paths():
        payload = CheckpointStore.read(path).payload
        assert RunState.from_json(payload).to_json() == payload
    rows = read_history(run_dir / "history.csv")
    assert [r.generation for r in rows] == [0, 1]


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_an_old_run_reads_with_status_report_reader_and_ranking(name):
    snapshot = read_run(OLD / name)
    assert snapshot.status is RunStatus.FINISHED and not snapshot.problems
    assert snapshot.generations_done == 2
    info = json.loads((OLD / name / "run.json").read_text())
    assert snapshot.ranking()[0].key == info["best"]["key"]
    status = run_status(OLD / name).to_json()
    assert status["state"] == "finished" and status["best"]["key"] == info["best"]["key"]
    assert status["evaluations"] == len(Journal(OLD / name / "evaluations.jsonl").records())


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_an_old_run_resumed_for_one_more_generation_equals_a_straight_run(name, tmp_path, monkeypatch):
    old = _copy(name, tmp_path)
    summary = resume_run(old, generations=3, handle_signals=False)  # with the kernel it ran on: torch's
    assert summary.status is RunStatus.FINISHED and summary.generations == 3
    assert "GA_NAS_GRAM_KERNEL" not in os.environ  # the resume's choice ends with it
    straight = tmp_path / "straight"
    # the run as it would have gone on without the stop: on the Gauss-Newton kernel it started with
    kernel = recorded_gram_kernel(json.loads((OLD / name / "run.json").read_text()).get("machine"))
    assert kernel == "torch"  # recorded before the kernel was chosen
    monkeypatch.setenv("GA_NAS_GRAM_KERNEL", kernel)
    start_run(small_config(**SETTINGS[name], **{"ga.generations": 3}), straight, handle_signals=False)
    assert differences(_history(old, 2), _history(straight, 2)) == []
    assert all(row["epochs"] == "" for row in _history(old)[:2]) and int(_history(old)[2]["epochs"]) > 0
    assert _history(old)[2]["epochs"] == _history(straight)[2]["epochs"]  # the generation trained here
    resumed_records = _what(Journal(old / "evaluations.jsonl").records())
    straight_records = _what(Journal(straight / "evaluations.jsonl").records())
    old_keys = {r["key"] for r in resumed_records if r["generation"] < 2}
    assert differences(_what(_unrecorded_dropped(resumed_records, old_keys)),
                       _what(_unrecorded_dropped(straight_records, old_keys))) == []
    # the generation trained here: new networks to the bit (the old run's first two came from its machine)
    assert [r for r in resumed_records if r["key"] not in old_keys] == [r for r in straight_records if r["key"] not in old_keys]
    assert differences(_csv(old / "pareto.csv"), _csv(straight / "pareto.csv")) == []
    assert sorted(p.name for p in (old / "weights").iterdir()) == sorted(p.name for p in (straight / "weights").iterdir())


def test_the_best_member_of_an_old_run_exports_and_retrains_within_the_cross_machine_tolerance(tmp_path):
    old = _copy("v1_cache", tmp_path)
    result = export_member(old, tmp_path / "export", member="best", retrain=True)
    assert result.retrain is not None and result.retrain.matches
    assert result.retrain.weights_compared
    # the old run records no machine: bit for bit is not promised, the tolerance is
    assert result.retrain.tolerance == CROSS_MACHINE_RTOL
    assert "does not record its machine" in result.retrain.why_tolerance
