"""Survival: who breeds the next generation, who is copied into it unchanged, and by which
figure members are compared (pymoo's ``Survival``, plugged into the GA's loop).

The loop asks a survival three things (the loop itself never asks which survival it has):

1. after a generation is told: :meth:`Survival.pool`, the members the next generation is bred
   from (the generation itself; NSGA-II: the best distinct networks of the old pool and the
   generation, which therefore live across generations);
2. while breeding: :meth:`Survival.elites`, the ``k`` members copied unchanged, and
   :meth:`Survival.parents`, ``k`` parent indices into the pool drawn from the given stream.

:class:`FitnessSurvival` compares by the scalar fitness (Eq. 4.14) with a parent-selection
operator (tournament, roulette, linear ranking: :mod:`ga_nas.evolution.selection`);
:class:`Nsga2Survival` by objective vectors (:mod:`ga_nas.evolution.multiobjective`).
:func:`survival_from_config` builds the one ``ga.selection`` names.

Contract (``ga_nas.testing.operator_contract.SurvivalContract``): the pool holds members of the
old pool and the generation only; elites are members of the pool, at most ``k``, distinct
networks first; parents are ``k`` indices into the pool; nothing but the given stream is drawn
from; the same inputs give the same outputs.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import ClassVar

import numpy as np

from ga_nas.config.ga import GaConfig
from ga_nas.evolution.members import Member
from ga_nas.evolution.multiobjective import Nsga2
from ga_nas.evolution.selection import Selection, selection_from_config

#: A member's objective vector (in the order of ``ga.objectives``), given by the GA.
ObjectiveFn = Callable[[Member], tuple[float, ...]]


class Survival(ABC):
    """The strategy of survival and parent choice (see the module docstring)."""

    #: Whether :meth:`pool` and :meth:`parents` need each member's objective vector (its accuracy).
    needs_objectives: ClassVar[bool] = False
    #: The strategy's name in messages.
    label: ClassVar[str] = "the survival"

    @abstractmethod
    def pool(self, pool: Sequence[Member], generation: Sequence[Member], objectives: ObjectiveFn) -> tuple[Member, ...]:
        """The breeding pool after ``generation`` (told, with fitness), given the previous ``pool``."""

    @abstractmethod
    def elites(self, pool: Sequence[Member], k: int) -> list[Member]:
        """The ``k`` members (fewer if the pool is smaller) copied unchanged into the next generation."""

    @abstractmethod
    def parents(self, pool: Sequence[Member], k: int, rng: np.random.Generator,
                objectives: ObjectiveFn) -> list[int]:
        """``k`` indices into ``pool`` (with repetition), paired in draw order for crossover."""

    def saved_pool(self, pool: Sequence[Member]) -> tuple[Member, ...]:
        """What a checkpoint keeps of the pool (``parents`` in the GA state)."""
        return tuple(pool)

    def restored_pool(self, saved: Sequence[Member], population: Sequence[Member]) -> tuple[Member, ...]:
        """The pool from a checkpoint's ``parents`` and its last ``population``."""
        return tuple(saved)


class FitnessSurvival(Survival):
    """Breeds from the last generation with a parent-selection operator on the fitness; the
    elites are its fittest members, distinct networks first (ties: the earlier member).

    The pool is the last generation itself, so a checkpoint saves none (``parents: []``)."""

    def __init__(self, selection: Selection) -> None:
        self.selection = selection

    def pool(self, pool: Sequence[Member], generation: Sequence[Member], objectives: ObjectiveFn) -> tuple[Member, ...]:
        return tuple(generation)

    def elites(self, pool: Sequence[Member], k: int) -> list[Member]:
        ranked = sorted(range(len(pool)), key=lambda i: -pool[i].fitness)  # type: ignore[operator]
        seen: set[str] = set()
        distinct, repeats = [], []
        for i in ranked:
            member = pool[i]
            (repeats if member.key in seen else distinct).append(member)
            seen.add(member.key)
        return (distinct + repeats)[: max(k, 0)]

    def parents(self, pool: Sequence[Member], k: int, rng: np.random.Generator,
                objectives: ObjectiveFn) -> list[int]:
        return self.selection([m.fitness for m in pool], k, rng)

    def saved_pool(self, pool: Sequence[Member]) -> tuple[Member, ...]:
        return ()

    def restored_pool(self, saved: Sequence[Member], population: Sequence[Member]) -> tuple[Member, ...]:
        return tuple(population)

    def __repr__(self) -> str:
        return f"FitnessSurvival({self.selection!r})"


class Nsga2Survival(Survival):
    """NSGA-II: the pool is the ``size`` best distinct networks of the old pool and the new
    generation by non-domination rank, then crowding distance (best first); the elites are its
    first ``k``; parents are binary tournaments on the crowded-comparison order."""

    needs_objectives: ClassVar[bool] = True
    label: ClassVar[str] = "NSGA-II"

    def __init__(self, nsga2: Nsga2, size: int) -> None:
        self.nsga2 = nsga2
        self.size = size

    def pool(self, pool: Sequence[Member], generation: Sequence[Member], objectives: ObjectiveFn) -> tuple[Member, ...]:
        # one entry per network: the first copy (a parent before its elite copy), in the order of
        # each network's last appearance
        both = (*pool, *generation)
        distinct = list({m.key: m for m in reversed(both)}.values())[::-1]
        order = self.nsga2.survivors([objectives(m) for m in distinct], self.size)
        return tuple(distinct[i] for i in order)

    def elites(self, pool: Sequence[Member], k: int) -> list[Member]:
        return list(pool[: max(k, 0)])

    def parents(self, pool: Sequence[Member], k: int, rng: np.random.Generator,
                objectives: ObjectiveFn) -> list[int]:
        return self.nsga2.parents([objectives(m) for m in pool], k, rng)

    def __repr__(self) -> str:
        return f"Nsga2Survival({self.nsga2!r}, size={self.size})"


def survival_from_config(config: GaConfig) -> Survival:
    """The survival ``ga.selection`` names: NSGA-II over ``ga.objectives``, or a fitness operator."""
    if config.multiobjective:
        return Nsga2Survival(Nsga2(config.objectives), config.population)
    return FitnessSurvival(selection_from_config(config.selection))


__all__ = ["FitnessSurvival", "Nsga2Survival", "ObjectiveFn", "Survival", "survival_from_config"]
