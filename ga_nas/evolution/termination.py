"""When a run stops: small stateless criteria that read the history.

A :class:`Termination` answers ``reason(history) -> str | None`` after every generation; the
first criterion that answers ends the run and its answer becomes ``stop_reason``. Being
stateless, they work unchanged on a history restored from a checkpoint.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

from ga_nas.config.ga import GaConfig
from ga_nas.evolution.history import GenerationRecord
from ga_nas.storage.history import GenerationStats, epochs_spent


@runtime_checkable
class Termination(Protocol):
    def reason(self, history: Sequence[GenerationRecord]) -> str | None:
        """A short reason to stop after the last generation of ``history``, or ``None`` to go on."""
        ...


class MaxGenerations:
    """Stop once ``n`` generations (the initial population included) have been evaluated."""

    def __init__(self, n: int) -> None:
        if n < 1:
            raise ValueError(f"generations must be >= 1, got {n}")
        self.n = n

    def reason(self, history: Sequence[GenerationRecord]) -> str | None:
        return "generations" if len(history) >= self.n else None


class FitnessGoal:
    """Stop once a generation's best fitness reaches ``goal`` (thesis: "until the fitness goal has been reached")."""

    def __init__(self, goal: float) -> None:
        self.goal = float(goal)

    def reason(self, history: Sequence[GenerationRecord]) -> str | None:
        return "fitness_goal" if history and history[-1].max_fitness >= self.goal else None


class Stagnation:
    """Stop when the best fitness so far has not improved for ``n`` generations in a row."""

    def __init__(self, n: int) -> None:
        if n < 1:
            raise ValueError(f"stagnation must be >= 1 generations, got {n}")
        self.n = n

    def reason(self, history: Sequence[GenerationRecord]) -> str | None:
        if len(history) <= self.n:
            return None
        improved = history[-1].best_fitness_so_far > history[-1 - self.n].best_fitness_so_far
        return None if improved else "stagnation"


class EpochBudget:
    """Stop at a budget in compute (``ga.stop.max_epochs``): at the end of the first generation
    at which the epochs trained in the run so far (every training's restarts together, as
    history.csv's ``epochs`` counts them; a cache hit trains none) reach ``max_epochs``.

    The rule is exact and checked only at generation ends: a generation that starts below the
    budget is trained whole, so the run spends at least ``max_epochs`` and at most one generation
    more; it never stops below the budget. It reads the runner's counts (``GenerationStats``), not
    the GA's history, so the runner asks it (after each generation and after a resume) and tells
    the GA with :meth:`GeneticAlgorithm.stop`."""

    def __init__(self, max_epochs: int) -> None:
        if max_epochs < 1:
            raise ValueError(f"max_epochs must be >= 1, got {max_epochs}")
        self.max_epochs = int(max_epochs)

    def reason(self, stats: Sequence[GenerationStats]) -> str | None:
        return "max_epochs" if stats and epochs_spent(stats) >= self.max_epochs else None


def terminations_from_config(config: GaConfig) -> tuple[Termination, ...]:
    """The goal and stagnation criteria (when set), then the generation count."""
    criteria: list[Termination] = []
    if config.stop.fitness_goal is not None:
        criteria.append(FitnessGoal(config.stop.fitness_goal))
    if config.stop.stagnation is not None:
        criteria.append(Stagnation(config.stop.stagnation))
    criteria.append(MaxGenerations(config.generations))
    return tuple(criteria)
