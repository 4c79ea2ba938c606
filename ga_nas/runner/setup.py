"""What a run is made of, built in one place: :class:`RunSetup`, by :func:`new_setup` and :func:`setup_of`.

A run's setup is its validated configuration, its data (read or generated, fingerprinted), the
genome layout, the fitness function and the evaluation context every worker shares. A new run
builds it from a configuration (:func:`new_setup`); a resume and the retraining of a member
for its export build it from an opened run (:func:`setup_of`, on
:func:`ga_nas.storage.opened.open_run`), which also checks that the data are still the run's: a
resume continues, and a retraining reproduces, only on the same configuration and the same data.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ga_nas.config.run import RunConfig
from ga_nas.encoding import GenomeLayout
from ga_nas.fitness.evaluate import EvaluationContext
from ga_nas.fitness.penalty import FitnessFunction
from ga_nas.runner.data import RunData, load_run_data
from ga_nas.runner.data_check import check_same_data
from ga_nas.runner.progress import Progress, Silent
from ga_nas.runner.reporting import load_data_reported
from ga_nas.storage.opened import OpenedRun


@dataclass(frozen=True)
class RunSetup:
    """A run's configuration, data, genome layout, fitness function and evaluation context."""

    config: RunConfig
    data: RunData
    layout: GenomeLayout
    fitness: FitnessFunction
    context: EvaluationContext


def new_setup(config: RunConfig, data: RunData, *, trainer: Any = None) -> RunSetup:
    """The setup of ``config`` on ``data``; ``trainer`` replaces the configured one (tests)."""
    layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
    fitness = FitnessFunction.from_config(config.fitness, layout)
    context = EvaluationContext(
        data=data.training, trainer_config=config.trainer_config(),
        fitness=fitness, trainer=trainer,
    )
    return RunSetup(config=config, data=data, layout=layout, fitness=fitness, context=context)


def setup_of(
    run: OpenedRun,
    *,
    progress: Progress | None = None,
    trainer: Any = None,
    purpose: str = "a run resumes only on the same data",
    data_cache: Path | None = None,
) -> RunSetup:
    """The setup of an opened run (:func:`ga_nas.storage.opened.open_run`: its configuration with
    a resume's changes, checked against the hash the run started with): its data, read or
    generated again and checked against the run's (:func:`~ga_nas.runner.data_check.check_same_data`).

    Raises:
        ConfigError: data that differ from the run's (``purpose`` ends the message), or a
            configuration that did not validate (a tolerant opening).

    ``data_cache``: generated data is read from (or kept in) this folder (:func:`ga_nas.runner.data.load_run_data`).
    """
    config = run.valid_config
    shown = progress or Silent()
    data = load_data_reported(shown, config.data, lambda: load_run_data(config.data, seed=config.seed,
                                                                         config_dir=run.path, data_cache=data_cache))
    data = check_same_data(data, run.info, run.directory, purpose=purpose, say=shown.message)
    return new_setup(config, data, trainer=trainer)
