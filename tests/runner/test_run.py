"""The GA run end to end: reproducibility across workers and backends, faults, bad configs."""

from __future__ import annotations

import csv
import json

import pytest

from ga_nas.config import load_config
from ga_nas.config.run import RunConfig
from ga_nas.encoding import GenomeLayout
from ga_nas.errors import ConfigError
from ga_nas.evolution import GeneticAlgorithm
from ga_nas.runner import start_run
from ga_nas.storage.history import TIMING_COLUMNS
from ga_nas.testing.faults import FaultyTrainer


def history(run_dir):
    with open(run_dir / "history.csv") as fh:
        return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(fh)]


def final_population(run_dir):
    return json.loads((run_dir / "generations.json").read_text())[-1]["members"]


def weights(run_dir):
    from safetensors.numpy import load_file

    return {p.parent.name: load_file(p) for p in sorted((run_dir / "weights").glob("*/model.safetensors"))}


def same_weights(a, b):
    import numpy as np

    return a.keys() == b.keys() and all(
        x.keys() == y.keys() and all(np.array_equal(x[t], y[t]) for t in x) for x, y in zip(a.values(), b.values(), strict=True)
    )


@pytest.mark.multiprocess
def test_same_result_with_one_worker_two_workers_and_dask(tmp_path, make_config):
    runs = {}
    for name, changes in {
        "one": {"runner.workers": 1},
        "two": {"runner.workers": 2},
        "dask": {"runner.backend": "dask", "runner.workers": 2, "runner.scheduler": "local"},
    }.items():
        run_dir = tmp_path / name
        summary = start_run(make_config(**changes), run_dir, handle_signals=False)
        assert summary.status == "finished" and summary.generations == 4
        runs[name] = run_dir
    reference = history(runs["one"])
    assert len(reference) == 4
    for name in ("two", "dask"):
        assert history(runs[name]) == reference, name
        assert final_population(runs[name]) == final_population(runs["one"]), name
        assert same_weights(weights(runs[name]), weights(runs["one"])), name
    # the journal holds one line per new network, with every field the issue lists
    records = [json.loads(line) for line in (runs["two"] / "evaluations.jsonl").read_text().splitlines()]
    assert len({r["key"] for r in records}) == len(records)
    for field in ("genome", "key", "architecture", "n_params", "errors", "fitness", "time_s", "status", "worker"):
        assert field in records[0]
    assert set(records[0]["errors"]) == {"train", "val", "test"}


@pytest.mark.multiprocess
def test_members_that_raise_crash_or_hang_get_fitness_zero_and_the_run_goes_on(tmp_path, make_config):
    config = make_config(**{"runner.eval_timeout_s": 2, "runner.retries": 1, "ga.generations": 2})
    layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
    first = list(GeneticAlgorithm(layout, config.ga, seed=config.seed).ask().pending())
    assert len(first) >= 4
    faults = {first[0]: "raise", first[1]: "exit", first[2]: "hang"}
    trainer = FaultyTrainer(config.trainer_config().model_dump(mode="json"), faults)
    summary = start_run(config, tmp_path / "run", trainer=trainer, handle_signals=False)
    assert summary.status == "finished" and summary.generations == 2
    records = {json.loads(line)["key"]: json.loads(line) for line in (tmp_path / "run" / "evaluations.jsonl").read_text().splitlines()}
    expected = {"raise": "raised RuntimeError: injected failure", "exit": "worker process died", "hang": "ran past the time limit"}
    for key, mode in faults.items():
        rec = records[key]
        assert rec["status"] == "failed" and rec["fitness"] == 0.0, rec
        assert rec["reason"].startswith(expected[mode]), rec["reason"]
        assert rec["attempts"] == 2 and len(rec["failures"]) == 2
    others = [r for k, r in records.items() if k not in faults]
    assert others and all(r["status"] == "ok" and r["fitness"] > 0 for r in others)


@pytest.mark.parametrize(
    "yaml_text, key",
    [
        ("ga: {populaton: 4}", "ga.populaton"),
        ("ga: {population: 1}", "ga.population"),
        ("fitness: {HNI1: -0.1}", "fitness.HNI1"),
        ("runner: {workers: 0}", "runner.workers"),
    ],
)
def test_bad_configs_name_the_key(tmp_path, yaml_text, key):
    base = "name: x\nseed: 1\ndata: {path: d.csv, inputs: [Fy], outputs: [mu]}\nencoding: {hidden1: {max: 2}, hidden2: {max: 0}}\n"
    path = tmp_path / "c.yaml"
    path.write_text(base + yaml_text + "\n")
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_config(path, RunConfig)


def test_unknown_input_column_is_refused_before_anything_is_written(tmp_path, cli):
    import pandas as pd

    pd.DataFrame({"Fy": [1.0, 2.0, 3.0], "mu": [0.1, 0.2, 0.3], "split": ["train", "val", "test"]}).to_csv(
        tmp_path / "d.csv", index=False
    )
    path = tmp_path / "c.yaml"
    path.write_text(
        f"name: x\nseed: 1\ndata: {{path: {tmp_path / 'd.csv'}, inputs: [Fy, Mzz], outputs: [mu]}}\n"
        "encoding: {hidden1: {max: 2}, hidden2: {max: 0}}\n"
    )
    code, out, err = cli("run", path, "--run-dir", tmp_path / "run", "-q")
    assert code != 0
    assert "Mzz" in err and "d.csv" in err
    assert not (tmp_path / "run").exists()


def test_run_refuses_an_existing_run_directory(tmp_path, make_config):
    config = make_config(**{"ga.generations": 1, "runner.backend": "inline", "runner.workers": 1})
    start_run(config, tmp_path / "run", handle_signals=False)
    before = (tmp_path / "run" / "history.csv").read_text()
    from ga_nas.errors import CheckpointError

    with pytest.raises(CheckpointError, match="already holds a run"):
        start_run(config, tmp_path / "run", handle_signals=False)
    assert (tmp_path / "run" / "history.csv").read_text() == before


@pytest.mark.parametrize(("config", "hint"), [
    ("configs/quickstart.yaml", "load the file with ga_nas.config.load_config(path, RunConfig) and pass the result"),
    ({"name": "x"}, "validate a mapping with ga_nas.config.validate(RunConfig, mapping)"),
])
def test_start_run_with_a_path_or_a_mapping_is_a_type_error_naming_the_argument(tmp_path, monkeypatch, config, hint):
    """Before issue 24: AttributeError: 'str' object has no attribute 'data'."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(TypeError) as refused:
        start_run(config)
    assert str(refused.value) == (f"start_run(config=...): expected a ga_nas.config.run.RunConfig, got "
                                  f"{type(config).__name__} {config!r}; {hint}")
    assert list(tmp_path.iterdir()) == []  # no runs/ folder, nothing written
