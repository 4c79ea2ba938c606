"""A run opened once (issue 23, point 2): the snapshot of an OpenedRun carries the validated
RunConfig; a configuration that does not validate leaves the tolerant mapping (issue 23, point 1)."""

from __future__ import annotations

import pytest

from ga_nas.config.run import RunConfig
from ga_nas.errors import ConfigError
from ga_nas.runner import start_run
from ga_nas.storage.opened import open_run
from ga_nas.storage.reader import RunReader


def _run(tmp_path, make_config):
    run_dir = tmp_path / "run"
    start_run(make_config(**{"runner.backend": "inline", "ga.generations": 2, "fitness.cache": False}), run_dir,
              handle_signals=False)
    return run_dir


def test_the_opened_run_s_snapshot_has_the_validated_config(tmp_path, make_config):
    run = open_run(_run(tmp_path, make_config))
    snap = run.snapshot
    assert isinstance(snap.run_config, RunConfig) and snap.run_config is run.config
    assert snap.n_generations == 2 and snap.fitness_cache is False
    assert snap.candidate_inputs == list(run.config.data.inputs) and snap.objectives == list(run.config.ga.objectives)
    alone = RunReader(run.path).snapshot()
    assert alone.run_config is None and alone.n_generations == 2 and alone.fitness_cache is False
    assert alone.candidate_inputs == snap.candidate_inputs and alone.objectives == snap.objectives


def test_a_config_that_does_not_validate_keeps_the_tolerant_reading(tmp_path, make_config):
    run_dir = _run(tmp_path, make_config)
    text = (run_dir / "config.yaml").read_text()
    (run_dir / "config.yaml").write_text(text.replace("generations: 2", "generations: -4"))
    with pytest.raises(ConfigError):
        open_run(run_dir)
    run = open_run(run_dir, strict=False)
    assert run.config is None and run.problem and run.snapshot.run_config is None
    assert run.snapshot.n_generations == 2  # run.json's copy
