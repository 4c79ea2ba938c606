"""The evaluation journal: ``evaluations.jsonl``, one JSON object per finished evaluation.

Each record is appended, flushed and fsynced as soon as a member finishes, so a run killed at
any moment loses at most the evaluations that were still running. A line cut short by such a
kill (only ever the last line) is recognised and dropped on the next open; a damaged line
anywhere else is a :class:`~ga_nas.errors.CheckpointError` naming the file and line.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from ga_nas.errors import CheckpointError


class Journal:
    """Append-only JSON-lines file."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def append(self, record: Mapping[str, Any]) -> None:
        line = json.dumps(record, allow_nan=False, separators=(",", ":")) + "\n"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            with open(self.path, "a", encoding="utf-8") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:  # no space: a part of the line may be written; resume cuts it off
            if exc.filename is None:
                raise OSError(exc.errno, exc.strerror, str(self.path)) from None
            raise

    def records(self) -> list[dict[str, Any]]:
        """All complete records, in the order they were written."""
        return list(self._iter())

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return self._iter()

    def _iter(self) -> Iterator[dict[str, Any]]:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        lines = data.split(b"\n")
        torn_tail = not data.endswith(b"\n") and data != b""
        for number, raw in enumerate(lines, start=1):
            if not raw.strip():
                continue
            is_last = number == len(lines)
            try:
                obj = json.loads(raw)
            except (json.JSONDecodeError, UnicodeDecodeError):
                if is_last and torn_tail:
                    return  # a record cut short by a kill; its member is evaluated again
                raise CheckpointError(
                    f"{self.path}: line {number} is not valid JSON; the journal is damaged "
                    "(restore it from a backup or remove the damaged line)"
                ) from None
            if not isinstance(obj, dict):
                raise CheckpointError(f"{self.path}: line {number} is not a JSON object")
            yield obj

    def repair_torn_tail(self) -> int:
        """Cut an incomplete last line (left by a kill) so that appends start on a fresh line.

        Returns the number of bytes removed. Complete records are never touched.
        """
        if not self.path.exists():
            return 0
        data = self.path.read_bytes()
        if not data or data.endswith(b"\n"):
            return 0
        keep = data.rfind(b"\n") + 1
        with open(self.path, "r+b") as fh:
            fh.truncate(keep)
            fh.flush()
            os.fsync(fh.fileno())
        return len(data) - keep
