"""A finished small GA run (loky worker, as in production) shared by the export tests."""

from __future__ import annotations

import shutil

import pytest
from run_helpers import small_config


@pytest.fixture(scope="session")
def finished_run(tmp_path_factory):
    """A finished 2-generation run: 3 networks kept (``storage.keep_best``), more evaluated.

    Read-only: tests that change a run work on :func:`run_copy`.
    """
    from ga_nas.report import read_run
    from ga_nas.runner import start_run

    run_dir = tmp_path_factory.mktemp("export-run") / "small"
    start_run(small_config(**{"ga.generations": 2, "runner.backend": "inline", "runner.workers": 1}), run_dir,
              handle_signals=False)
    snapshot = read_run(run_dir)
    ranking = snapshot.ranking()
    # the tests need members with and without kept weights
    assert len(ranking) >= 5 and [snapshot.has_weights(r.key) for r in ranking[:4]] == [True, True, True, False]
    assert all(r.status == "ok" for r in ranking[:5])
    return run_dir


@pytest.fixture
def run_copy(finished_run, tmp_path):
    """A private copy of the finished run, to damage or cut back."""
    target = tmp_path / "run"
    shutil.copytree(finished_run, target)
    return target
