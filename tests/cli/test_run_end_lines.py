"""The last lines of ``ga-nas run``: the report and export commands, which work as written."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest
import typer

CONFIG = (
    "name: x\nseed: 1\ndata: {path: d.csv, inputs: [a], outputs: [b], split: {fractions: [0.6, 0.2, 0.2]}}\n"
    "encoding: {hidden1: {max: 2}, hidden2: {max: 0}, activations: {hidden: [tanh], output: [linear]}}\n"
    "training: {epochs: 2}\nga: {population: 4, generations: 1, immigrants: 0}\nrunner: {backend: inline}\n"
)


def test_a_finished_run_ends_with_the_report_and_export_commands(cli, tmp_path, monkeypatch):
    import numpy as np
    import pandas as pd

    rng = np.random.default_rng(0)
    pd.DataFrame({"a": rng.uniform(size=40), "b": rng.uniform(size=40)}).to_csv(tmp_path / "d.csv", index=False)
    (tmp_path / "c.yaml").write_text(CONFIG)
    monkeypatch.chdir(tmp_path)
    code, out, err = cli("run", "c.yaml", "--run-dir", "my run", "-q")
    assert code == 0, err
    report, export = out.splitlines()[-2:]
    assert report == "write the report with: ga-nas report 'my run'"
    assert export == "export the winner with: ga-nas export 'my run' --out 'my run/export'"

    # both work as written (the shell's quoting undone as a shell would)
    for line, written in ((report, "my run/report/index.html"), (export, "my run/export/model.json")):
        argv = shlex.split(line.split(": ", 1)[1])
        assert argv[0] == "ga-nas"
        code, _, err = cli(*argv[1:])
        assert code == 0, err
        assert (tmp_path / written).is_file()


def test_a_stopped_run_names_the_report_then_how_to_continue(capsys):
    from ga_nas.cli.run import EXIT_STOPPED, _print_summary
    from ga_nas.runner.progress import RunSummary
    from ga_nas.storage.records import RunStatus

    summary = RunSummary(run_dir=Path("runs/my run"), status=RunStatus.STOPPED, stop_reason="signal",
                         generations=2, evaluations=9, best=None)
    with pytest.raises(typer.Exit) as stop:
        _print_summary(summary)
    assert stop.value.exit_code == EXIT_STOPPED
    lines = capsys.readouterr().out.splitlines()
    assert lines[-2:] == ["report so far: ga-nas report 'runs/my run'", "continue with: ga-nas resume 'runs/my run'"]
