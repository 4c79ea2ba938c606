"""``history.csv``: one typed row per finished generation (:class:`GenerationRow`).

A row joins what the GA says of its generation (the fitness figures, the best member, the
diversity, how many networks were new) with what the runner counted (:class:`GenerationStats`:
cache hits, failures, trainings, wall time). Every figure but ``time_s`` is a function of the
configuration and seed alone, so a resumed run's history equals an uninterrupted one's
(:data:`TIMING_COLUMNS` aside). Floats are written with ``repr`` (they read back bit for bit).

The file's layout is version :data:`HISTORY_VERSION` of the run directory (``run.json``'s
``schema_version``); a reader meets only the columns below, in this order. The compute columns
(issue 22: ``epochs``, the epochs the generation's trainings ran, all restarts, cache hits none;
``cpu_time_s``, their CPU seconds) came later: a file or checkpoint written before them reads
them as ``None`` (an empty cell).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_csv

HISTORY_VERSION = 1

HISTORY_COLUMNS = (
    "generation", "max_fitness", "mean_fitness", "min_fitness", "std_fitness", "best_key", "best_genome",
    "best_fitness_so_far", "unique_fraction", "mean_hamming", "n_members", "n_requested", "n_new_keys",
    "cache_hits", "failures", "trainings", "time_s", "epochs", "cpu_time_s",
)
#: History columns that measure the machine, not the search; left out of reproducibility checks.
TIMING_COLUMNS = ("time_s", "cpu_time_s")
#: Columns added after run directories had been written (``None`` where a file lacks them).
LATER_COLUMNS = ("epochs", "cpu_time_s")

_TEXT = frozenset({"best_key", "best_genome"})
_INT = frozenset({"generation", "n_members", "n_requested", "n_new_keys", "cache_hits", "failures", "trainings",
                  "epochs"})


@dataclass(frozen=True)
class GenerationStats:
    """What the runner counted in one generation (kept in the checkpoint); ``epochs`` and
    ``cpu_time_s``: the compute of its trainings (``None`` in checkpoints written before)."""

    generation: int
    cache_hits: int
    failures: int
    time_s: float
    trainings: int
    epochs: int | None = None
    cpu_time_s: float | None = None

    def to_json(self) -> dict[str, Any]:
        return {k: v for k, v in asdict(self).items() if v is not None or k not in LATER_COLUMNS}

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> GenerationStats:
        return cls(**{f.name: doc[f.name] for f in fields(cls) if f.name in doc or f.name not in LATER_COLUMNS})


def epochs_spent(stats: Iterable[GenerationStats]) -> int:
    """The epochs the generations ``stats`` trained, together (a generation that did not record
    them counts none)."""
    return sum(s.epochs or 0 for s in stats)


@dataclass(frozen=True)
class GenerationFigures:
    """The figures of one evaluated generation that both the GA's record of it
    (:class:`ga_nas.evolution.GenerationRecord`) and its ``history.csv`` row
    (:class:`GenerationRow`) hold, stated once (all fitness figures are validation-based).

    ``n_requested``: members that needed a fitness (all but the elites); ``n_new_keys``: distinct
    networks among them never evaluated before in this run, i.e. the trainings actually asked
    for (the rest came from the cache); ``unique_fraction``: distinct keys / members;
    ``mean_hamming``: the mean Hamming distance over all pairs of genomes [bits].
    """

    generation: int
    max_fitness: float
    mean_fitness: float
    min_fitness: float
    std_fitness: float
    best_key: str
    best_genome: str
    best_fitness_so_far: float
    unique_fraction: float
    mean_hamming: float
    n_members: int
    n_requested: int
    n_new_keys: int


@dataclass(frozen=True)
class GenerationRow(GenerationFigures, Mapping[str, Any]):
    """One row of ``history.csv`` (columns :data:`HISTORY_COLUMNS`): the GA's figures of the
    generation and what the runner counted (:class:`GenerationStats`); also, as a CSV row is, a
    read-only mapping of its columns (``row["cache_hits"]``)."""

    cache_hits: int
    failures: int
    trainings: int
    time_s: float
    epochs: int | None = None
    cpu_time_s: float | None = None

    @classmethod
    def join(cls, ga_record: Mapping[str, Any], stats: GenerationStats) -> GenerationRow:
        """The row of the GA's generation record (``GenerationRecord.to_dict()``) and the runner's stats."""
        doc = {**ga_record, **asdict(stats)}
        return cls(**{name: doc[name] for name in HISTORY_COLUMNS})

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> GenerationRow:
        missing = [c for c in HISTORY_COLUMNS if c not in doc and c not in LATER_COLUMNS]
        if missing:
            raise ValueError(f"lacks {', '.join(missing)}")
        return cls(**{c: doc[c] for c in HISTORY_COLUMNS if c in doc})

    def to_csv_row(self) -> dict[str, Any]:
        return {k: (repr(v) if isinstance(v, float) else "" if v is None else v) for k, v in self.to_json().items()}

    @classmethod
    def from_csv_row(cls, raw: Mapping[str, str | None]) -> GenerationRow:
        """A row as ``csv.DictReader`` gives it; ``ValueError`` naming what does not parse.

        ``trainings`` came with ``fitness.cache`` (a file without the column was written with the
        cache on, where the trainings are the new keys)."""
        doc = {c: _cell(c, raw.get(c)) for c in HISTORY_COLUMNS
               if c in raw or (c != "trainings" and c not in LATER_COLUMNS)}
        doc.setdefault("trainings", doc.get("n_new_keys"))
        return cls.from_json(doc)

    def without_timing(self) -> dict[str, Any]:
        return {k: v for k, v in self.to_json().items() if k not in TIMING_COLUMNS}

    def __getitem__(self, name: str) -> Any:
        if name not in HISTORY_COLUMNS:
            raise KeyError(name)
        return getattr(self, name)

    def __iter__(self) -> Iterator[str]:
        return iter(HISTORY_COLUMNS)

    def __len__(self) -> int:
        return len(HISTORY_COLUMNS)


def _cell(column: str, value: str | None) -> Any:
    if value is None or value == "":
        if column in _TEXT:
            return ""
        if column in LATER_COLUMNS:
            return None
        raise ValueError(f"{column} is empty")
    if column in _TEXT:
        return value
    try:
        return int(value) if column in _INT else float(value)
    except ValueError:
        raise ValueError(f"{column} = {value!r} is not a number") from None


def write_history(path: str | Path, rows: Iterable[GenerationRow]) -> None:
    """Write ``history.csv`` atomically."""
    atomic_write_csv(path, HISTORY_COLUMNS, (row.to_csv_row() for row in rows))


def read_history(path: str | Path, problems: list[str] | None = None) -> list[GenerationRow]:
    """The rows of ``history.csv`` (none if the file does not exist).

    Strict (``problems`` is ``None``): a row that does not parse raises ``ValueError`` naming the
    file and line. Tolerant: such rows are skipped and described in ``problems``.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return []
    except (OSError, UnicodeDecodeError) as exc:
        if problems is None:
            raise
        problems.append(f"{path}: cannot be read ({exc})")
        return []
    rows = []
    for number, raw in enumerate(csv.DictReader(io.StringIO(text)), start=2):
        try:
            rows.append(GenerationRow.from_csv_row(raw))
        except (TypeError, ValueError) as exc:
            if problems is None:
                raise ValueError(f"{path}: line {number}: {exc}") from None
            problems.append(f"{path}: line {number} skipped ({exc})")
    return rows
