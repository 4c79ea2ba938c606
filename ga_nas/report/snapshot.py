"""What a run directory holds, read defensively: a :class:`RunSnapshot`.

The report and the export read a run that may still be running, or that stopped at any moment.
The runner writes ``run.json``, ``history.csv``, ``generations.json`` and the checkpoints
atomically (a reader sees the old file or the new one) and appends to ``evaluations.jsonl``
one line at a time, so the only partial thing a reader can meet is the journal's last line.
Each file is taken as it is:

- ``run.json`` is required (it says that the folder is a run); everything else may be missing;
- ``history.csv``: one row per finished generation; rows that do not parse are skipped;
- ``generations.json``: the population of each finished generation; without it, the newest
  checkpoint that verifies gives the populations;
- ``evaluations.jsonl``: one record per evaluated network, the first record of a key counts (as
  in the runner); a line cut short at the end is a record being written and is left out;
- ``checkpoints/``: the newest that verifies adds the records it holds and the best keys.

The files are written one after another at the end of a generation (history, then the
populations, then the checkpoint), so they may differ by one generation; each is used for what
it alone says. Whatever could not be read is listed in :attr:`RunSnapshot.problems` (shown on
the report page) instead of stopping the reader.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ga_nas.encoding import Architecture
from ga_nas.errors import CheckpointError, GaNasError
from ga_nas.storage import RunDirectory, RunLock

#: Columns of ``history.csv`` that hold text; the others are numbers.
_TEXT_COLUMNS = frozenset({"best_key", "best_genome"})
_INT_COLUMNS = frozenset({"generation", "n_members", "n_requested", "n_new_keys", "cache_hits", "failures", "trainings"})

#: Record statuses of a trained network (``failed``: the evaluation itself failed).
TRAINED_STATUSES = ("ok", "diverged")


@dataclass(frozen=True)
class RunSnapshot:
    """A run directory as read at one moment.

    Attributes:
        path: the run directory.
        info: ``run.json``.
        config: the resolved run configuration as a mapping (``run.json``'s copy, else ``config.yaml``).
        live: a process holds the run's lock right now (the run is being written).
        history: ``history.csv`` rows, numbers converted, one per finished generation.
        populations: ``[{"generation": g, "members": [...]}]``, one per finished generation.
        records: key -> journal record of every evaluated network, in the order they finished.
        best_keys: the keys whose networks the newest checkpoint says are kept, best first.
        weights: key -> folder under ``weights/`` of every kept network (as its ``model.json`` says).
        checkpoint_generation: the number of the next generation in the newest valid checkpoint.
        problems: what could not be read, one sentence each.
    """

    path: Path
    info: dict[str, Any]
    config: dict[str, Any]
    live: bool
    history: list[dict[str, Any]] = field(default_factory=list)
    populations: list[dict[str, Any]] = field(default_factory=list)
    records: dict[str, dict[str, Any]] = field(default_factory=dict)
    best_keys: list[str] = field(default_factory=list)
    weights: dict[str, Path] = field(default_factory=dict)
    checkpoint_generation: int | None = None
    problems: list[str] = field(default_factory=list)

    # -- the run ------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return str(self.info.get("name") or self.config.get("name") or self.path.name)

    @property
    def status(self) -> str:
        """``running`` (a live process), ``finished``, ``stopped``, or ``interrupted`` (a
        process that was writing the run is gone: killed, or crashed)."""
        if self.live:
            return "running"
        status = str(self.info.get("status") or "unknown")
        return "interrupted" if status == "running" else status

    @property
    def generations_done(self) -> int:
        return len(self.history)

    @property
    def n_generations(self) -> int | None:
        value = self.config.get("ga", {}).get("generations")
        return value if isinstance(value, int) else None

    @property
    def in_progress(self) -> bool:
        """The run has not finished (running now, stopped, or interrupted)."""
        return self.status != "finished"

    @property
    def candidate_inputs(self) -> list[str]:
        return list(self.config.get("data", {}).get("inputs", []))

    @property
    def outputs(self) -> list[str]:
        return list(self.config.get("data", {}).get("outputs", []))

    @property
    def final_population(self) -> list[dict[str, Any]] | None:
        """The members of the newest finished generation (``None`` before the first)."""
        return list(self.populations[-1].get("members", [])) if self.populations else None

    # -- members ------------------------------------------------------------------------
    def ranking(self) -> list[dict[str, Any]]:
        """The records of trained networks, best first: by fitness, ties by key (as the runner ranks)."""
        trained = [r for r in self.records.values() if r.get("status") in TRAINED_STATUSES]
        return sorted(trained, key=_rank_key)

    def has_weights(self, key: str) -> bool:
        return key in self.weights

    def count(self, status: str) -> int:
        return sum(1 for r in self.records.values() if r.get("status") == status)


def _rank_key(record: Mapping[str, Any]) -> tuple[float, str]:
    fitness = record.get("fitness")
    value = float(fitness) if isinstance(fitness, (int, float)) and math.isfinite(fitness) else 0.0
    return (-value, str(record.get("key")))


def read_run(run_dir: str | Path) -> RunSnapshot:
    """Read the run directory ``run_dir`` (see the module docstring); never writes.

    Raises:
        CheckpointError: the folder is not a run directory (no readable ``run.json``).
    """
    rd = RunDirectory(run_dir)
    if not rd.path.is_dir():
        raise CheckpointError(f"{rd.path}: no such run directory")
    info = rd.read_info()
    problems: list[str] = []
    config = _config(rd, info, problems)
    live = RunLock(rd.lock_path).is_locked()

    history = _history(rd.history_path, problems)
    checkpoint = None
    try:
        checkpoint, damaged = rd.checkpoints().latest()
    except OSError as exc:  # pragma: no cover - an unreadable folder
        damaged = [CheckpointError(f"{rd.checkpoint_dir}: cannot be read ({exc})")]
    problems += [str(p) for p in damaged]
    payload = checkpoint.payload if checkpoint is not None else {}

    populations = _populations(rd.path / "generations.json", problems)
    if populations is None:
        populations = _list_of_dicts(payload.get("populations"))
        if populations:
            problems.append(f"{rd.path / 'generations.json'}: unreadable; the populations come from {checkpoint.path.name}")

    records = _journal(rd.journal_path, problems)
    stored = payload.get("records")
    if isinstance(stored, dict):
        missing = {k: v for k, v in stored.items() if k not in records and isinstance(v, dict)}
        if missing:
            problems.append(f"{rd.journal_path}: lacks {len(missing)} record(s) that {checkpoint.path.name} holds; using those")
            records.update(missing)
    best_keys = [k for k in payload.get("best_keys", []) if isinstance(k, str)]

    return RunSnapshot(
        path=rd.path,
        info=info,
        config=config,
        live=live,
        history=history,
        populations=populations,
        records=records,
        best_keys=best_keys,
        weights=_weights(rd.weights_dir, problems),
        checkpoint_generation=checkpoint.generation if checkpoint is not None else None,
        problems=problems,
    )


# ---------------------------------------------------------------------------------------------
# the files
# ---------------------------------------------------------------------------------------------
def _config(rd: RunDirectory, info: Mapping[str, Any], problems: list[str]) -> dict[str, Any]:
    saved = info.get("config")
    if isinstance(saved, dict):
        return saved
    try:
        doc = yaml.safe_load(rd.config_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        problems.append(f"{rd.config_path}: cannot be read ({exc}); the run's settings are unknown")
        return {}
    if not isinstance(doc, dict):
        problems.append(f"{rd.config_path}: not a mapping; the run's settings are unknown")
        return {}
    return doc


def _history(path: Path, problems: list[str]) -> list[dict[str, Any]]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return []
    except (OSError, UnicodeDecodeError) as exc:
        problems.append(f"{path}: cannot be read ({exc})")
        return []
    rows = []
    for number, raw in enumerate(csv.DictReader(io.StringIO(text)), start=2):
        try:
            row = {k: _cell(k, v) for k, v in raw.items() if k is not None}
            if not isinstance(row.get("generation"), int):
                raise ValueError("no generation number")
        except (TypeError, ValueError) as exc:
            problems.append(f"{path}: line {number} skipped ({exc})")
            continue
        rows.append(row)
    return rows


def _cell(column: str, value: str | None) -> Any:
    if value is None or value == "":
        return None
    if column in _TEXT_COLUMNS:
        return value
    if column in _INT_COLUMNS:
        return int(value)
    return float(value)


def _populations(path: Path, problems: list[str]) -> list[dict[str, Any]] | None:
    """The populations, or ``None`` when the file exists but cannot be used."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return []
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        problems.append(f"{path}: cannot be read ({exc})")
        return None
    pops = _list_of_dicts(doc)
    if not isinstance(doc, list) or len(pops) != len(doc):
        problems.append(f"{path}: not a list of generations")
        return None
    return pops


def _list_of_dicts(value: Any) -> list[dict[str, Any]]:
    if not isinstance(value, list):
        return []
    return [v for v in value if isinstance(v, dict) and isinstance(v.get("members", []), list)]


def _journal(path: Path, problems: list[str]) -> dict[str, dict[str, Any]]:
    from ga_nas.storage import Journal

    try:
        found, refused = Journal(path).read()
    except OSError as exc:
        problems.append(f"{path}: cannot be read ({exc})")
        return {}
    problems += [f"{p}; skipped" for p in refused]
    records: dict[str, dict[str, Any]] = {}
    for record in found:
        key = record["key"]
        old = records.get(key)
        # fitness.cache: false journals every training of a key: the key's record is its best
        # (ties: the smaller training id), as the runner keeps it
        if old is None or ("training" in record and _training_order(record) < _training_order(old)):
            records[key] = record
    return records


def _training_order(record: Mapping[str, Any]) -> tuple[float, str]:
    fitness = record.get("fitness")
    value = float(fitness) if isinstance(fitness, (int, float)) and math.isfinite(fitness) else 0.0
    return (-value, str(record.get("training", "")))


def _weights(folder: Path, problems: list[str]) -> dict[str, Path]:
    """key -> model folder, from each ``weights/*/model.json`` (the key is an extra it carries).

    A folder without ``model.json`` is a network being written (the weights come first) or
    being removed, and is passed over.
    """
    found: dict[str, Path] = {}
    try:
        folders = sorted(p for p in folder.iterdir() if p.is_dir())
    except OSError:
        return found
    for model in folders:
        try:
            doc = json.loads((model / "model.json").read_text(encoding="utf-8"))
        except FileNotFoundError:
            continue
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            problems.append(f"{model / 'model.json'}: cannot be read ({exc})")
            continue
        key = doc.get("key") if isinstance(doc, dict) else None
        if isinstance(key, str):
            found[key] = model
        else:
            problems.append(f"{model / 'model.json'}: names no member key")
    return found


def architecture_of(record: Mapping[str, Any]) -> Architecture | None:
    """The record's architecture, or ``None`` when it is missing or invalid."""
    try:
        return Architecture.from_dict(record["architecture"])
    except (GaNasError, KeyError, TypeError, ValueError, AttributeError):
        return None
