"""Checkpoints: one schema-versioned JSON file per finished generation, written atomically.

A checkpoint file looks like::

    {"format": "ga-nas-checkpoint", "schema_version": 1, "generation": 5,
     "created": "2026-12-12T10:00:00+00:00", "sha256": "<digest of the payload>",
     "payload": {...}}

``generation`` is the number of the next generation to run. The SHA-256 is taken over the
canonical JSON of the whole document but the digest itself (header and payload; schema
version 2), so a file that was truncated (not JSON any more) or altered anywhere (the digest no
longer matches) is detected and named. Version-1 files (digest of the payload only) still load;
for them, and as a second check for all, ``generation`` must agree with the GA state in the
payload (``ga.next_generation``). Only the newest ``keep`` files are kept.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_text
from ga_nas.errors import CheckpointError

FORMAT = "ga-nas-checkpoint"
SCHEMA_VERSION = 2
#: Versions this module reads: 1 (digest of the payload only), 2 (digest of the whole document).
READABLE_VERSIONS = (1, 2)
_NAME = re.compile(r"^gen-(\d{6})\.json$")


def canonical_json(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def payload_digest(payload: Any) -> str:
    return hashlib.sha256(canonical_json(payload).encode("utf-8")).hexdigest()


def document_digest(doc: dict[str, Any]) -> str:
    """The digest of a version-2 checkpoint: everything but the ``sha256`` field."""
    return payload_digest({k: v for k, v in doc.items() if k != "sha256"})


@dataclass(frozen=True)
class Checkpoint:
    path: Path
    generation: int
    payload: dict[str, Any]


class CheckpointStore:
    """The ``checkpoints/`` folder of a run directory."""

    def __init__(self, folder: str | Path, *, keep: int = 3) -> None:
        if keep < 1:
            raise ValueError("keep must be >= 1")
        self.folder = Path(folder)
        self.keep = keep

    def path_for(self, generation: int) -> Path:
        return self.folder / f"gen-{generation:06d}.json"

    def save(self, generation: int, payload: dict[str, Any]) -> Path:
        doc = {
            "format": FORMAT,
            "schema_version": SCHEMA_VERSION,
            "generation": generation,
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "payload": payload,
        }
        doc["sha256"] = document_digest(doc)
        path = self.path_for(generation)
        atomic_write_text(path, json.dumps(doc, allow_nan=False) + "\n")
        self._prune()
        return path

    def paths(self) -> list[Path]:
        """Checkpoint files, oldest first."""
        if not self.folder.is_dir():
            return []
        found = [(int(m.group(1)), p) for p in self.folder.iterdir() if (m := _NAME.match(p.name))]
        return [p for _, p in sorted(found)]

    def _prune(self) -> None:
        for old in self.paths()[: -self.keep]:
            old.unlink(missing_ok=True)

    @staticmethod
    def read(path: str | Path) -> Checkpoint:
        """Read and verify one checkpoint file; raise :class:`CheckpointError` naming it if damaged
        (the error's ``path`` attribute is the file)."""
        path = Path(path)
        try:
            return CheckpointStore._read(path)
        except CheckpointError as exc:
            exc.path = path
            raise

    @staticmethod
    def _read(path: Path) -> Checkpoint:
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise CheckpointError(f"{path}: checkpoint not found") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise CheckpointError(f"{path}: checkpoint is truncated or not JSON ({exc})") from None
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise CheckpointError(f"{path}: not a ga-nas checkpoint")
        version = doc.get("schema_version")
        if version not in READABLE_VERSIONS:
            raise CheckpointError(
                f"{path}: checkpoint schema version {version!r} is not supported "
                f"(this ga-nas reads versions {', '.join(map(str, READABLE_VERSIONS))})"
            )
        payload = doc.get("payload")
        expected = payload_digest(payload) if version == 1 else document_digest(doc)
        if not isinstance(payload, dict) or doc.get("sha256") != expected:
            raise CheckpointError(f"{path}: checkpoint was altered or damaged (its SHA-256 does not match)")
        generation = doc.get("generation")
        if not isinstance(generation, int) or isinstance(generation, bool) or generation < 0:
            raise CheckpointError(f"{path}: checkpoint has an invalid generation number {generation!r}")
        ga = payload.get("ga")
        recorded = ga.get("next_generation") if isinstance(ga, dict) else None
        if recorded is not None and recorded != generation:
            raise CheckpointError(
                f"{path}: checkpoint header says generation {generation}, its GA state {recorded!r}; "
                "the file was altered"
            )
        return Checkpoint(path=path, generation=generation, payload=payload)

    def latest(self) -> tuple[Checkpoint | None, list[CheckpointError]]:
        """The newest checkpoint that verifies, and the errors of newer files that did not.

        Damaged files are left where they are (never overwritten or deleted here); the caller
        decides whether to fall back to an older checkpoint or to refuse.
        """
        problems: list[CheckpointError] = []
        for path in reversed(self.paths()):
            try:
                return self.read(path), problems
            except CheckpointError as exc:
                problems.append(exc)
        return None, problems

    @staticmethod
    def quarantine(path: str | Path) -> Path:
        """Move a damaged checkpoint aside (``<name>.damaged``) so that nothing overwrites it."""
        path = Path(path)
        target = path.with_name(path.name + ".damaged")
        n = 1
        while target.exists():
            n += 1
            target = path.with_name(f"{path.name}.damaged-{n}")
        path.rename(target)
        return target
