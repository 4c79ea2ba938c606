"""The typed run data: records, history rows, run info and state, the status vocabulary, the ranking."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping

import pytest

from ga_nas.errors import CheckpointError
from ga_nas.storage import EvaluationRecord, GenerationRow, GenerationStats, RunInfo, RunState, RunStatus
from ga_nas.storage.history import HISTORY_COLUMNS, LATER_COLUMNS, epochs_spent, read_history, write_history
from ga_nas.storage.records import (
    EvalStatus,
    FailureKind,
    best_record,
    keep_best_training,
    rank_key,
    ranking,
    record_fields,
)

ARCH = {"inputs": ["Fy"], "outputs": ["mu"], "hidden": [2], "activations": ["tanh"], "output_activation": "linear"}


def _record(key="k1", fitness=0.9, status="ok", **more) -> EvaluationRecord:
    doc = {
        "key": key, "genome": "0101", "generation": 1, "seed": 7, "architecture": ARCH, "n_params": 7,
        "status": status, "reason": None, "fitness": fitness, "accuracy": 0.8, "nrmse": {"mu": 0.1},
        "errors": {"train": {"mu": 0.01}, "val": {"mu": 0.02}, "test": {"mu": 0.03}}, "epochs": 5,
        "stop_reason": "epochs", "train_time_s": 0.1, "time_s": 0.2, **more,
    }
    return EvaluationRecord.from_json(doc)


def test_a_record_round_trips_and_reads_as_its_json():
    r = _record(worker="loky:1", attempts=1, failures=["x"], wall_time_s=0.3, training="k1@1#0", future_field=3,
                epochs_spent=12, cpu_time_s=0.25, fidelity=25, resume={"format": "x", "restarts": [{"f8": "AAA="}]})
    doc = r.to_json()
    assert r.resume == {"format": "x", "restarts": [{"f8": "AAA="}]} and doc["resume"] == r.resume
    assert EvaluationRecord.from_json(json.loads(json.dumps(doc))) == r
    assert doc["future_field"] == 3  # kept for the version that wrote it
    assert r.fitness == 0.9 and r.to_json() == doc
    assert not isinstance(r, Mapping)  # a typed record, read by its attributes (its JSON for scripts)
    assert r.status is EvalStatus.OK and r.trained and r.ok and r.inputs == ["Fy"]
    assert r.error("test", "mu") == 0.03 and r.error("test", "alpha") is None
    assert "sha256" not in EvaluationRecord.from_json({**doc, "sha256": "abc"}).to_json()
    assert set(record_fields()) <= set(doc) | {"failure_kind"}


@pytest.mark.parametrize(
    ("change", "message"),
    [({"status": "maybe"}, "status = 'maybe'"), ({"fitness": math.nan}, "fitness = nan"),
     ({"key": ""}, "key = ''"), ({"record_version": 9}, "record_version 9"),
     ({"failure_kind": "cosmic"}, "failure_kind = 'cosmic'"), ({"fidelity": -1}, "fidelity = -1"),
     ({"resume": [1.0]}, "resume = .1.0.; expected a training state mapping")],
)
def test_a_bad_record_is_refused_naming_the_field(change, message):
    doc = {**_record().to_json(), **change}
    with pytest.raises(CheckpointError, match=message.replace("(", r"\(")):
        EvaluationRecord.from_json(doc, where="evaluations.jsonl: record 3")


def test_a_failed_record_knows_why():
    r = EvaluationRecord.failed(key="k", genome="01", generation=0, seed=1, architecture=ARCH, n_params=7,
                                reason="worker process died (exit code -9)")
    assert r.failure_kind is FailureKind.INFRASTRUCTURE and not r.trained and r.fitness == 0.0
    assert EvaluationRecord.failed(key="k", genome="01", generation=0, seed=1, architecture=ARCH, n_params=7,
                                   reason="raised ValueError").failure_kind is FailureKind.MEMBER


def test_one_ranking_higher_fitness_first_then_the_smaller_key():
    records = [_record("b", 0.5), _record("a", 0.5), _record("c", 0.9), _record("d", 0.0, status="failed",
                                                                                 reason="x", nrmse=None)]
    assert [r.key for r in ranking(records)] == ["c", "a", "b"]  # failed ones are not ranked
    assert best_record(records).key == "c" and rank_key(records[0]) == (-math.inf, -0.5, "b")


def test_a_multi_fidelity_ranking_compares_like_with_like():
    """The higher fidelity first, whatever the fitness; a full training of the default
    evaluation (no fidelity) ranks with the highest."""
    low, full, default = _record("a", 0.99, fidelity=25), _record("b", 0.5, fidelity=200), _record("c", 0.4)
    assert [r.key for r in ranking([low, full, default])] == ["c", "b", "a"]
    assert [r.key for r in ranking([low, _record("d", 0.98, fidelity=25)])] == ["a", "d"]
    kept: dict = {}
    assert keep_best_training(kept, _record("k", 0.9, training="k~e25", fidelity=25))
    assert keep_best_training(kept, _record("k", 0.8, training="k~e75", fidelity=75))
    assert not keep_best_training(kept, _record("k", 0.95, training="k~e25b", fidelity=25))
    assert kept["k"].training == "k~e75"


def test_the_best_training_of_a_key_wins_and_ties_go_to_the_smaller_id():
    kept: dict = {}
    assert keep_best_training(kept, _record("k", 0.5, training="k@0#1"))
    assert keep_best_training(kept, _record("k", 0.5, training="k@0#0"))
    assert not keep_best_training(kept, _record("k", 0.5, training="k@1#0"))
    assert not keep_best_training(kept, _record("k", 0.4, training="k@0#00"))
    assert kept["k"].training == "k@0#0"


@pytest.mark.parametrize(
    ("written", "live", "status", "state"),
    [("running", True, RunStatus.RUNNING, "running"), ("running", False, RunStatus.INTERRUPTED, "resumable"),
     ("stopped", False, RunStatus.STOPPED, "resumable"), ("finished", False, RunStatus.FINISHED, "finished"),
     (None, False, RunStatus.INTERRUPTED, "resumable"), ("finished", True, RunStatus.RUNNING, "running")],
)
def test_one_status_vocabulary(written, live, status, state):
    observed = RunStatus.observed(written, live=live)
    assert observed is status and observed.state == state


def test_run_info_keeps_unknown_fields_and_fields_cleared_to_none():
    doc = {"schema_version": 1, "name": "x", "data_utilisation": None, "later": {"a": 1}}
    info = RunInfo.from_json(doc)
    assert info.to_json() == doc and "data_utilisation" in info.present
    changed = info.update(status="finished", pid=None)
    assert changed.to_json() == {**doc, "status": "finished", "pid": None}
    with pytest.raises(CheckpointError, match="schema version 7"):
        RunInfo.from_json({"schema_version": 7})
    with pytest.raises(TypeError, match="no field colour"):
        info.update(colour="red")


def test_run_state_round_trips_and_a_bad_payload_is_named():
    state = RunState(
        ga={"next_generation": 1}, records={"k1": _record()}, best_keys=("k1",),
        populations=({"generation": 0, "members": []},),
        stats=(GenerationStats(generation=0, cache_hits=0, failures=0, time_s=0.5, trainings=1),),
        config_hash="h", data_fingerprint="f",
    )
    doc = json.loads(json.dumps(state.to_json()))
    assert RunState.from_json(doc) == state and "trainings" not in doc
    with pytest.raises(CheckpointError, match="expected 'ga_nas.run.checkpoint/1'"):
        RunState.from_json({**doc, "schema": "other/1"})
    with pytest.raises(CheckpointError, match="lacks or mistypes 'best_keys'"):
        RunState.from_json({k: v for k, v in doc.items() if k != "best_keys"}, where="gen-000001.json")


def _row(generation: int, **more) -> GenerationRow:
    doc = {c: 0.5 for c in HISTORY_COLUMNS} | {"generation": generation, "best_key": "k", "best_genome": "01",
                                               "n_members": 4, "n_requested": 4, "n_new_keys": 3,
                                               "cache_hits": 1, "failures": 0, "trainings": 3, "epochs": 40} | more
    return GenerationRow.from_json(doc)


def test_history_rows_round_trip_bit_for_bit_and_read_strictly_or_tolerantly(tmp_path):
    rows = [_row(0, max_fitness=0.1 + 0.2), _row(1, time_s=1e-300)]
    path = tmp_path / "history.csv"
    write_history(path, rows)
    assert read_history(path) == rows
    assert rows[0]["cache_hits"] == 1 and list(rows[0]) == list(HISTORY_COLUMNS)
    path.write_text(path.read_text() + "2,x" + "," * (len(HISTORY_COLUMNS) - 2) + "\n")
    with pytest.raises(ValueError, match="line 4"):
        read_history(path)
    problems: list[str] = []
    assert read_history(path, problems) == rows and "line 4 skipped" in problems[0]


def test_a_history_and_checkpoint_stats_written_before_the_compute_columns_read_them_as_none(tmp_path):
    old_columns = [c for c in HISTORY_COLUMNS if c not in LATER_COLUMNS]
    raw = {c: "1" for c in old_columns} | {"best_key": "k", "best_genome": "0"}
    row = GenerationRow.from_csv_row(raw)
    assert row.epochs is None and row.cpu_time_s is None
    assert row.to_csv_row()["epochs"] == "" and GenerationRow.from_csv_row(row.to_csv_row()) == row
    old_stats = {"generation": 0, "cache_hits": 0, "failures": 0, "time_s": 0.5, "trainings": 1}
    stats = GenerationStats.from_json(old_stats)
    assert stats.epochs is None and stats.to_json() == old_stats  # written back as it was
    new = GenerationStats(generation=1, cache_hits=0, failures=0, time_s=0.5, trainings=2, epochs=30, cpu_time_s=0.2)
    assert GenerationStats.from_json(new.to_json()) == new
    assert epochs_spent([stats, new]) == 30


def test_a_record_written_before_the_compute_fields_reads_them_as_none_and_writes_back_unchanged():
    r = _record()
    assert r.epochs_spent is None and r.cpu_time_s is None
    assert "epochs_spent" not in r.to_json() and "cpu_time_s" not in r.to_json()


def test_a_history_without_the_trainings_column_reads_its_new_keys():
    raw = {c: "1" for c in HISTORY_COLUMNS if c != "trainings"} | {"best_key": "k", "best_genome": "0"}
    assert GenerationRow.from_csv_row(raw).trainings == 1
