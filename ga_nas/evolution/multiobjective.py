"""Multi-objective selection (NSGA-II, Deb et al. 2002) on DEAP's ``selNSGA2``.

Objectives (``ga.objectives``): ``accuracy`` (the validation accuracy that Eq. 4.14 multiplies,
maximised), ``n_params`` and ``n_inputs`` (the network's weights and biases, and its input
signals; both minimised). An objective vector is a tuple in the order of ``ga.objectives``.

:class:`Nsga2` has the two steps the generation loop needs:

- :meth:`Nsga2.survivors`: the ``k`` best of a pool by non-domination rank, then crowding
  distance (``selNSGA2``; no random draws, so it is a pure function of the pool and its order);
- :meth:`Nsga2.parents`: ``k`` binary tournaments on the crowded-comparison order (lower rank
  wins, then larger crowding distance, then the earlier member), drawn from the given stream.

DEAP's individuals are small local objects here, as in :mod:`ga_nas.evolution.selection`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from deap import base, tools

from ga_nas.encoding import Architecture
from ga_nas.storage.pareto import OBJECTIVE_SENSES, dominates, non_dominated

__all__ = ["OBJECTIVE_SENSES", "Nsga2", "dominates", "non_dominated", "objective_vector"]

def objective_vector(architecture: Architecture, accuracy: float, names: Sequence[str]) -> tuple[float, ...]:
    """The objectives ``names`` of a network whose validation accuracy is ``accuracy``."""
    values = {
        "accuracy": float(accuracy),
        "n_params": float(architecture.n_params),
        "n_inputs": float(len(architecture.inputs)),
    }
    try:
        return tuple(values[name] for name in names)
    except KeyError as exc:
        raise ValueError(f"unknown objective {exc.args[0]!r}; allowed: {', '.join(OBJECTIVE_SENSES)}") from None


def _by_level(levels: Sequence[float]) -> list[list[int]]:
    """The member indices grouped by level, the highest level first (each group in member order)."""
    return [[i for i, v in enumerate(levels) if v == level] for level in sorted(set(levels), reverse=True)]


class _Candidate:
    __slots__ = ("fitness", "index")

    def __init__(self, index: int, fitness: base.Fitness) -> None:
        self.index = index
        self.fitness = fitness


class Nsga2:
    """NSGA-II survivor and parent selection over the objectives ``names``."""

    def __init__(self, names: Sequence[str]) -> None:
        names = tuple(names)
        unknown = [n for n in names if n not in OBJECTIVE_SENSES]
        if unknown or len(names) < 2:
            raise ValueError(f"NSGA-II needs two or more of {', '.join(OBJECTIVE_SENSES)}; got {list(names)}")
        self.names = names
        self.senses = tuple(OBJECTIVE_SENSES[n] for n in names)
        self._fitness_class = type("_Objectives", (base.Fitness,), {"weights": self.senses})

    def _candidates(self, objectives: Sequence[Sequence[float]]) -> list[_Candidate]:
        out = []
        for i, values in enumerate(objectives):
            values = tuple(float(v) for v in values)
            if len(values) != len(self.names) or not all(math.isfinite(v) for v in values):
                raise ValueError(f"objective vector {i} must be {len(self.names)} finite numbers, got {values}")
            out.append(_Candidate(i, self._fitness_class(values)))
        return out

    def survivors(self, objectives: Sequence[Sequence[float]], k: int,
                  levels: Sequence[float] | None = None) -> list[int]:
        """Indices of the ``k`` best (all of them if ``k`` >= the pool), best first: rank, then crowding.

        ``levels`` (a fidelity per member, multi-fidelity evaluation): the members of the highest
        level first, by rank and crowding among themselves, then those of the next level, ..."""
        if levels is not None:
            out: list[int] = []
            for idx in _by_level(levels):
                if len(out) >= k:
                    break
                out += [idx[j] for j in self.survivors([objectives[i] for i in idx], k - len(out))]
            return out
        candidates = self._candidates(objectives)
        k = min(k, len(candidates))
        if k <= 0:
            return []
        chosen = tools.selNSGA2(candidates, k)
        ranks, crowding = self.rank_and_crowding(objectives)
        order = sorted((c.index for c in chosen), key=lambda i: (ranks[i], -crowding[i], i))
        return order

    def rank_and_crowding(self, objectives: Sequence[Sequence[float]],
                          levels: Sequence[float] | None = None) -> tuple[list[int], list[float]]:
        """Non-domination rank (0 = the front) and crowding distance within its front, per member.

        ``levels``: domination only within a level; every rank of a higher level comes first."""
        if levels is not None:
            ranks, crowding, offset = [0] * len(objectives), [0.0] * len(objectives), 0
            for idx in _by_level(levels):
                r, c = self.rank_and_crowding([objectives[i] for i in idx])
                for j, i in enumerate(idx):
                    ranks[i], crowding[i] = offset + r[j], c[j]
                offset += max(r) + 1
            return ranks, crowding
        candidates = self._candidates(objectives)
        ranks = [0] * len(candidates)
        crowding = [0.0] * len(candidates)
        if not candidates:
            return ranks, crowding
        fronts = tools.sortNondominated(candidates, len(candidates))
        for rank, front in enumerate(fronts):
            tools.emo.assignCrowdingDist(front)
            for c in front:
                ranks[c.index] = rank
                crowding[c.index] = float(c.fitness.crowding_dist)
        return ranks, crowding

    def parents(self, objectives: Sequence[Sequence[float]], k: int, rng: np.random.Generator,
                levels: Sequence[float] | None = None) -> list[int]:
        """``k`` binary tournaments (with replacement) on the crowded-comparison order (``levels``:
        the higher level first, as :meth:`rank_and_crowding`)."""
        if not objectives:
            raise ValueError("cannot select from an empty population")
        ranks, crowding = self.rank_and_crowding(objectives, levels)
        n = len(objectives)
        draws = rng.integers(0, n, size=(k, 2))
        chosen = []
        for a, b in draws:
            a, b = int(a), int(b)
            key_a, key_b = (ranks[a], -crowding[a], a), (ranks[b], -crowding[b], b)
            chosen.append(a if key_a <= key_b else b)
        return chosen

    def __repr__(self) -> str:
        return f"Nsga2(objectives={list(self.names)})"
