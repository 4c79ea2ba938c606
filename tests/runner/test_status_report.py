"""``run_status`` gives a typed report (issue 23, point 1): its attributes are the run's typed
documents, and ``to_json`` is what ``ga-nas status --json`` prints."""

from __future__ import annotations

import json

from ga_nas.runner import run_status, start_run
from ga_nas.runner.status import RunStatusReport
from ga_nas.storage.records import EvaluationRecord, RunStatus


def test_the_status_of_a_finished_run_is_typed_and_its_json_is_the_cli_s(tmp_path, make_config, cli):
    run_dir = tmp_path / "run"
    summary = start_run(make_config(**{"runner.backend": "inline", "ga.generations": 2}), run_dir, handle_signals=False)
    report = run_status(run_dir)
    assert isinstance(report, RunStatusReport) and report.status is RunStatus.FINISHED and report.state == "finished"
    assert isinstance(report.best, EvaluationRecord) and report.best.key == summary.best.key
    assert report.generations_done == 2 == report.generations and report.objectives == ("accuracy", "n_params")
    assert report.evaluations == summary.evaluations and report.failures == 0
    assert report.pareto and [m.rank for m in report.pareto] == list(range(1, len(report.pareto) + 1))
    code, out, _ = cli("status", run_dir, "--json")
    assert code == 0 and json.loads(out) == report.to_json()
    assert report.to_json()["best"]["fitness"] == summary.best.fitness


def test_a_damaged_config_still_gives_the_generations_run_json_states(tmp_path, make_config):
    run_dir = tmp_path / "run"
    start_run(make_config(**{"runner.backend": "inline", "ga.generations": 1}), run_dir, handle_signals=False)
    (run_dir / "config.yaml").write_text("ga: [not, a, mapping\n")
    report = run_status(run_dir)
    assert report.generations == 1 and report.state == "finished"
