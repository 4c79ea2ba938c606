"""Budgets in compute (issue 22, point 1): every training records the epochs it ran (all its
restarts) and its CPU seconds; history.csv sums them per generation; a run stops at a total epoch
budget ``ga.stop.max_epochs``.

The stopping rule is exact: the run ends at the end of the first generation at which the epochs
trained so far reach the budget (``>=``), never before and never a generation later.
"""

from __future__ import annotations

import itertools

import pytest
from run_helpers import small_config

from ga_nas.errors import ConfigError
from ga_nas.runner import resume_run, run_status, start_run
from ga_nas.storage import TIMING_COLUMNS, RunStatus
from ga_nas.storage.history import read_history
from ga_nas.storage.journal import Journal
from ga_nas.storage.records import EvaluationRecord

INLINE = {"runner.backend": "inline", "runner.workers": 1}


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """Four generations without a budget: the epochs each generation trains."""
    run_dir = tmp_path_factory.mktemp("budget") / "straight"
    start_run(small_config(**INLINE), run_dir, handle_signals=False)
    return run_dir


def _rows(run_dir):
    return [{k: v for k, v in r.to_json().items() if k not in TIMING_COLUMNS} for r in read_history(run_dir / "history.csv")]


def _records(run_dir):
    return [EvaluationRecord.from_json(line) for line in Journal(run_dir / "evaluations.jsonl").records()]


def test_every_training_records_its_epochs_and_cpu_seconds_and_the_history_sums_them(straight):
    records = _records(straight)
    assert records
    for r in records:
        # two restarts of at most 8 epochs each; the winner's epochs are among them
        assert r.epochs <= r.epochs_spent <= 2 * 8 and r.epochs_spent >= 2
        assert r.cpu_time_s is not None and r.cpu_time_s > 0
    rows = read_history(straight / "history.csv")
    assert len(rows) == 4
    for row in rows:
        of_generation = [r for r in records if r.generation == row.generation]
        assert row.epochs == sum(r.epochs_spent for r in of_generation)
        assert row.cpu_time_s == pytest.approx(sum(r.cpu_time_s for r in of_generation), abs=1e-5)
        assert (row.epochs == 0) == (row.trainings == 0)  # a cache hit trains nothing


def test_status_shows_the_compute_spent(straight, cli):
    status = run_status(straight).to_json()
    assert status["epochs"] == sum(r.epochs for r in read_history(straight / "history.csv"))
    assert status["cpu_time_s"] > 0 and status["max_epochs"] is None
    code, out, _ = cli("status", straight)
    assert code == 0 and f"compute    {status['epochs']} epoch(s)," in out


@pytest.mark.parametrize("after", [1, 2])
@pytest.mark.parametrize("extra", [0, 1])
def test_the_epoch_budget_stops_the_run_at_the_first_generation_end_that_reaches_it(straight, tmp_path, after, extra):
    per_generation = [row.epochs for row in read_history(straight / "history.csv")]
    cumulative = list(itertools.accumulate(per_generation))
    budget = cumulative[after - 1] + extra  # reached exactly after `after` generations, or just missed
    expected = after if extra == 0 else next(i + 1 for i, c in enumerate(cumulative) if c >= budget)
    assert expected < len(per_generation)  # the budget, not the generation count, ends the run
    run_dir = tmp_path / "run"
    summary = start_run(small_config(**INLINE, **{"ga.stop.max_epochs": budget}), run_dir, handle_signals=False)
    assert summary.status is RunStatus.FINISHED and summary.stop_reason == "max_epochs"
    assert summary.generations == expected
    assert _rows(run_dir) == _rows(straight)[:expected]  # the same search, stopped
    assert sum(row.epochs for row in read_history(run_dir / "history.csv")) >= budget
    assert sum(per_generation[: expected - 1]) < budget
    assert run_status(run_dir).to_json()["max_epochs"] == budget


def test_a_resumed_run_stops_at_its_budget_like_a_straight_one(straight, tmp_path):
    per_generation = [row.epochs for row in read_history(straight / "history.csv")]
    budget = sum(per_generation[:3])
    first = tmp_path / "first"
    summary = start_run(small_config(**INLINE, **{"ga.stop.max_epochs": budget, "ga.generations": 2}), first,
                        handle_signals=False)
    assert summary.stop_reason == "generations"
    resumed = resume_run(first, generations=4, handle_signals=False)
    assert resumed.stop_reason == "max_epochs" and resumed.generations == 3
    assert _rows(first) == _rows(straight)[:3]
    again = resume_run(first, generations=4, handle_signals=False)  # a run at its budget stays finished
    assert again.stop_reason == "max_epochs" and again.generations == 3 and _rows(first) == _rows(straight)[:3]


def test_a_budget_below_one_epoch_is_refused_with_its_key():
    with pytest.raises(ConfigError, match=r"ga\.stop\.max_epochs"):
        small_config(**{"ga.stop.max_epochs": 0})


def test_with_the_cache_off_every_training_counts_and_the_budget_stops_the_run(tmp_path):
    settings = {**INLINE, "fitness.cache": False, "ga.population": 4, "ga.generations": 3}
    straight = tmp_path / "straight"
    start_run(small_config(**settings), straight, handle_signals=False)
    records = _records(straight)
    rows = read_history(straight / "history.csv")
    for row in rows:  # every member trained anew: the generation's trainings, elites included
        trained = [r for r in records if r.generation == row.generation]
        assert len(trained) == row.trainings == 4 and row.epochs == sum(r.epochs_spent for r in trained)
    budget = rows[0].epochs + 1
    run_dir = tmp_path / "budget"
    summary = start_run(small_config(**settings, **{"ga.stop.max_epochs": budget}), run_dir, handle_signals=False)
    assert summary.stop_reason == "max_epochs" and summary.generations == 2
    assert _rows(run_dir) == _rows(straight)[:2]


def test_the_report_states_the_compute_of_the_run(straight):
    from ga_nas.report.html import render_page
    from ga_nas.storage.reader import read_run

    page = render_page(read_run(straight), notices=(), top=3, version="test")
    epochs = sum(row.epochs for row in read_history(straight / "history.csv"))
    assert f"{epochs} epochs, " in page and "<th>epochs</th>" in page and "<th>CPU [s]</th>" in page
