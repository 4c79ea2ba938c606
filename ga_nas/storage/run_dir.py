"""The run directory: everything a GA run writes, in plain data formats.

::

    RUN_DIR/
      config.yaml          the resolved configuration (every default filled in)
      run.json             identity and state: versions, config hash, data fingerprint, status
      evaluations.jsonl    one line per finished evaluation (the journal)
      evaluations.jsonl.damaged   journal lines a resume refused (moved aside, never lost)
      history.csv          one row per finished generation
      generations.json     the population of every finished generation
      pareto.csv           the accuracy-size front of every network evaluated so far
      split.csv            the split of every row of the data, where the run made it (a random or
                           by-value data.split; ``ga_nas.datasets.splits.RowSplit``)
      checkpoints/         gen-NNNNNN.json, the newest few
      weights/<slug>/      the networks of the best members (model.json + model.safetensors each;
                           ``<slug>``: :func:`weights_slug` of the member's key)
      report/              what ``ga-nas report`` draws (default folder)
      export/              the folder the hints of the report and of a run's end export into
      run.lock             flock-ed while a process runs in this directory (see ga_nas.storage.lock)

Every path is named here and nowhere else; the typed contents are in ``records``, ``history``
and ``run_info``, and :mod:`ga_nas.storage.reader` reads a whole directory.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_json, atomic_write_text
from ga_nas.errors import CheckpointError, option
from ga_nas.storage.checkpoint import CheckpointStore
from ga_nas.storage.journal import Journal
from ga_nas.storage.lock import RunLock
from ga_nas.storage.run_info import RUN_SCHEMA_VERSION, RunInfo

__all__ = ["RUN_SCHEMA_VERSION", "RunDirectory", "RunLock", "weights_slug"]


def weights_slug(key: str) -> str:
    """The folder name (under ``weights/``) of a member's network."""
    return hashlib.sha256(key.encode()).hexdigest()[:20]


class RunDirectory:
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    # -- paths ---------------------------------------------------------------------------
    @property
    def config_path(self) -> Path:
        return self.path / "config.yaml"

    @property
    def run_json(self) -> Path:
        return self.path / "run.json"

    @property
    def journal_path(self) -> Path:
        return self.path / "evaluations.jsonl"

    @property
    def journal_damaged_path(self) -> Path:
        return self.path / "evaluations.jsonl.damaged"

    @property
    def history_path(self) -> Path:
        return self.path / "history.csv"

    @property
    def generations_path(self) -> Path:
        return self.path / "generations.json"

    @property
    def pareto_path(self) -> Path:
        return self.path / "pareto.csv"

    @property
    def split_path(self) -> Path:
        return self.path / "split.csv"

    @property
    def report_dir(self) -> Path:
        return self.path / "report"

    @property
    def export_dir(self) -> Path:
        """Where the export command that the report and a run's last lines name writes (not the
        run's own files: ``ga-nas export`` writes only where it is told)."""
        return self.path / "export"

    @property
    def checkpoint_dir(self) -> Path:
        return self.path / "checkpoints"

    @property
    def weights_dir(self) -> Path:
        return self.path / "weights"

    @property
    def lock_path(self) -> Path:
        return self.path / "run.lock"

    def journal(self) -> Journal:
        return Journal(self.journal_path)

    def checkpoints(self, keep: int = 3) -> CheckpointStore:
        return CheckpointStore(self.checkpoint_dir, keep=keep)

    def weights_path(self, slug: str) -> Path:
        return self.weights_dir / slug

    def weights_of(self, key: str) -> Path:
        """The folder of the network of the member ``key`` (whether or not it exists)."""
        return self.weights_dir / weights_slug(key)

    # -- life cycle ----------------------------------------------------------------------
    def exists(self) -> bool:
        return self.run_json.is_file()

    def create(self, config_yaml: str, info: RunInfo | Mapping[str, Any]) -> None:
        """Start a new run here; refuses a folder that already holds a run or other files."""
        if self.exists():
            raise CheckpointError(
                f"{self.path}: already holds a run; continue it with `ga-nas resume {self.path}` "
                f"or choose another {option('run_dir')}"
            )
        if self.path.exists() and not self.path.is_dir():
            raise CheckpointError(f"{self.path}: is a file, not a folder; choose an empty or new {option('run_dir')}")
        if self.path.exists() and any(self.path.iterdir()):
            raise CheckpointError(f"{self.path}: the folder is not empty; choose an empty or new {option('run_dir')}")
        made = not self.path.exists()
        self.path.mkdir(parents=True, exist_ok=True)
        try:
            atomic_write_text(self.config_path, config_yaml)
            self.write_info(info)
        except BaseException:
            # nothing half-written: a folder with only config.yaml would be refused by run and resume
            for leftover in (self.run_json, self.config_path):
                with contextlib.suppress(OSError):
                    leftover.unlink(missing_ok=True)
            if made:
                with contextlib.suppress(OSError):
                    self.path.rmdir()
            raise

    def read_info(self) -> RunInfo:
        if not self.run_json.is_file():
            raise CheckpointError(f"{self.path}: not a ga-nas run directory (no run.json)")
        try:
            doc = json.loads(self.run_json.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise CheckpointError(f"{self.run_json}: damaged ({exc})") from None
        return RunInfo.from_json(doc, where=str(self.run_json))

    def write_info(self, info: RunInfo | Mapping[str, Any]) -> None:
        """Write ``run.json`` (a mapping is read as ``run.json``'s fields)."""
        if not isinstance(info, RunInfo):
            info = RunInfo.from_json({"schema_version": RUN_SCHEMA_VERSION, **info}, where=str(self.run_json))
        atomic_write_json(self.run_json, info.to_json())

    def update_info(self, **changes: Any) -> RunInfo:
        info = self.read_info().update(**changes)
        self.write_info(info)
        return info

    # -- the lock ------------------------------------------------------------------------
    def lock(self) -> RunLock:
        return RunLock(self.lock_path)
