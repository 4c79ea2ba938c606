"""``generations.json``: the members of every generation as the run saw them, typed.

One :class:`Population` per generation, each a list of :class:`PopulationMember` (the GA's
member with its network's record figures). Written by the runner after each generation, read
by :class:`~ga_nas.storage.reader.RunReader` (the report's population plots, ``ga-nas status``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ga_nas.encoding import Architecture
from ga_nas.errors import CheckpointError, GaNasError


@dataclass(frozen=True)
class PopulationMember:
    """One member of a generation: its key, genome, origin (initial, elite, offspring,
    immigrant), the fitness it was told, its architecture (the JSON form) and size, and its
    network's validation accuracy and status (``None`` where the network has no record)."""

    key: str
    genome: str
    origin: str
    fitness: float | None
    architecture: Architecture
    n_params: int
    accuracy: float | None = None
    status: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {"key": self.key, "genome": self.genome, "origin": self.origin, "fitness": self.fitness,
                "architecture": self.architecture.to_dict(), "n_params": self.n_params, "accuracy": self.accuracy,
                "status": self.status}

    @classmethod
    def from_json(cls, doc: Any, *, where: str = "generations.json") -> PopulationMember:
        if not isinstance(doc, Mapping):
            raise CheckpointError(f"{where}: a member is not a JSON object")
        try:
            return cls(key=str(doc["key"]), genome=str(doc["genome"]), origin=str(doc["origin"]),
                       fitness=None if doc.get("fitness") is None else float(doc["fitness"]),
                       architecture=Architecture.from_dict(dict(doc["architecture"])), n_params=int(doc["n_params"]),
                       accuracy=None if doc.get("accuracy") is None else float(doc["accuracy"]),
                       status=doc.get("status"))
        except (GaNasError, KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"{where}: a member lacks or mistypes {exc}") from None


@dataclass(frozen=True)
class Population:
    """The members of one generation."""

    generation: int
    members: tuple[PopulationMember, ...]

    def to_json(self) -> dict[str, Any]:
        return {"generation": self.generation, "members": [m.to_json() for m in self.members]}

    @classmethod
    def from_json(cls, doc: Any, *, where: str = "generations.json") -> Population:
        if not isinstance(doc, Mapping) or not isinstance(doc.get("members"), list):
            raise CheckpointError(f"{where}: a generation is not an object with a list of members")
        try:
            generation = int(doc["generation"])
        except (KeyError, TypeError, ValueError):
            raise CheckpointError(f"{where}: a generation has no generation number") from None
        where = f"{where}: generation {generation}"
        return cls(generation, tuple(PopulationMember.from_json(m, where=where) for m in doc["members"]))


__all__ = ["Population", "PopulationMember"]
