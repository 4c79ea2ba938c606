"""A run directory opened once: :class:`OpenedRun` (its directory, ``run.json``, the validated
configuration and the reader), built by :func:`open_run` and handed to whatever works on the run:
a resume, an export and the retraining of a member, ``ga-nas status`` and the report. Nothing that
holds an :class:`OpenedRun` reads ``run.json`` or the configuration again.

The configuration is ``config.yaml`` validated, refused when it differs from ``run.json``'s copy in
anything a resume may not change, with the resume's ``changes`` applied, and checked against the
hash the run started with. A tolerant opening (``strict=False``: status, the report, the export of
a damaged run) keeps a configuration that does not validate as :attr:`OpenedRun.problem` instead.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from ga_nas.config.run import RunConfig
from ga_nas.errors import CheckpointError, ConfigError, GaNasError
from ga_nas.storage.identity import config_hash, load_run_config, with_changes
from ga_nas.storage.reader import RunReader, RunSnapshot
from ga_nas.storage.run_dir import RunDirectory
from ga_nas.storage.run_info import RunInfo


@dataclass(frozen=True, eq=False)
class OpenedRun:
    """See the module docstring.

    Attributes:
        directory: the run directory (names every file).
        info: ``run.json`` as it was read.
        config: the validated configuration with ``changes`` applied (``None`` only in a tolerant
            opening whose configuration does not validate: ``problem`` says why).
        reader: the run's one reader.
        changes: the dotted keys a resume changes (``ga.generations``, ``runner.workers`` ...).
        problem: why ``config`` is ``None``.
    """

    directory: RunDirectory
    info: RunInfo
    config: RunConfig | None
    reader: RunReader
    changes: Mapping[str, Any] = field(default_factory=dict)
    problem: str | None = None

    @property
    def path(self) -> Path:
        return self.directory.path

    @property
    def valid_config(self) -> RunConfig:
        """The configuration; :class:`ConfigError` (with the reason) where it did not validate."""
        if self.config is None:
            raise ConfigError(self.problem or f"{self.directory.config_path}: the configuration is unknown")
        return self.config

    @cached_property
    def snapshot(self) -> RunSnapshot:
        """The tolerant reading of the run's files, made once (the first time it is asked for)."""
        return self.reader.snapshot(run_config=self.config)


def open_run(run_dir: str | Path | RunDirectory, *, changes: Mapping[str, Any] | None = None,
             strict: bool = True) -> OpenedRun:
    """Open the run in ``run_dir`` (see the module docstring).

    Raises:
        TypeError: ``run_dir`` is not a path.
        CheckpointError: not a run directory (no readable ``run.json``), or (strict) a damaged
            configuration file.
        ConfigError: (strict) a configuration that differs from the run's, or a change a resume
            may not make.
    """
    if not isinstance(run_dir, str | Path | RunDirectory):
        raise TypeError(f"open_run: run_dir must be a path (str or pathlib.Path), got {type(run_dir).__name__}")
    rd = run_dir if isinstance(run_dir, RunDirectory) else RunDirectory(run_dir)
    if not rd.path.is_dir():
        raise CheckpointError(f"{rd.path}: no such run directory")
    reader = RunReader(rd.path)
    info = reader.info()
    changes = dict(changes or {})
    try:
        config = with_changes(load_run_config(reader, info), changes)
        if info.config_hash != config_hash(config):
            raise ConfigError(f"{rd.run_json}: the configuration differs from the one the run was started with")
    except GaNasError as exc:
        if strict:
            raise
        return OpenedRun(rd, info, None, reader, changes, problem=str(exc))
    return OpenedRun(rd, info, config, reader, changes)


__all__ = ["OpenedRun", "open_run"]
