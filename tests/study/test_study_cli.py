"""``ga-nas study``, and ``ga-nas status`` / ``ga-nas report`` of a study folder: refusals (one
line, exit 2, nothing written), the lines it prints, and a study killed in another process."""

from __future__ import annotations

import copy
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from run_helpers import SMALL_RUN


def write_config(tmp_path: Path, **changes) -> Path:
    doc = copy.deepcopy(SMALL_RUN)
    doc["runner"] = {"backend": "inline", "workers": 1, "eval_timeout_s": 60, "retries": 1}
    for dotted, value in changes.items():
        node = doc
        *parents, last = dotted.split(".")
        for part in parents:
            node = node[part]
        node[last] = value
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ga-nas: error: ")
    return lines[0]


def test_seeds_zero_is_refused_and_nothing_is_written(cli, tmp_path):
    out = tmp_path / "study"
    code, _, err = cli("study", write_config(tmp_path), "--seeds", "0", "--out", out)
    assert code == 2
    assert _one_error_line(err) == "ga-nas: error: --seeds 0: a study needs at least one seed (an integer >= 1)"
    assert not out.exists()


def test_a_config_that_does_not_validate_is_refused_and_nothing_is_written(cli, tmp_path):
    out = tmp_path / "study"
    code, _, err = cli("study", write_config(tmp_path, **{"ga.populaton": 6}), "--seeds", "3", "--out", out)
    assert code == 2
    assert "ga.populaton: unknown key; did you mean 'population'?" in _one_error_line(err)
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["small.yaml"]


def test_bad_data_leaves_no_study_folder(cli, tmp_path):
    out = tmp_path / "study"
    config = write_config(tmp_path, **{"data.inputs": ["Fy", "Mz", "nonexistent"]})
    code, _, err = cli("study", config, "--seeds", "2", "--out", out)
    assert code == 2
    assert "nonexistent" in _one_error_line(err)
    assert not out.exists()


def test_a_changed_config_is_refused_on_resume_naming_the_key(cli, straight, tmp_path):
    out = tmp_path / "study"
    shutil.copytree(straight[0], out)
    before = (out / "study.json").read_bytes()
    code, _, err = cli("study", write_config(tmp_path, **{"ga.population": 8}), "--seeds", "3", "--out", out)
    assert code == 2
    assert _one_error_line(err) == (
        f"ga-nas: error: {out}/study.json: the study was started with another config (changed: ga.population); "
        "continue it with the config it was started with, or choose another --out")
    assert (out / "study.json").read_bytes() == before
    code, _, err = cli("study", write_config(tmp_path), "--seeds", "2", "--out", out)
    assert code == 2 and "--seeds 2: " in _one_error_line(err) and "give at least 3" in err
    # where the work runs is not the study's identity
    code, out_text, _ = cli("study", write_config(tmp_path, **{"runner.backend": "loky"}), "--seeds", "3",
                            "--out", out, "-q")
    assert code == 0 and "(0 started, 0 resumed, 6 reused)" in out_text


def test_a_folder_that_is_not_a_study_is_refused(cli, tmp_path):
    out = tmp_path / "taken"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    code, _, err = cli("study", write_config(tmp_path), "--seeds", "1", "--out", out)
    assert code == 2 and "is not a study folder (no study.json)" in _one_error_line(err)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


@pytest.mark.parametrize("text, message", [
    ("3:foo", "--baseline: unknown activation 'foo'; allowed: linear, logistic, tanh"),
    ("x3", "--baseline 'x3': the hidden sizes 'x3' are not integers"),
    ("3,2,1", "--baseline [3, 2, 1]: up to two hidden layers"),
])
def test_a_bad_baseline_is_refused(cli, tmp_path, text, message):
    out = tmp_path / "study"
    code, _, err = cli("study", write_config(tmp_path), "--seeds", "1", "--out", out, "--baseline", text)
    assert code == 2 and message in _one_error_line(err)
    assert not out.exists()


def test_status_and_report_understand_a_study_folder(cli, straight, tmp_path):
    out = tmp_path / "study"
    shutil.copytree(straight[0], out)
    code, text, _ = cli("status", out)
    assert code == 0
    assert "state      finished: 6 of 6 run(s) finished" in text
    assert "runs/seed-12" in text and "baselines/3-3tanh-2linear/seed-13" in text
    code, text, _ = cli("status", out, "--json")
    status = json.loads(text)
    assert status["state"] == "finished" and status["seeds"] == [11, 12, 13] and status["runs_finished"] == 6
    code, text, _ = cli("report", out)
    assert code == 0 and f"wrote {out / 'report' / 'index.html'}" in text
    page = (out / "report" / "index.html").read_text()
    assert 'content="ga-nas study report"' in page and "inputs.png" in page and "winners" in page
    # a run removed: the study is resumable, the report covers the runs that remain
    shutil.rmtree(out / "runs" / "seed-13")
    code, text, _ = cli("status", out)
    assert "resumable: 5 of 6" in text and f"continue with: ga-nas study {out}" in text
    code, text, _ = cli("report", out)
    assert code == 0 and "5 of 6 run(s) have finished" in text


def test_a_study_prints_what_it_did_and_how_to_go_on(cli, straight, tmp_path):
    out = tmp_path / "study"
    shutil.copytree(straight[0], out)
    code, text, _ = cli("study", out, "-q")  # the folder alone: its own config and seeds
    assert code == 0
    assert "study finished: 6 of 6 run(s) finished (0 started, 0 resumed, 6 reused)" in text
    assert "winners' inputs: Fy " in text and f"write the report with: ga-nas report {out}" in text


@pytest.mark.multiprocess
@pytest.mark.slow
def test_a_study_killed_in_its_own_process_resumes_to_the_straight_result(straight, tmp_path):
    """Two runs at a time in processes of their own; SIGKILL of the study once the first has
    finished (its runs stop at a safe point), then the same command again."""
    out = tmp_path / "study"
    args = [sys.executable, "-m", "ga_nas.cli", "study", str(write_config(tmp_path)), "--seeds", "3", "--out",
            str(out), "--workers", "2", "--baseline", "3", "-q"]
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if any(json.loads(p.read_text()).get("status") == "finished" for p in out.glob("runs/*/run.json")):
            break
        time.sleep(0.1)
    os.kill(process.pid, signal.SIGKILL)
    process.wait(30)
    time.sleep(3)  # the runs stop at their next safe point (SIGTERM on the study's death)
    states = {p.parent.name: json.loads(p.read_text())["status"] for p in out.glob("*/**/run.json")}
    assert "finished" in states.values()
    result = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert json.loads((out / "study.json").read_text())["aggregates"] == straight[1].aggregates
