"""The run directory: everything a GA run writes, in plain data formats.

::

    RUN_DIR/
      config.yaml          the resolved configuration (every default filled in)
      run.json             identity and state: versions, config hash, data fingerprint, status
      evaluations.jsonl    one line per finished evaluation (the journal)
      history.csv          one row per finished generation
      checkpoints/         gen-NNNNNN.json, the newest few
      weights/             the networks of the best members (model.json + model.safetensors each)
      run.lock             present while a process runs in this directory
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_json, atomic_write_text
from ga_nas.errors import CheckpointError
from ga_nas.storage.checkpoint import CheckpointStore
from ga_nas.storage.journal import Journal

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
        if self.path.exists() and any(self.path.iterdir()):
            raise CheckpointError(f"{self.path}: the folder is not empty; choose an empty or new --run-dir")
        self.path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.config_path, config_yaml)
        self.write_info({"schema_version": RUN_SCHEMA_VERSION, **info})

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


class RunLock:
    """An exclusive lock file holding ``{"pid": ..., "host": ...}``.

    A lock left behind by a process that no longer exists on this host (a crash, SIGKILL) is
    stale and is taken over; a live one refuses a second process in the same run directory.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._held = False

    def holder(self) -> dict[str, Any] | None:
        try:
            return json.loads(self.path.read_text(encoding="utf-8"))
        except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
            return None

    def is_stale(self) -> bool:
        info = self.holder()
        if info is None:
            return True
        if info.get("host") != socket.gethostname():
            return False  # cannot tell for another machine: assume it is alive
        return not _pid_alive(int(info.get("pid", -1)))

    def acquire(self) -> None:
        me = json.dumps({"pid": os.getpid(), "host": socket.gethostname()})
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                if self.is_stale():
                    with contextlib.suppress(FileNotFoundError):
                        self.path.unlink()
                    continue
                holder = self.holder() or {}
                raise CheckpointError(
                    f"{self.path.parent}: another ga-nas process (pid {holder.get('pid')} on "
                    f"{holder.get('host')}) is running in this run directory"
                ) from None
            with os.fdopen(fd, "w") as fh:
                fh.write(me)
            self._held = True
            return
        raise CheckpointError(f"{self.path}: cannot take the run lock")  # pragma: no cover

    def release(self) -> None:
        if self._held:
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()
            self._held = False

    def __enter__(self) -> RunLock:
        if not self._held:
            self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - exists, owned by someone else
        return True
    return True
