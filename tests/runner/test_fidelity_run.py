"""Multi-fidelity evaluation in real runs (issue 22, point 2; ga_nas/runner/fidelity.py):
successive halving within each generation, deterministic over workers and backends, resumable
between rungs, with promoted members continuing their training exactly."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from run_helpers import small_config
from test_resume import INLINE, outcome

from ga_nas.runner import resume_run, start_run
from ga_nas.storage.history import read_history
from ga_nas.storage.journal import Journal
from ga_nas.storage.pareto import read_pareto
from ga_nas.storage.records import EvaluationRecord

SH = {"fitness.fidelity": {"kind": "successive_halving", "min_epochs": 2, "eta": 2}, "ga.generations": 3}
RUNGS = (2, 4, 8)  # min_epochs 2, eta 2, training.epochs 8


def _records(run_dir):
    return [EvaluationRecord.from_json(line) for line in Journal(run_dir / "evaluations.jsonl").records()]


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("fidelity") / "straight"
    start_run(small_config(**INLINE, **SH), run_dir, handle_signals=False)
    return run_dir


def test_every_rung_is_journaled_and_the_best_continue(straight):
    records = _records(straight)
    ids = [r.training for r in records]
    assert len(ids) == len(set(ids)), "a rung was trained twice"
    by_unit: dict[str, dict[int, EvaluationRecord]] = {}
    for r in records:
        unit, cap = r.training.rsplit("~e", 1)
        by_unit.setdefault(unit, {})[int(cap)] = r
    assert any(len(rungs) == 3 for rungs in by_unit.values()), "some network reached the full training"
    for rungs in by_unit.values():
        caps = sorted(rungs)
        assert tuple(caps) == RUNGS[: len(caps)]  # rung by rung from the first
        for low, high in zip(caps, caps[1:], strict=False):
            before, after = rungs[low], rungs[high]
            assert before.fidelity == low and before.resume is not None
            # a promoted member continues: what its restarts ran adds up, within the rung's epochs
            assert before.epochs <= after.epochs <= high and before.epochs_spent + after.epochs_spent <= 2 * high
            assert after.epochs_spent <= 2 * (high - low)  # two restarts (small_config)
    history = read_history(straight / "history.csv")
    assert [h.epochs for h in history] == [sum(r.epochs_spent for r in records if r.generation == h.generation)
                                           for h in history]
    info = json.loads((straight / "run.json").read_text())
    winner = max((r for r in records if r.key == info["best"]["key"]), key=lambda r: r.fidelity)
    assert winner.fidelity == 8, "the winner is a fully trained network"
    last = sorted((straight / "checkpoints").iterdir())[-1]  # the GA's own hall of fame agrees
    hall = json.loads(last.read_text())["payload"]["ga"]["hall_of_fame"]
    assert hall[0]["key"] == info["best"]["key"] and all(h["fidelity"] == 8 for h in hall[:1])
    fidelities = [h.get("fidelity") for h in hall]
    assert fidelities == sorted(fidelities, reverse=True), "the higher fidelity first"


def test_a_promotion_equals_a_straight_training_to_its_cap(straight):
    """The rung records of a promoted network: each equals the straight training to that rung's
    cap bit for bit (computed here, in this process), and the rung-1 record is the continuation
    of the journaled rung-0 state (again here); only the epochs it spent differ."""
    from ga_nas.fitness.evaluate import EvaluationTask, evaluate_member
    from ga_nas.runner.data import load_run_data
    from ga_nas.runner.setup import new_setup

    config = small_config(**INLINE, **SH)
    context = new_setup(config, load_run_data(config.data, seed=config.seed)).context
    records = {r.training: r for r in _records(straight)}
    units = [t.rsplit("~e", 1)[0] for t in records if t.endswith("~e8")]
    assert units, "some network was promoted to the full training"
    for unit in units:
        first, second, third = (records[f"{unit}~e{cap}"] for cap in RUNGS)
        base = EvaluationTask(first.key, first.genome, first.architecture.to_dict(), first.seed, first.generation)
        for record, cap in ((first, 2), (second, 4), (third, None)):
            alone = evaluate_member(replace(base, epochs=cap), context).record
            assert (alone.fitness, alone.accuracy, alone.errors, alone.epochs) == (
                record.fitness, record.accuracy, record.errors, record.epochs), (unit, cap)
        assert first.epochs_spent + second.epochs_spent + third.epochs_spent == alone.epochs_spent
        again = evaluate_member(replace(base, epochs=4, resume=first.resume), context).record
        assert (again.fitness, again.errors, again.epochs_spent, again.resume) == (
            second.fitness, second.errors, second.epochs_spent, second.resume)


@pytest.mark.parametrize("at", ["rung 0", "rung 1"])
def test_a_run_killed_between_rungs_resumes_to_the_straight_run(tmp_path, straight, at):
    """A crash after the first record of generation 1's rung (0: within the first rung; 1: after
    every rung-0 training, within the promotions), then a resume: the same run, nothing trained twice."""

    class Crash(Exception):
        pass

    class CrashAt:
        def __getattr__(self, name):
            return lambda *a, **k: None

        def on_evaluation(self, record):
            if record.generation == 1 and record.training.endswith("~e2" if at == "rung 0" else "~e4"):
                raise Crash

    killed = tmp_path / "killed"
    with pytest.raises(Crash):
        start_run(small_config(**INLINE, **SH), killed, progress=CrashAt(), handle_signals=False)
    journaled = [r.training for r in _records(killed)]
    assert any(t.endswith("~e2") for t in journaled if t)
    resume_run(killed, handle_signals=False)
    after = [r.training for r in _records(killed)]
    assert after[: len(journaled)] == journaled and len(after) == len(set(after))
    assert sorted(after) == sorted(r.training for r in _records(straight))
    assert outcome(killed) == outcome(straight)


@pytest.mark.multiprocess
def test_one_worker_two_workers_and_dask_give_the_same_run(tmp_path, straight):
    pytest.importorskip("distributed")
    two = tmp_path / "two"
    start_run(small_config(**SH, **{"runner.workers": 2, "runner.backend": "loky"}), two, handle_signals=False)
    assert outcome(two) == outcome(straight)
    dask = tmp_path / "dask"
    start_run(small_config(**SH, **{"runner.workers": 2, "runner.backend": "dask"}), dask, handle_signals=False)
    assert outcome(dask) == outcome(straight)


@pytest.mark.parametrize("changes", [{"fitness.cache": False}, {"ga.selection": {"kind": "nsga2"}},
                                     {"fitness.cache": False, "ga.selection": {"kind": "nsga2"}},
                                     {"ga.selection": {"kind": "rank"}}])
def test_with_cache_off_and_with_nsga2_a_stopped_run_resumes_exactly(tmp_path, changes):
    config = small_config(**INLINE, **SH, **changes)
    straight_dir = tmp_path / "straight"
    start_run(config, straight_dir, handle_signals=False)
    split = tmp_path / "split"
    start_run(config.model_copy(update={"ga": config.ga.model_copy(update={"generations": 1})}), split,
              handle_signals=False)
    resume_run(split, generations=3, handle_signals=False)
    assert outcome(split) == outcome(straight_dir)
    records = _records(straight_dir)
    assert {r.fidelity for r in records} <= set(RUNGS) and 8 in {r.fidelity for r in records}
    # the front holds fully trained networks only
    front = [m.key for m in read_pareto(straight_dir / "pareto.csv")]
    full = {r.key for r in records if r.fidelity == 8}
    assert front and set(front) <= full


def test_the_epoch_budget_stop_is_exact_with_rungs(tmp_path, straight):
    spent = np.cumsum([h.epochs for h in read_history(straight / "history.csv")])
    budget = int(spent[1])  # reached at the end of generation 1
    run_dir = tmp_path / "budget"
    summary = start_run(small_config(**INLINE, **SH, **{"ga.stop.max_epochs": budget}), run_dir, handle_signals=False)
    assert summary.generations == 2 and summary.stop_reason == "max_epochs"
    assert sum(h.epochs for h in read_history(run_dir / "history.csv")) == budget


@pytest.mark.parametrize(("fidelity", "message"), [
    ({"kind": "successive_halving", "min_epochs": 2, "eta": 1}, "fitness.fidelity.eta: Input should be greater than or equal to 2"),
    ({"kind": "successive_halving", "min_epochs": 9}, "fitness.fidelity.min_epochs = 9 is above training.epochs = 8"),
    ({"kind": "successive_halving", "min_epochs": 0}, "fitness.fidelity.min_epochs: Input should be greater than or equal to 1"),
    ({"kind": "halving"}, "fitness.fidelity: Input tag 'halving'"),
])
def test_bad_fidelity_settings_are_refused_naming_the_key(fidelity, message):
    from ga_nas.errors import ConfigError

    with pytest.raises(ConfigError, match=message):
        small_config(**{"fitness.fidelity": fidelity})


def test_the_cli_refuses_a_bad_fidelity_with_one_line_and_writes_nothing(tmp_path, cli):
    import yaml
    from run_helpers import SMALL_RUN

    doc = json.loads(json.dumps(SMALL_RUN))
    doc["fitness"]["fidelity"] = {"kind": "successive_halving", "min_epochs": 20, "eta": 3}
    path = tmp_path / "run.yaml"
    path.write_text(yaml.safe_dump(doc))
    code, out, err = cli("run", str(path), "--run-dir", str(tmp_path / "run"))
    assert code == 2 and err.count("\n") == 1 and err.startswith("ga-nas: error:")
    assert "fitness.fidelity.min_epochs = 20 is above training.epochs = 8" in err
    assert not (tmp_path / "run").exists()


def test_retraining_the_winner_replays_its_rungs_bit_for_bit(straight, tmp_path, cli):
    """``ga-nas export --retrain`` trains a multi-fidelity winner through the rungs it reached,
    continuing each from the last, and finds the recorded figures and the kept weights again."""
    records = _records(straight)
    rung1 = {r.training.rsplit("~e", 1)[0] for r in records if r.training.endswith("~e4")}
    through = next(r.key for r in records if r.training.endswith("~e8") and r.training[:-3] in rung1)  # 3 rungs
    code, out, err = cli("export", str(straight), "--out", str(tmp_path / "export"), "--member", through, "--retrain")
    assert code == 0, err
    assert "retrained" in out.lower() and "mismatch" not in (out + err).lower()
