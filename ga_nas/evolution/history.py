"""What a run remembers: one :class:`GenerationRecord` per generation, and the hall of fame.

Diversity is measured twice, because the genome is redundant (several bitstrings decode to one
network):

- ``unique_fraction``: distinct canonical keys / members; 1 when every member is a different
  network, ``1 / population`` when the population has collapsed onto one;
- ``mean_hamming``: the mean Hamming distance [bits] over all pairs of members' genomes
  (0 for identical genomes; about ``length / 2`` for random ones).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from ga_nas.encoding import Genome
from ga_nas.storage.history import GenerationFigures


def mean_pairwise_hamming(genomes: Sequence[Genome]) -> float:
    """Mean Hamming distance over all ``n (n - 1) / 2`` pairs [bits]; 0 for fewer than two genomes.

    Counted per bit position: with ``c`` ones among ``n`` genomes, ``c (n - c)`` pairs differ there.
    """
    n = len(genomes)
    if n < 2 or len(genomes[0]) == 0:
        return 0.0
    bits = np.array([g.bits for g in genomes], dtype=np.int64)
    ones = bits.sum(axis=0)
    return float((ones * (n - ones)).sum() / (n * (n - 1) / 2))


@dataclass(frozen=True)
class GenerationRecord(GenerationFigures):
    """Summary of one evaluated generation: the figures its ``history.csv`` row holds
    (:class:`~ga_nas.storage.history.GenerationFigures`) and the GA's own counts of distinct
    networks, elites and immigrants."""

    n_unique_keys: int
    n_elites: int
    n_immigrants: int

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> GenerationRecord:
        names = {f.name for f in fields(cls)}
        missing = names - set(data)
        if missing:
            raise KeyError(f"generation record lacks {sorted(missing)}")
        return cls(**{name: data[name] for name in names})


@dataclass(frozen=True)
class HallOfFameEntry:
    """A distinct network among the best of the run, with the genome and generation it was first
    seen in, and the fidelity its fitness was taken at (the epochs of a multi-fidelity rung;
    infinity: fully trained, the default evaluation)."""

    key: str
    genome: Genome
    fitness: float
    generation: int
    fidelity: float = math.inf

    def rank(self) -> tuple[float, float]:
        """What orders the hall: the higher fidelity first, then the higher fitness."""
        return (self.fidelity, self.fitness)

    def to_dict(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "key": self.key,
            "genome": self.genome.to_str(),
            "fitness": self.fitness,
            "generation": self.generation,
        }
        if math.isfinite(self.fidelity):
            doc["fidelity"] = self.fidelity
        return doc

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> HallOfFameEntry:
        fidelity = data.get("fidelity")
        return cls(str(data["key"]), Genome(data["genome"]), float(data["fitness"]), int(data["generation"]),
                   math.inf if fidelity is None else float(fidelity))


class HallOfFame:
    """The ``size`` best distinct networks (by canonical key) seen in a run, best first.

    Under a multi-fidelity evaluation a fitness is compared only with those of its fidelity: the
    higher fidelity ranks first (:meth:`HallOfFameEntry.rank`, as the run's own ranking does), so
    the best is a fully trained network once there is one; a network seen again at a higher
    fidelity takes that place. Ties keep the earlier-found network first. Unlike
    ``deap.tools.HallOfFame`` it compares networks, not bitstrings, and it is plain data (JSON via
    :meth:`to_list`).
    """

    def __init__(self, size: int, entries: Iterable[HallOfFameEntry] = ()) -> None:
        if size < 1:
            raise ValueError(f"hall of fame size must be >= 1, got {size}")
        self.size = size
        self._entries: list[HallOfFameEntry] = []
        for entry in entries:
            self._insert(entry)

    def update(self, candidates: Iterable[HallOfFameEntry]) -> None:
        for entry in candidates:
            self._insert(entry)

    def _insert(self, entry: HallOfFameEntry) -> None:
        if not math.isfinite(entry.fitness):
            raise ValueError(f"hall of fame: fitness of {entry.key} is not finite: {entry.fitness}")
        same = next((i for i, e in enumerate(self._entries) if e.key == entry.key), None)
        if same is not None:
            if entry.fidelity <= self._entries[same].fidelity:
                return
            del self._entries[same]  # seen again at a higher fidelity: that one counts
        position = next(
            (i for i, e in enumerate(self._entries) if entry.rank() > e.rank()), len(self._entries)
        )
        if position < self.size:
            self._entries.insert(position, entry)
            del self._entries[self.size :]

    @property
    def entries(self) -> tuple[HallOfFameEntry, ...]:
        return tuple(self._entries)

    @property
    def best(self) -> HallOfFameEntry | None:
        return self._entries[0] if self._entries else None

    def __len__(self) -> int:
        return len(self._entries)

    def __iter__(self):
        return iter(self._entries)

    def to_list(self) -> list[dict[str, Any]]:
        return [e.to_dict() for e in self._entries]
