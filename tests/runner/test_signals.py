"""Ctrl-C (SIGINT) and SIGTERM stop a run at the next safe point; it says how to resume, and
the resumed run equals an uninterrupted one."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from run_helpers import SMALL_RUN

from ga_nas.runner import resume_run, start_run


def _wait_for_journal(run_dir, n, proc, timeout=120):
    journal = run_dir / "evaluations.jsonl"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"the run ended before it could be interrupted (exit {proc.returncode})")
        if journal.exists() and len(journal.read_text().splitlines()) >= n:
            return
        time.sleep(0.02)
    pytest.fail("the run did not start evaluating")


def _slow_config(tmp_path):
    doc = json.loads(json.dumps(SMALL_RUN))
    # slow evaluations (about a second each), so that the signal lands inside a generation
    doc["training"] = {"kind": "lm", "epochs": 1500, "restarts": 4, "max_fail": 1500, "min_grad": 0.0}
    doc["runner"]["workers"] = 1
    doc["ga"]["generations"] = 2
    path = tmp_path / "slow.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path, doc


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_the_cli_run_at_a_safe_point_and_resume_finishes_it(tmp_path, signum, make_config):
    path, doc = _slow_config(tmp_path)
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ga_nas.cli", "run", str(path), "--run-dir", str(run_dir), "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        _wait_for_journal(run_dir, 1, proc)
        os.kill(proc.pid, signum)  # the run process only, as a terminal's Ctrl-C or `kill` would
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "stopped" in out and f"ga-nas resume {run_dir}" in out, out
    info = json.loads((run_dir / "run.json").read_text())
    assert info["status"] == "stopped" and not (run_dir / "run.lock").exists()
    records = [json.loads(line) for line in (run_dir / "evaluations.jsonl").read_text().splitlines()]
    assert records and all(r["status"] == "ok" for r in records)  # an interrupted member is not journaled as failed
    assert info["generations"] < doc["ga"]["generations"]

    if signum != signal.SIGTERM:
        return  # the resume is the same after either signal; check it once
    from ga_nas.config import load_config
    from ga_nas.config.run import RunConfig

    straight = tmp_path / "straight"
    start_run(load_config(path, RunConfig), straight, handle_signals=False)
    resume_run(run_dir, handle_signals=False)
    for name in ("history.csv", "generations.json"):
        a, b = ((d / name).read_text() for d in (run_dir, straight))
        if name == "history.csv":  # the time column differs, nothing else
            a, b = ([line.rsplit(",", 1)[0] for line in x.splitlines()] for x in (a, b))
        assert a == b, name
