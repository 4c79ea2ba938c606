"""The README's main job gives the result recorded here, to the last digit (issue 23: a redesign
changes no result). Slow (two CPU minutes): ``python -m pytest -m slow tests/test_quickstart_result.py``.

Recorded on 2026-12-24 on a 2-core AMD EPYC (pinned kernels, ``ga-nas machine``); with the kernel
pins the same bits come out on Intel CPUs (docs/operations.md, Machines)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ga_nas.config import load_config
from ga_nas.config.run import RunConfig

ROOT = Path(__file__).resolve().parents[1]
WINNER = "in=Fy+Mz+Fz|h=9:tanh,3:tanh|out=alpha+mu_u:linear"
FITNESS = 0.9420521104085462
TEST_ERRORS = {"alpha": 0.02497455240657987, "mu_u": 0.029474071273361425}


@pytest.mark.slow
def test_the_quickstart_ends_with_the_recorded_winner_and_fitness(tmp_path):
    from ga_nas.runner import start_run

    summary = start_run(load_config(ROOT / "configs" / "quickstart.yaml", RunConfig), tmp_path / "run",
                        handle_signals=False)
    assert summary.best.key == WINNER and summary.generations == 10 and summary.evaluations == 105
    assert summary.best.fitness == FITNESS
    assert summary.best.errors["test"] == TEST_ERRORS
