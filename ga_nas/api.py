"""The Python face of ga-nas: the handful of names a user needs, importable as ``ga_nas.<name>``.

``import ga_nas`` stays light (no torch, no pandas): each name below loads its module on first
use (``ga_nas.__getattr__``). The CLI's commands call the same functions::

    import ga_nas

    config = ga_nas.load_config("configs/quickstart.yaml", overrides={"ga.generations": 2})
    summary = ga_nas.run(config, "runs/example")          # ga-nas run
    run = ga_nas.open_run("runs/example")                 # the run directory, opened once
    best = run.snapshot.ranking()[0]                      # its best record (typed)

Each function raises :class:`ga_nas.errors.GaNasError` subclasses for bad input, with the same
one-line messages the CLI prints, and ``TypeError`` for an argument of the wrong kind.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ga_nas.config.loading import load_config as _load_config
from ga_nas.config.run import RunConfig
from ga_nas.storage.opened import OpenedRun, open_run

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ga_nas.datasets.sidecar import DatasetSidecar
    from ga_nas.estimator import FrictionEstimator
    from ga_nas.models.network import Network
    from ga_nas.runner.progress import Progress, RunSummary

PathLike = str | os.PathLike[str]


def _override_items(overrides: Mapping[str, Any] | Iterable[str]) -> list[str]:
    """``{"ga.generations": 2}`` or ``["ga.generations=2"]`` as the KEY=VALUE items of the command line."""
    if isinstance(overrides, Mapping):
        import json

        return [f"{key}={json.dumps(value) if not isinstance(value, str) else value}" for key, value in overrides.items()]
    if isinstance(overrides, str):
        raise TypeError(f"overrides: expected a mapping or a list of 'KEY=VALUE' strings, got the string {overrides!r}")
    return [str(item) for item in overrides]


def load_config(path: PathLike, overrides: Mapping[str, Any] | Iterable[str] = ()) -> RunConfig:
    """The validated run configuration of the YAML file ``path`` (as ``ga-nas run`` reads it),
    with ``overrides`` applied (dotted keys: ``{"ga.generations": 2}``, or KEY=VALUE strings)."""
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"load_config(path=...): expected a file path, got {type(path).__name__}")
    return _load_config(path, RunConfig, _override_items(overrides))


def run(
    config: RunConfig | PathLike, run_dir: PathLike | None = None, *,
    overrides: Mapping[str, Any] | Iterable[str] = (), progress: Progress | None = None,
) -> RunSummary:
    """Start the GA search of ``config`` (a :class:`RunConfig`, or a YAML file's path) in
    ``run_dir`` (default ``runs/<name>-<time>``), as ``ga-nas run``; returns its summary.
    ``overrides`` apply to a file's configuration only."""
    from ga_nas.runner.run import start_run

    config_path = None
    if isinstance(config, str | os.PathLike):
        config_path = Path(config)
        config = load_config(config_path, overrides)
    elif overrides:
        raise TypeError("run(overrides=...): overrides apply to a configuration file; "
                        "change a RunConfig with ga_nas.load_config(path, overrides) instead")
    return start_run(config, run_dir, config_path=config_path, progress=progress)


def resume(run_dir: PathLike, *, generations: int | None = None, workers: int | None = None,
           progress: Progress | None = None) -> RunSummary:
    """Continue the run in ``run_dir`` from its last checkpoint, as ``ga-nas resume``."""
    from ga_nas.runner.run import resume_run

    return resume_run(run_dir, generations=generations, workers=workers, progress=progress)


def make_dataset(spec: Any) -> tuple[pd.DataFrame, DatasetSidecar]:
    """The frame and sidecar of a dataset spec (a validated spec, or a YAML file's path), as
    ``ga-nas dataset`` makes them; nothing is written."""
    from ga_nas.datasets.make import load_dataset_spec
    from ga_nas.datasets.make import make_dataset as _make

    if isinstance(spec, str | os.PathLike):
        return _make(load_dataset_spec(spec), spec_path=spec)
    return _make(spec)


def load_model(folder: PathLike) -> Network:
    """The network of an exported model folder (``model.json`` + ``model.safetensors``),
    its SHA-256s checked (numpy only: no torch)."""
    from ga_nas.models.io import load_network

    return load_network(folder)


def load_estimator(folder: PathLike) -> FrictionEstimator:
    """The friction estimator of an exported model folder, as ``ga-nas estimate`` loads it."""
    from ga_nas.estimator import FrictionEstimator

    return FrictionEstimator.load(folder)


__all__ = ["OpenedRun", "RunConfig", "load_config", "load_estimator", "load_model", "make_dataset", "open_run",
           "resume", "run"]
#: The names ``import ga_nas`` offers (loaded on first use).
PUBLIC = tuple(__all__)
