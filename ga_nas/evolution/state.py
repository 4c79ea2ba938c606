"""The GA's saved state: its schema, what may change on resume, and reading it back checked.

:meth:`GeneticAlgorithm.state_dict <ga_nas.evolution.algorithm.GeneticAlgorithm.state_dict>`
writes the state; :meth:`~ga_nas.evolution.algorithm.GeneticAlgorithm.from_state` checks it
with :func:`check_compatible` and reads it with :func:`read_saved`. Every fault is a
:class:`~ga_nas.errors.CheckpointError`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ga_nas.config.ga import GaConfig
from ga_nas.encoding import Genome, GenomeLayout
from ga_nas.errors import CheckpointError
from ga_nas.evolution.history import GenerationRecord, HallOfFame, HallOfFameEntry
from ga_nas.evolution.members import Member

STATE_SCHEMA = "ga_nas.evolution.state/1"

#: ``ga`` settings that may differ from the saved ones when a GA state is resumed without
#: ``allow_config_change``: they end the run later or sooner, or keep more, and leave the
#: continuation otherwise identical to the uninterrupted run. (Not the keys ``ga-nas resume``
#: may change: those are :data:`ga_nas.config.run.RESUMABLE_CHANGES`.)
CONTINUATION_SAFE_KEYS = frozenset({"generations", "stop", "hall_of_fame"})


def member_entries(members: Sequence[Member]) -> list[dict[str, Any]]:
    """``members`` as JSON-ready entries (genome, key, origin, fitness)."""
    return [{"genome": m.genome.to_str(), "key": m.key, "origin": m.origin, "fitness": m.fitness} for m in members]


def check_compatible(
    layout: GenomeLayout, config: GaConfig, state: Mapping[str, Any], *, allow_config_change: bool
) -> None:
    """Refuse a state of another schema or layout, or (unless allowed) of another ``ga`` config."""
    if not isinstance(state, Mapping) or state.get("schema") != STATE_SCHEMA:
        found = state.get("schema") if isinstance(state, Mapping) else type(state).__name__
        raise CheckpointError(f"GA state: schema {found!r}, expected {STATE_SCHEMA!r}")
    if state.get("layout") != layout.to_dict():
        raise CheckpointError(
            "GA state: written for another genome layout "
            f"(saved {_layout_summary(state.get('layout'))}, given {_layout_summary(layout.to_dict())})"
        )
    saved_config = state.get("config")
    if not allow_config_change:
        current = config.model_dump(mode="json")
        changed = sorted(
            k
            for k in set(current) | set(saved_config or {})
            if k not in CONTINUATION_SAFE_KEYS and (saved_config or {}).get(k) != current.get(k)
        )
        if changed:
            raise CheckpointError(
                "GA state: the ga config differs from the saved one in "
                f"{', '.join('ga.' + k for k in changed)}; only "
                f"{', '.join('ga.' + k for k in sorted(CONTINUATION_SAFE_KEYS))} may change on resume"
            )


@dataclass(frozen=True)
class SavedRun:
    """The parts of a state, parsed (not yet checked against each other: :meth:`check`)."""

    population: tuple[Member, ...]
    parents: tuple[Member, ...]
    accuracy: dict[str, float]
    history: list[GenerationRecord]
    evaluated: dict[str, float]
    hall_of_fame: HallOfFame
    next_generation: int

    def check(self, *, needs_pool: bool) -> None:
        """Refuse parts that disagree: the generation count, uncached members, and for a survival
        that keeps a pool by objectives (NSGA-II), a missing pool or accuracies."""
        population, history, evaluated = self.population, self.history, self.evaluated
        if self.next_generation != len(history) or (self.next_generation > 0) != bool(population):
            raise CheckpointError(
                f"GA state: next_generation {self.next_generation} disagrees with {len(history)} history "
                f"records and {len(population)} members"
            )
        unknown = [m.key for m in population if m.key not in evaluated]
        if unknown or not all(math.isfinite(f) for f in evaluated.values()):
            raise CheckpointError(f"GA state: population keys without a finite cached fitness: {unknown[:3]}")
        if needs_pool and history and (
            not self.parents or any(m.key not in self.accuracy for m in (*population, *self.parents))
        ):
            raise CheckpointError("GA state: an NSGA-II run needs its parents and their accuracies")


def read_saved(layout: GenomeLayout, config: GaConfig, state: Mapping[str, Any]) -> SavedRun:
    """Parse ``state``'s parts; a missing or malformed entry raises ``KeyError``/``TypeError``/``ValueError``."""
    population = _members(layout, state["population"], "population")
    parents = _members(layout, state.get("parents", []), "parents")
    accuracy = {str(k): float(v) for k, v in state.get("accuracy", {}).items()}
    history = [GenerationRecord.from_dict(r) for r in state["history"]]
    evaluated = {str(k): float(v) for k, v in state["evaluated"].items()}
    hall_entries = [HallOfFameEntry.from_dict(e) for e in state["hall_of_fame"]]
    for i, entry in enumerate(hall_entries):
        if layout.key(entry.genome) != entry.key:
            raise ValueError(f"hall_of_fame[{i}] decodes to another network than {entry.key!r}")
    hall = HallOfFame(config.hall_of_fame, hall_entries)
    next_generation = int(state["next_generation"])
    return SavedRun(tuple(population), tuple(parents), accuracy, history, evaluated, hall, next_generation)


def _members(layout: GenomeLayout, entries: Any, name: str) -> list[Member]:
    out = []
    for i, entry in enumerate(entries):
        genome = Genome(entry["genome"])
        member = Member(genome, layout.decode(genome), entry["origin"], float(entry["fitness"]))
        if member.key != entry["key"]:
            raise ValueError(f"{name}[{i}] decodes to {member.key!r}, saved as {entry['key']!r}")
        if member.origin not in ("initial", "elite", "offspring", "immigrant"):
            raise ValueError(f"{name}[{i}] has origin {member.origin!r}")
        out.append(member)
    return out


def _layout_summary(data: Any) -> str:
    if not isinstance(data, Mapping):
        return repr(data)
    return f"{data.get('length')} bits, inputs {data.get('inputs')}, outputs {data.get('outputs')}"
