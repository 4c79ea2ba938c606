"""Checkpoints and resume: a stopped, killed or damaged run ends exactly like an uninterrupted one."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from ga_nas.errors import CheckpointError, ConfigError
from ga_nas.runner import resume_run, start_run
from ga_nas.storage import CheckpointStore
from ga_nas.storage.history import TIMING_COLUMNS


def history(run_dir):
    with open(run_dir / "history.csv") as fh:
        return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(fh)]


def outcome(run_dir):
    """Everything that must match between two runs: history, final population, winner, weights."""
    from safetensors.numpy import load_file

    info = json.loads((run_dir / "run.json").read_text())
    weights = {
        p.parent.name: {k: v.tolist() for k, v in load_file(p).items()}
        for p in sorted((run_dir / "weights").glob("*/model.safetensors"))
    }
    return {
        "history": history(run_dir),
        "population": json.loads((run_dir / "generations.json").read_text())[-1]["members"],
        "best": info["best"],
        "weights": weights,
    }


#: One worker, in the test's process: for the tests that are not about worker processes.
INLINE = {"runner.backend": "inline", "runner.workers": 1}


def journal_keys(run_dir):
    return [json.loads(line)["key"] for line in (run_dir / "evaluations.jsonl").read_text().splitlines()]


@pytest.mark.parametrize("workers", [1, pytest.param(2, marks=pytest.mark.multiprocess)])
def test_k_generations_then_resume_equals_n_straight(tmp_path, make_config, workers):
    where = {"runner.workers": workers, "runner.backend": "inline" if workers == 1 else "loky"}
    straight = tmp_path / "straight"
    start_run(make_config(**where), straight, handle_signals=False)
    split = tmp_path / "split"
    first = start_run(make_config(**where, **{"ga.generations": 2}), split, handle_signals=False)
    assert first.generations == 2
    # with two workers, the resume runs on one, in-process: another worker count and backend is allowed
    other = {"workers": 1, "backend": "inline"} if workers == 2 else {}
    second = resume_run(split, generations=4, handle_signals=False, **other)
    assert second.status == "finished" and second.generations == 4
    assert outcome(split) == outcome(straight)
    assert sorted(journal_keys(split)) == sorted(journal_keys(straight))  # nothing trained twice


def _run_script(config_doc, run_dir, delay_s):
    return textwrap.dedent(
        f"""
        import json
        from ga_nas.config import validate
        from ga_nas.config.run import RunConfig
        from ga_nas.runner import start_run
        from ga_nas.testing.faults import FaultyTrainer
        config = validate(RunConfig, json.loads({json.dumps(json.dumps(config_doc))}))
        trainer = FaultyTrainer(config.trainer_config().model_dump(mode="json"), delay_s={delay_s})
        start_run(config, {str(run_dir)!r}, trainer=trainer)
        """
    )


@pytest.mark.multiprocess
def test_sigkill_in_the_middle_of_a_generation_then_resume(tmp_path, make_config):
    straight = tmp_path / "straight"  # the reference, in-process (any backend gives the same run)
    start_run(make_config(**INLINE), straight, handle_signals=False)
    # the first generation after the initial one that trains at least two new networks
    target = next(int(r["generation"]) for r in history(straight) if int(r["generation"]) >= 1 and int(r["n_new_keys"]) >= 2)

    killed = tmp_path / "killed"
    doc = make_config(**{"runner.workers": 1}).model_dump(mode="json")  # one at a time: a wide window
    proc = subprocess.Popen([sys.executable, "-c", _run_script(doc, killed, 0.5)], start_new_session=True)
    journal = killed / "evaluations.jsonl"
    deadline = time.monotonic() + 180
    try:
        while time.monotonic() < deadline:
            if journal.exists():
                gens = [json.loads(line)["generation"] for line in journal.read_text().splitlines() if line.strip()]
                if target in gens:
                    break
            time.sleep(0.02)
        else:
            pytest.fail(f"the run did not reach generation {target}")
        os.killpg(proc.pid, signal.SIGKILL)  # the run and its worker processes
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    before = journal_keys(killed)
    checkpoint, _ = CheckpointStore(killed / "checkpoints").latest()
    assert checkpoint is not None and checkpoint.generation == target  # generation `target` unfinished
    interrupted = [k for k in before if k not in checkpoint.payload["records"]]
    assert interrupted, "some members of the interrupted generation were journaled"

    resume_run(killed, workers=2, handle_signals=False)
    after = journal_keys(killed)
    assert after[: len(before)] == before
    assert len(after) == len(set(after)), "a journaled member was trained again"
    assert outcome(killed) == outcome(straight)


@pytest.mark.parametrize("damage", ["truncate", "alter"])
def test_damaged_checkpoint_is_detected_and_the_previous_one_used(tmp_path, make_config, damage):
    straight = tmp_path / "straight"
    start_run(make_config(**INLINE), straight, handle_signals=False)
    run = tmp_path / "run"
    start_run(make_config(**INLINE, **{"ga.generations": 3}), run, handle_signals=False)
    newest = run / "checkpoints" / "gen-000003.json"
    text = newest.read_text()
    newest.write_text(text[: len(text) // 3] if damage == "truncate" else text.replace('"fitness": 0.', '"fitness": 1.', 1))
    damaged = newest.read_text()
    with pytest.raises(CheckpointError, match="gen-000003.json"):
        CheckpointStore.read(newest)
    messages = []

    class Collect:
        def on_generation_start(self, *a): pass
        def on_evaluation(self, *a): pass
        def on_generation_end(self, *a): pass
        def message(self, text): messages.append(text)

    resume_run(run, generations=4, progress=Collect(), handle_signals=False)
    assert any("gen-000003.json" in m for m in messages)
    kept = run / "checkpoints" / "gen-000003.json.damaged"
    assert kept.read_text() == damaged  # the damaged file is kept, not overwritten
    assert outcome(run) == outcome(straight)


def test_resume_refuses_a_changed_config_naming_the_key(tmp_path, make_config):
    run = tmp_path / "run"
    start_run(make_config(**INLINE, **{"ga.generations": 1}), run, handle_signals=False)
    with pytest.raises(ConfigError, match=r"ga\.population"):
        resume_run(run, set_values={"ga.population": 8}, handle_signals=False)
    config_yaml = run / "config.yaml"
    text = config_yaml.read_text()
    config_yaml.write_text(text.replace("epochs: 8", "epochs: 9"))
    with pytest.raises(ConfigError, match=r"training\.epochs"):
        resume_run(run, generations=2, handle_signals=False)
    config_yaml.write_text(text)
    assert resume_run(run, generations=2, handle_signals=False).generations == 2


def test_resume_refuses_changed_data(tmp_path, make_config):
    import pandas as pd

    frame = pd.DataFrame({"Fy": range(30), "Mz": range(30), "Fz": [4000.0] * 30, "alpha": [0.1] * 30,
                          "mu_u": [float(i % 7) for i in range(30)], "split": ["train", "val", "test"] * 10})
    frame["Fy"] = frame["Fy"].astype(float)
    frame["Mz"] = (frame["Mz"] ** 2).astype(float)
    frame["alpha"] = frame["Fy"] / 100
    path = tmp_path / "d.csv"
    frame.to_csv(path, index=False)
    config = make_config(**INLINE, **{"ga.generations": 1, "data.generate": None, "data.path": str(path)})
    run = tmp_path / "run"
    start_run(config, run, handle_signals=False)
    frame.loc[3, "Fy"] = 99.0
    frame.to_csv(path, index=False)
    with pytest.raises(ConfigError, match="data changed"):
        resume_run(run, generations=2, handle_signals=False)


def test_a_kill_between_saving_weights_and_journaling_is_resumed(tmp_path, make_config):
    """Weights are saved before the journal line; a kill in between leaves weights of a member
    that is not journaled. The resumed run trains it again (to the same weights) and goes on."""
    straight = tmp_path / "straight"
    start_run(make_config(**INLINE), straight, handle_signals=False)
    run = tmp_path / "run"
    start_run(make_config(**INLINE, **{"ga.generations": 2}), run, handle_signals=False)
    from ga_nas.storage.run_dir import weights_slug

    lines = (run / "evaluations.jsonl").read_text().splitlines()
    last_gen = [json.loads(x) for x in lines if json.loads(x)["generation"] == 1]
    with_weights = [r for r in last_gen if (run / "weights" / weights_slug(r["key"])).is_dir()]
    assert with_weights, "a member of generation 1 is among the best"
    victim = with_weights[-1]["key"]
    (run / "evaluations.jsonl").write_text("\n".join(x for x in lines if json.loads(x)["key"] != victim) + "\n")
    (run / "checkpoints" / "gen-000002.json").unlink()  # the kill came before generation 1 ended
    resume_run(run, generations=4, handle_signals=False)
    assert outcome(run) == outcome(straight)
