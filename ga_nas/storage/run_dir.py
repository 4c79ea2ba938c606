"""The run directory: everything a GA run writes, in plain data formats.

::

    RUN_DIR/
      config.yaml          the resolved configuration (every default filled in)
      run.json             identity and state: versions, config hash, data fingerprint, status
      evaluations.jsonl    one line per finished evaluation (the journal)
      history.csv          one row per finished generation
      checkpoints/         gen-NNNNNN.json, the newest few
      weights/             the networks of the best members (model.json + model.safetensors each)
      run.lock             flock-ed while a process runs in this directory (see ga_nas.storage.lock)
"""

from __future__ import annotations

import contextlib
import json
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_json, atomic_write_text
from ga_nas.errors import CheckpointError
from ga_nas.storage.checkpoint import CheckpointStore
from ga_nas.storage.journal import Journal
from ga_nas.storage.lock import RunLock

RUN_SCHEMA_VERSION = 1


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
    def history_path(self) -> Path:
        return self.path / "history.csv"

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

    # -- life cycle ----------------------------------------------------------------------
    def exists(self) -> bool:
        return self.run_json.is_file()

    def create(self, config_yaml: str, info: dict[str, Any]) -> None:
        """Start a new run here; refuses a folder that already holds a run or other files."""
        if self.exists():
            raise CheckpointError(
                f"{self.path}: already holds a run; continue it with `ga-nas resume {self.path}` "
                "or choose another --run-dir"
            )
        if self.path.exists() and not self.path.is_dir():
            raise CheckpointError(f"{self.path}: is a file, not a folder; choose an empty or new --run-dir")
        if self.path.exists() and any(self.path.iterdir()):
            raise CheckpointError(f"{self.path}: the folder is not empty; choose an empty or new --run-dir")
        made = not self.path.exists()
        self.path.mkdir(parents=True, exist_ok=True)
        try:
            atomic_write_text(self.config_path, config_yaml)
            self.write_info({"schema_version": RUN_SCHEMA_VERSION, **info})
        except BaseException:
            # nothing half-written: a folder with only config.yaml would be refused by run and resume
            for leftover in (self.run_json, self.config_path):
                with contextlib.suppress(OSError):
                    leftover.unlink(missing_ok=True)
            if made:
                with contextlib.suppress(OSError):
                    self.path.rmdir()
            raise

    def read_info(self) -> dict[str, Any]:
        if not self.run_json.is_file():
            raise CheckpointError(f"{self.path}: not a ga-nas run directory (no run.json)")
        try:
            info = json.loads(self.run_json.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise CheckpointError(f"{self.run_json}: damaged ({exc})") from None
        if info.get("schema_version") != RUN_SCHEMA_VERSION:
            raise CheckpointError(
                f"{self.run_json}: schema version {info.get('schema_version')!r} is not supported"
            )
        return info

    def write_info(self, info: dict[str, Any]) -> None:
        atomic_write_json(self.run_json, info)

    def update_info(self, **changes: Any) -> dict[str, Any]:
        info = self.read_info()
        info.update(changes)
        self.write_info(info)
        return info

    # -- the lock ------------------------------------------------------------------------
    def lock(self) -> RunLock:
        return RunLock(self.lock_path)
