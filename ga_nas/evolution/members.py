"""The members of a generation as the GA hands them out: :class:`Member` and :class:`Batch`."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

from ga_nas.encoding import Architecture, Genome

Origin = Literal["initial", "elite", "offspring", "immigrant"]


@dataclass(frozen=True)
class Member:
    """One member of a generation: its genome, the network it decodes to, and (once known) its fitness."""

    genome: Genome
    architecture: Architecture
    origin: Origin
    fitness: float | None = None

    @property
    def key(self) -> str:
        return self.architecture.key


@dataclass(frozen=True)
class Batch:
    """The members of one generation, as :meth:`GeneticAlgorithm.ask` hands them out."""

    generation: int
    members: tuple[Member, ...]

    def __iter__(self) -> Iterator[Member]:
        return iter(self.members)

    def __len__(self) -> int:
        return len(self.members)

    @property
    def keys(self) -> tuple[str, ...]:
        """The distinct canonical keys of the generation, in member order."""
        return tuple(dict.fromkeys(m.key for m in self.members))

    @property
    def pending_keys(self) -> tuple[str, ...]:
        """The distinct keys that still need a fitness, in member order."""
        return tuple(dict.fromkeys(m.key for m in self.members if m.fitness is None))

    def pending(self) -> dict[str, Architecture]:
        """Key -> architecture of every network to evaluate (each once)."""
        out: dict[str, Architecture] = {}
        for m in self.members:
            if m.fitness is None:
                out.setdefault(m.key, m.architecture)
        return out
