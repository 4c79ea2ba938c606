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

With a multi-fidelity evaluation (``fitness.fidelity``) the GA also gives each member's
fidelity: every strategy then compares the higher fidelity first and the fitness (or the
objectives) only between members of equal fidelity; with one fidelity (the default) nothing
changes.

Contract (``ga_nas.testing.operator_contract.SurvivalContract``): the pool holds members of the
old pool and the generation only; elites are members of the pool, at most ``k``, distinct
networks first; parents are ``k`` indices into the pool; nothing but the given stream is drawn
from; the same inputs give the same outputs.
"""

from __future__ import annotations

import math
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
#: The fidelity a member's fitness was taken at (``math.inf``: fully trained), given by the GA.
FidelityFn = Callable[[Member], float]


def _full(member: Member) -> float:
    return math.inf


def _levels(members: Sequence[Member], fidelity: FidelityFn | None) -> list[float] | None:
    """Each member's fidelity, or ``None`` when they are all equal (the single-fidelity case,
    which keeps the comparisons exactly those of a run without fidelities)."""
    if fidelity is None:
        return None
    levels = [float(fidelity(m)) for m in members]
    return levels if len(set(levels)) > 1 else None


class Survival(ABC):
    """The strategy of survival and parent choice (see the module docstring)."""

    #: Whether :meth:`pool` and :meth:`parents` need each member's objective vector (its accuracy).
    needs_objectives: ClassVar[bool] = False
    #: The strategy's name in messages.
    label: ClassVar[str] = "the survival"

    @abstractmethod
    def pool(self, pool: Sequence[Member], generation: Sequence[Member], objectives: ObjectiveFn,
             fidelity: FidelityFn = _full) -> tuple[Member, ...]:
        """The breeding pool after ``generation`` (told, with fitness), given the previous ``pool``."""

    @abstractmethod
    def elites(self, pool: Sequence[Member], k: int, fidelity: FidelityFn = _full) -> list[Member]:
        """The ``k`` members (fewer if the pool is smaller) copied unchanged into the next generation."""

    @abstractmethod
    def parents(self, pool: Sequence[Member], k: int, rng: np.random.Generator,
                objectives: ObjectiveFn, fidelity: FidelityFn = _full) -> list[int]:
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

    def pool(self, pool: Sequence[Member], generation: Sequence[Member], objectives: ObjectiveFn,
             fidelity: FidelityFn = _full) -> tuple[Member, ...]:
        return tuple(generation)

    def elites(self, pool: Sequence[Member], k: int, fidelity: FidelityFn = _full) -> list[Member]:
        levels = _levels(pool, fidelity) or [0.0] * len(pool)
        ranked = sorted(range(len(pool)), key=lambda i: (-levels[i], -pool[i].fitness))  # type: ignore[operator]
        seen: set[str] = set()
        distinct, repeats = [], []
        for i in ranked:
            member = pool[i]
            (repeats if member.key in seen else distinct).append(member)
            seen.add(member.key)
        return (distinct + repeats)[: max(k, 0)]

    def parents(self, pool: Sequence[Member], k: int, rng: np.random.Generator,
                objectives: ObjectiveFn, fidelity: FidelityFn = _full) -> list[int]:
        levels = _levels(pool, fidelity)
        if levels is None:
            return self.selection([m.fitness for m in pool], k, rng)
        if not self.selection.by_order:
            raise ValueError(f"{self.selection!r} weighs the fitness values themselves and cannot compare members "
                             "of different fidelities; use a tournament or rank selection")
        # the operators that see only the order see the order (fidelity, fitness): each member's
        # place in it (equal pairs share a place, so ties stay ties)
        standing = sorted({(levels[i], float(m.fitness)) for i, m in enumerate(pool)})  # type: ignore[arg-type]
        place = {pair: float(n) for n, pair in enumerate(standing)}
        return self.selection([place[(levels[i], float(m.fitness))] for i, m in enumerate(pool)], k, rng)  # type: ignore[arg-type]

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

    def pool(self, pool: Sequence[Member], generation: Sequence[Member], objectives: ObjectiveFn,
             fidelity: FidelityFn = _full) -> tuple[Member, ...]:
        # one entry per network: the first copy (a parent before its elite copy), in the order of
        # each network's last appearance
        both = (*pool, *generation)
        distinct = list({m.key: m for m in reversed(both)}.values())[::-1]
        order = self.nsga2.survivors([objectives(m) for m in distinct], self.size, levels=_levels(distinct, fidelity))
        return tuple(distinct[i] for i in order)

    def elites(self, pool: Sequence[Member], k: int, fidelity: FidelityFn = _full) -> list[Member]:
        return list(pool[: max(k, 0)])  # the pool is best first, the higher fidelity first

    def parents(self, pool: Sequence[Member], k: int, rng: np.random.Generator,
                objectives: ObjectiveFn, fidelity: FidelityFn = _full) -> list[int]:
        return self.nsga2.parents([objectives(m) for m in pool], k, rng, levels=_levels(pool, fidelity))

    def __repr__(self) -> str:
        return f"Nsga2Survival({self.nsga2!r}, size={self.size})"


def survival_from_config(config: GaConfig) -> Survival:
    """The survival ``ga.selection`` names: NSGA-II over ``ga.objectives``, or a fitness operator."""
    if config.multiobjective:
        return Nsga2Survival(Nsga2(config.objectives), config.population)
    return FitnessSurvival(selection_from_config(config.selection))


__all__ = ["FidelityFn", "FitnessSurvival", "Nsga2Survival", "ObjectiveFn", "Survival", "survival_from_config"]
