"""``fitness.cache: false`` (thesis Sec. 4.3.6): every member of every generation is trained anew,
seeded by (run seed, key, generation); the same with 1 and 2 workers; resumed == straight."""

from __future__ import annotations

import json

import pytest
from test_resume import outcome

from ga_nas.evolution import training_seed
from ga_nas.report import read_run
from ga_nas.runner import resume_run, start_run


def journal(run_dir):
    return [json.loads(line) for line in (run_dir / "evaluations.jsonl").read_text().splitlines()]


@pytest.mark.multiprocess
def test_every_member_trained_the_same_with_1_and_2_workers_and_after_a_resume(tmp_path, make_config):
    runs = {}
    for workers in (1, 2):
        run_dir = tmp_path / f"w{workers}"
        where = {"runner.workers": workers, **({"runner.backend": "inline"} if workers == 1 else {})}
        summary = start_run(make_config(**{"fitness.cache": False, **where}), run_dir, handle_signals=False)
        assert summary.status == "finished" and summary.generations == 4
        runs[workers] = run_dir
    records = journal(runs[2])
    assert len(records) == 6 * 4  # population x generations
    trainings = {r["training"] for r in records}
    assert len(trainings) == len(records)
    assert any(n > 1 for n in _per_key(records).values())  # keys trained again in later generations
    for r in records:
        key, rest = r["training"].rsplit("@", 1)
        generation, occurrence = (int(v) for v in rest.split("#"))
        assert key == r["key"] and generation == r["generation"]
        assert r["seed"] == training_seed(11, key, generation, occurrence)
    assert outcome(runs[1]) == outcome(runs[2])
    assert sorted(json.dumps(r["errors"], sort_keys=True) for r in journal(runs[1])) == sorted(
        json.dumps(r["errors"], sort_keys=True) for r in records)
    # history: no cache hits, a training per member; the report says so
    snapshot = read_run(runs[2])
    assert [row["trainings"] for row in snapshot.history] == [6, 6, 6, 6]
    assert [row["cache_hits"] for row in snapshot.history] == [0, 0, 0, 0]
    # a key's record is its best training, as the runner kept its weights
    for key, record in snapshot.records.items():
        same = [r for r in records if r["key"] == key]
        assert record.fitness == max(r["fitness"] for r in same)
    # resumed after 2 generations == straight
    straight = runs[1]
    split = tmp_path / "split"
    start_run(make_config(**{"fitness.cache": False, "runner.workers": 1, "ga.generations": 2}), split,
              handle_signals=False)
    second = resume_run(split, generations=4, handle_signals=False)
    assert second.status == "finished" and second.generations == 4
    assert outcome(split) == outcome(straight)
    assert sorted(r["training"] for r in journal(split)) == sorted(r["training"] for r in journal(straight))


def test_cache_on_trains_a_key_once(tmp_path, make_config):
    run_dir = tmp_path / "cached"
    start_run(make_config(**{"runner.backend": "inline", "runner.workers": 1}), run_dir, handle_signals=False)
    records = journal(run_dir)
    assert len({r["key"] for r in records}) == len(records) < 6 * 4
    assert all("training" not in r for r in records)


def _per_key(records):
    out: dict[str, int] = {}
    for r in records:
        out[r["key"]] = out.get(r["key"], 0) + 1
    return out


def test_nsga2_without_the_cache_gets_each_keys_accuracy_from_its_best_training(tmp_path, make_config):
    # before the run's data model was typed, this combination ended in a traceback: tell() was
    # given no accuracies, which NSGA-II ranks by
    config = make_config(**{"fitness.cache": False, "ga.selection": {"kind": "nsga2"}, "ga.elitism": 0,
                            "ga.population": 4, "ga.generations": 2, "runner.backend": "inline",
                            "runner.workers": 1})
    summary = start_run(config, tmp_path / "run", handle_signals=False)
    assert summary.status == "finished" and summary.generations == 2
    records = journal(tmp_path / "run")
    assert len(records) == 4 * 2
    front = (tmp_path / "run" / "pareto.csv").read_text().splitlines()
    assert len(front) >= 2  # a header and at least one member
    best: dict = {}  # key -> (fitness, training id, accuracy) of its best training in generation 1
    for r in records:
        if r["generation"] == 1:
            mine = (-r["fitness"], r["training"], r["accuracy"])
            best[r["key"]] = min(best.get(r["key"], mine), mine)
    from ga_nas.storage import CheckpointStore

    checkpoint, _ = CheckpointStore(tmp_path / "run" / "checkpoints").latest()
    told = checkpoint.payload["ga"]["accuracy"]
    assert best and all(told[key] == accuracy for key, (_, _, accuracy) in best.items())
