"""The evaluation journal: ``evaluations.jsonl``, one JSON object per finished evaluation.

Each record is appended, flushed and fsynced as soon as a member finishes, so a run killed at
any moment loses at most the evaluations that were still running. A line cut short by such a
kill (only ever the last line) is recognised and dropped on the next open.

Every record is validated when read: its schema (the fields a run relies on, with their types
and ranges) and its checksum, the SHA-256 of the record's canonical JSON without the ``sha256``
field, written with it. A line that fails is a :class:`JournalProblem` naming the file, the line
and what is wrong; readers skip it, and a resume moves it to ``evaluations.jsonl.damaged``
(:meth:`Journal.quarantine`), like a damaged checkpoint. The checksum finds damage and edits
made without ga-nas; it is not a signature (see docs/operations.md).

Journals written before checksums existed still load: lines without ``sha256`` are accepted
until the first line that has one; after it, a line without one is refused.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_bytes

CHECKSUM_FIELD = "sha256"
STATUSES = ("ok", "diverged", "failed")


@dataclass(frozen=True)
class JournalProblem:
    """A journal line that was not accepted (1-based ``line``), and why."""

    path: Path
    line: int
    reason: str

    def __str__(self) -> str:
        return f"{self.path}: line {self.line} {self.reason}"


def record_checksum(record: Mapping[str, Any]) -> str:
    body = {k: v for k, v in record.items() if k != CHECKSUM_FIELD}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _integer(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def schema_problem(record: Any) -> str | None:
    """What is wrong with an evaluation record (``None`` if nothing)."""
    if not isinstance(record, dict):
        return "is not a JSON object"
    checks = (
        ("key", lambda v: isinstance(v, str) and v != "", "a non-empty string"),
        ("genome", lambda v: isinstance(v, str) and set(v) <= {"0", "1"}, "a string of 0s and 1s"),
        ("generation", lambda v: _integer(v) and v >= 0, "an integer >= 0"),
        ("seed", _integer, "an integer"),
        ("status", lambda v: v in STATUSES, f"one of {', '.join(STATUSES)}"),
        ("fitness", lambda v: _number(v) and v >= 0, "a finite number >= 0"),
        ("accuracy", _number, "a finite number"),
        ("n_params", lambda v: _integer(v) and v >= 0, "an integer >= 0"),
        ("architecture", lambda v: isinstance(v, dict), "an object"),
        ("errors", lambda v: isinstance(v, dict), "an object"),
    )
    for name, ok, allowed in checks:
        if name not in record:
            return f"lacks the field {name!r}"
        if not ok(record[name]):
            return f"has {name} = {record[name]!r}; expected {allowed}"
    return None


class Journal:
    """Append-only JSON-lines file of evaluation records."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def append(self, record: Mapping[str, Any]) -> None:
        body = {k: v for k, v in record.items() if k != CHECKSUM_FIELD}
        body[CHECKSUM_FIELD] = record_checksum(body)
        line = json.dumps(body, allow_nan=False, separators=(",", ":")) + "\n"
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

    def read(self) -> tuple[list[dict[str, Any]], list[JournalProblem]]:
        """The valid records in the order written, and the lines that were refused."""
        records: list[dict[str, Any]] = []
        problems: list[JournalProblem] = []
        for number, _raw, record, problem in self._lines():
            if problem is not None:
                problems.append(JournalProblem(self.path, number, problem))
            elif record is not None:
                records.append(record)
        return records, problems

    def records(self) -> list[dict[str, Any]]:
        """The valid records, in the order they were written (refused lines left out)."""
        return self.read()[0]

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.records())

    def _lines(self) -> Iterator[tuple[int, bytes, dict[str, Any] | None, str | None]]:
        try:
            data = self.path.read_bytes()
        except FileNotFoundError:
            return
        lines = data.split(b"\n")
        torn_tail = not data.endswith(b"\n") and data != b""
        checksummed = False
        for number, raw in enumerate(lines, start=1):
            if not raw.strip():
                continue
            try:
                obj = json.loads(raw)
            except (json.JSONDecodeError, UnicodeDecodeError):
                if number == len(lines) and torn_tail:
                    return  # a record cut short by a kill (or being written); its member is evaluated again
                yield number, raw, None, "is not valid JSON"
                continue
            problem = schema_problem(obj)
            if problem is None:
                if CHECKSUM_FIELD in obj:
                    checksummed = True
                    if obj[CHECKSUM_FIELD] != record_checksum(obj):
                        problem = "was altered or damaged (its SHA-256 does not match)"
                elif checksummed:
                    problem = "has no SHA-256, unlike the records before it (added or edited by hand?)"
            yield number, raw, (obj if problem is None else None), problem

    def quarantine(self) -> list[JournalProblem]:
        """Move refused lines (not a torn last line) to ``<journal>.damaged``; returns them.

        The damaged lines are appended to the ``.damaged`` file first, then the journal is
        rewritten atomically without them, so no line is ever lost.
        """
        bad: dict[int, bytes] = {}
        problems: list[JournalProblem] = []
        for number, raw, _record, problem in self._lines():
            if problem is not None:
                bad[number] = raw
                problems.append(JournalProblem(self.path, number, problem))
        if not bad:
            return []
        damaged = self.path.with_name(self.path.name + ".damaged")
        with open(damaged, "ab") as fh:
            for raw in bad.values():
                fh.write(raw + b"\n")
            fh.flush()
            os.fsync(fh.fileno())
        data = self.path.read_bytes()
        kept = [raw for number, raw in enumerate(data.split(b"\n"), start=1) if number not in bad]
        atomic_write_bytes(self.path, b"\n".join(kept))
        return problems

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
