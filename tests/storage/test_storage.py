from __future__ import annotations

import pytest

from ga_nas.atomic import atomic_write_text
from ga_nas.errors import CheckpointError
from ga_nas.storage import CheckpointStore, Journal, RunDirectory


def test_atomic_write_leaves_old_file_on_failure(tmp_path):
    path = tmp_path / "a.txt"
    atomic_write_text(path, "old")

    class Boom(Exception):
        pass

    from ga_nas.atomic import atomic_open

    with pytest.raises(Boom), atomic_open(path) as fh:
        fh.write("new, half written")
        raise Boom
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]  # no temporary left behind


def record(key, fitness):
    """A valid evaluation record (the journal validates its schema)."""
    return {"key": key, "genome": "0101", "generation": 0, "seed": 1, "status": "ok", "fitness": fitness,
            "accuracy": fitness, "n_params": 5, "architecture": {}, "errors": {}}


def test_journal_round_trip_and_torn_tail(tmp_path):
    journal = Journal(tmp_path / "evaluations.jsonl")
    journal.append(record("a", 0.5))
    journal.append(record("b", 0.25))
    with open(journal.path, "a") as fh:  # a kill in the middle of a write
        fh.write('{"key": "c", "fitn')
    assert [r["key"] for r in journal.records()] == ["a", "b"]
    assert journal.read()[1] == []  # a torn last line is not damage
    removed = journal.repair_torn_tail()
    assert removed == len('{"key": "c", "fitn')
    journal.append(record("c", 1.0))
    assert [r["key"] for r in journal.records()] == ["a", "b", "c"]


def test_journal_damage_in_the_middle_is_named_and_quarantined(tmp_path):
    path = tmp_path / "evaluations.jsonl"
    journal = Journal(path)
    journal.append(record("a", 0.5))
    with open(path, "a") as fh:
        fh.write("not json\n")
    journal.append(record("b", 0.5))
    records, problems = journal.read()
    assert [r["key"] for r in records] == ["a", "b"]
    assert [str(p) for p in problems] == [f"{path}: line 2 is not valid JSON"]
    assert [p.line for p in journal.quarantine()] == [2]
    assert (tmp_path / "evaluations.jsonl.damaged").read_text() == "not json\n"
    assert journal.read() == (records, [])


def test_checkpoint_keep_and_verify(tmp_path):
    store = CheckpointStore(tmp_path / "checkpoints", keep=2)
    for g in range(1, 5):
        store.save(g, {"generation": g, "population": [[0, 1], [1, 0]]})
    assert [p.name for p in store.paths()] == ["gen-000003.json", "gen-000004.json"]
    ckpt, problems = store.latest()
    assert ckpt is not None and ckpt.generation == 4 and not problems
    assert ckpt.payload["population"] == [[0, 1], [1, 0]]


@pytest.mark.parametrize("damage", ["truncate", "alter"])
def test_damaged_checkpoint_is_named_and_previous_one_used(tmp_path, damage):
    store = CheckpointStore(tmp_path, keep=3)
    store.save(1, {"best": 0.1})
    newest = store.save(2, {"best": 0.2})
    text = newest.read_text()
    if damage == "truncate":
        newest.write_text(text[: len(text) // 2])
    else:
        newest.write_text(text.replace("0.2", "0.9"))
    with pytest.raises(CheckpointError, match="gen-000002.json"):
        CheckpointStore.read(newest)
    ckpt, problems = store.latest()
    assert ckpt is not None and ckpt.generation == 1
    assert len(problems) == 1 and "gen-000002.json" in str(problems[0])
    moved = CheckpointStore.quarantine(newest)
    assert moved.exists() and not newest.exists() and moved.read_text() != text


def test_run_directory_refuses_existing_run_and_nonempty_folder(tmp_path):
    rd = RunDirectory(tmp_path / "run")
    rd.create("seed: 1\n", {"name": "x"})
    assert rd.read_info().name == "x"
    with pytest.raises(CheckpointError, match="already holds a run"):
        rd.create("seed: 2\n", {"name": "y"})
    assert rd.config_path.read_text() == "seed: 1\n"
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    with pytest.raises(CheckpointError, match="not empty"):
        RunDirectory(other).create("seed: 1\n", {})
    assert (other / "notes.txt").read_text() == "keep me"
