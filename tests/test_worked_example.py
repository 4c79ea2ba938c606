"""docs/worked_example.md, run at a small size: the commands of its bash block, in order.

The GA is cut down (population, generations, restarts) so that the chain takes seconds; the
findings it documents are asserted on what the evaluation writes: the error of mu is larger at
low |mu_u| than near saturation (not bin by bin), the error of alpha rises toward total sliding,
for the network and the look-up table alike.
"""

from __future__ import annotations

import json
import re
import shlex

import numpy as np
from testpaths import REPO_ROOT

SMALL = ["--set", "ga.population=8", "--set", "ga.generations=2", "--set", "training.restarts=2", "-q"]


def doc_commands() -> list[list[str]]:
    text = (REPO_ROOT / "docs" / "worked_example.md").read_text()
    block = re.search(r"## The commands\n\n```bash\n(.*?)```", text, re.S).group(1)
    return [shlex.split(line) for line in block.strip().splitlines()]


def mean_errors(bins, quantity):
    return np.array([b[quantity]["mean"] if b["count"] else np.nan for b in bins])


def test_the_worked_example_runs_and_shows_the_thesis_findings(tmp_path, monkeypatch, cli):
    (tmp_path / "configs").symlink_to(REPO_ROOT / "configs")
    monkeypatch.chdir(tmp_path)
    commands = doc_commands()
    assert [c[:2] for c in commands] == [["ga-nas", "run"], ["ga-nas", "export"], ["ga-nas", "dataset"],
                                         ["ga-nas", "evaluate"], ["ga-nas", "report"]]
    outputs = {}
    for command in commands:
        args = command[1:] + (SMALL if command[1] == "run" else [])
        code, out, err = cli(*args)
        assert code == 0, (command, err)
        outputs[command[1]] = out
    assert (tmp_path / "runs/sweeps/export/model.json").is_file()
    assert (tmp_path / "runs/sweeps/export/model.onnx").is_file()
    assert (tmp_path / "runs/sweeps/evaluation/accuracy.csv").is_file()
    assert (tmp_path / "runs/sweeps/report/index.html").is_file()
    result = json.loads(outputs["evaluate"])
    assert result["split"] == "test" and result["rows"] == 402  # the 4 kN sweeps
    for table in (result["bins"], result["baseline"]["bins"]):
        assert [b["lo"] for b in table] == [round(0.1 * i, 1) for i in range(10)]
        mu = mean_errors(table, "mu")
        alpha = mean_errors(table, "alpha")
        # the error of mu is larger in the three lowest bins than in the three highest ...
        assert np.nanmean(mu[:3]) > 2 * np.nanmean(mu[-3:]), mu
        # ... and the error of alpha rises toward total sliding
        assert alpha[-1] > 2 * np.nanmin(alpha[3:8]), alpha
