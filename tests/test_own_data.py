"""A user's own data, end to end, from a folder other than the project's: ``config init`` on a
fresh CSV of generic signals with a junk column, ``run``, ``export``, ``predict``, ``evaluate``;
the winner leaves the junk column out. Also the shipped example ``configs/own_data.yaml``, and
progress lines in a log while the run goes on."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
from testpaths import REPO_ROOT

# A tiny search (12 members, 8 generations, no hidden layer or one node): the input set
# {x1, x2} is found and wins for run seeds 1-10 on three data sets (checked by hand, 30 of 30
# runs); with the thesis's mutation rate 0.05 and 5 generations, seed 4 never samples it.
TINY = (
    "ga.population=12", "ga.generations=8", "ga.mutation.bit_prob=0.2",
    "encoding.hidden1.max=1", "encoding.hidden2.max=0",
    "training.epochs=50", "training.restarts=1", "runner.backend=inline",
)


def _sets(*items: str) -> list[str]:
    return [a for item in items for a in ("--set", item)]


def _fresh_csv(path, seed=0, n=300):
    rng = np.random.default_rng(seed)
    x1, x2, x3 = (rng.uniform(-1.0, 1.0, n) for _ in range(3))
    y = x1 + 0.5 * x2 + rng.normal(0.0, 0.05, n)  # x3 carries nothing about y
    pd.DataFrame({"x1": x1, "x2": x2, "x3": x3, "y": y}).to_csv(path, index=False)


def test_own_csv_from_config_init_to_evaluate_in_another_folder(cli, tmp_path, monkeypatch):
    (tmp_path / "data").mkdir()
    (tmp_path / "cfg").mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    _fresh_csv(tmp_path / "data" / "own.csv")
    monkeypatch.chdir(tmp_path)
    code, out, err = cli("config", "init", "--data", "data/own.csv", "--inputs", "x1,x2,x3", "--outputs", "y",
                         "--out", "cfg/run.yaml")
    assert code == 0, err
    text = (tmp_path / "cfg" / "run.yaml").read_text()
    assert "path: ../data/own.csv" in text and "fractions" in text and "INI: 0.05" in text

    monkeypatch.chdir(elsewhere)  # the config's data path is relative to the config file
    code, out, err = cli("run", "../cfg/run.yaml", "--run-dir", "run", *_sets(*TINY))
    assert code == 0, err
    assert "run finished" in out
    code, out, err = cli("export", "run", "--out", "model")
    assert code == 0, err
    model = json.loads((elsewhere / "model" / "model.json").read_text())
    assert [i["name"] for i in model["inputs"]] == ["x1", "x2"]  # the junk column x3 is dropped

    code, out, err = cli("predict", "model", "../data/own.csv", "--out", "pred.csv")
    assert code == 0, err
    pred = pd.read_csv(elsewhere / "pred.csv")
    assert list(pred.columns) == ["x1", "x2", "x3", "y", "split", "y_hat"]  # the run's split of each row
    # the linear winner reproduces y to the noise level (std 0.05)
    assert np.sqrt(np.mean((pred["y_hat"] - pred["y"]) ** 2)) < 0.07

    code, out, err = cli("evaluate", "model", "../data/own.csv", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["kind"] == "network"
    metrics = report["outputs"]["metrics"]["all"]["y"]
    assert metrics["n"] == 300 and metrics["r2"] > 0.99
    np.testing.assert_allclose(metrics["rmse"], np.sqrt(np.mean((pred["y_hat"] - pred["y"]) ** 2)), rtol=1e-12)
    np.testing.assert_allclose(metrics["mae"], np.mean(np.abs(pred["y_hat"] - pred["y"])), rtol=1e-12)
    code, out, err = cli("evaluate", "model", "../data/own.csv")
    assert code == 0 and "R2" in out and "y" in out, err


def test_the_own_data_example_config_runs_from_another_folder(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config = REPO_ROOT / "configs" / "own_data.yaml"
    code, out, err = cli("run", config, "--run-dir", "own", "--set", "runner.backend=inline")
    assert code == 0, err
    assert "best: in=x1+x2|h=-|out=y:linear" in out  # the column `noise` is left out


def test_a_run_into_a_log_writes_a_line_per_generation_while_it_goes(tmp_path):
    config = REPO_ROOT / "configs" / "own_data.yaml"
    log = tmp_path / "log.txt"
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    with log.open("w") as stdout:  # stdout is a file, not a terminal: `ga-nas run ... > log`
        proc = subprocess.Popen(
            [sys.executable, "-m", "ga_nas", "run", str(config), "--run-dir", str(tmp_path / "run"),
             *_sets("runner.backend=inline", "ga.generations=500")],
            stdout=stdout, stderr=subprocess.PIPE, text=True, cwd=tmp_path, env=env,
        )
        try:
            deadline = time.monotonic() + 120
            seen = ""
            while time.monotonic() < deadline and "generation 1 " not in seen:
                assert proc.poll() is None, proc.stderr.read()
                time.sleep(0.05)
                seen = log.read_text()
            running = proc.poll() is None
            os.kill(proc.pid, signal.SIGTERM)
            _, err = proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert running, "the lines came only at the end"
    lines = log.read_text().splitlines()
    assert lines[0].startswith("generation 0 (1 of 500): max "), lines[0]
    assert lines[1].startswith("generation 1 (2 of 500): max "), lines[1]
    assert proc.returncode == 3, err  # a run stopped by SIGTERM exits 3 (docs/operations.md)
    assert "run stopped" in log.read_text()
