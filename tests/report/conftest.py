"""A finished small GA run of three generations, shared by the report tests."""

from __future__ import annotations

import shutil

import pytest
from run_helpers import small_config


@pytest.fixture(scope="session")
def three_generations(tmp_path_factory):
    """Read-only; tests that change a run (or write its default report folder) use :func:`run_copy`."""
    from ga_nas.runner import start_run

    run_dir = tmp_path_factory.mktemp("report-run") / "small"
    config = small_config(**{"ga.generations": 3, "runner.backend": "inline", "runner.workers": 1})
    summary = start_run(config, run_dir, handle_signals=False)
    assert summary.status == "finished" and summary.generations == 3
    return run_dir


@pytest.fixture
def run_copy(three_generations, tmp_path):
    target = tmp_path / "run"
    shutil.copytree(three_generations, target)
    return target
