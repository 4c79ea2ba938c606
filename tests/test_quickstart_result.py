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
#: By the Gauss-Newton kernel (issue 22): torch's, as before issue 22 (and as the redesign of
#: issue 23 left it), and numpy's syrk, the default since; the two agree to 5e-14.
RESULTS = {
    "torch": (0.9420521104085462, {"alpha": 0.02497455240657987, "mu_u": 0.029474071273361425}),
    "syrk": (0.9420521104085039, {"alpha": 0.024974552406582633, "mu_u": 0.029474071273369717}),
}


@pytest.mark.slow
@pytest.mark.parametrize("kernel", sorted(RESULTS))
def test_the_quickstart_ends_with_the_recorded_winner_and_fitness(tmp_path, monkeypatch, kernel):
    from ga_nas.runner import start_run

    monkeypatch.setenv("GA_NAS_GRAM_KERNEL", kernel)
    FITNESS, TEST_ERRORS = RESULTS[kernel]  # noqa: N806
    summary = start_run(load_config(ROOT / "configs" / "quickstart.yaml", RunConfig), tmp_path / "run",
                        handle_signals=False)
    assert summary.best.key == WINNER and summary.generations == 10 and summary.evaluations == 105
    assert summary.best.fitness == FITNESS
    assert summary.best.errors["test"] == TEST_ERRORS
