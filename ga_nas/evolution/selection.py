"""Parent selection: ``select(fitnesses, k, rng) -> indices`` (with repetition), larger is better.

Tournament and roulette are DEAP's ``selTournament`` and ``selRoulette``, run on small local
individuals (no ``deap.creator``: it is a process-wide registry of generated classes).
DEAP has no rank-based selection (its selectors are tournament variants, roulette, stochastic
universal sampling, lexicase and the multi-objective NSGA/SPEA family), while the thesis names
"a simple ranking of the members" beside the roulette wheel; :class:`LinearRanking` implements
Baker's linear ranking here in a few lines.

Contract: ``fitnesses`` are finite floats, one per member; the result has exactly ``k`` indices
into it; the draws come from ``rng`` only.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
from deap import base, tools

from ga_nas.config.ga import RankSelection, RouletteSelection, TournamentSelection
from ga_nas.config.ga import Selection as SelectionConfig
from ga_nas.evolution.seeding import deap_random


class _Fitness(base.Fitness):
    weights = (1.0,)  # one objective, maximised


class _Candidate:
    """What DEAP's selectors need of an individual: a ``fitness``. ``index`` maps it back."""

    __slots__ = ("fitness", "index")

    def __init__(self, index: int, fitness: float) -> None:
        self.index = index
        self.fitness = _Fitness((fitness,))


class Selection(ABC):
    """Chooses ``k`` parents from a population's fitnesses."""

    #: Whether only the order of the fitnesses matters (tournament, ranking), not their values.
    by_order: bool = True

    def __call__(self, fitnesses: Sequence[float], k: int, rng: np.random.Generator) -> list[int]:
        values = [float(f) for f in fitnesses]
        if not values:
            raise ValueError("cannot select from an empty population")
        if not all(math.isfinite(f) for f in values):
            raise ValueError(f"fitnesses must be finite, got {values}")
        if k < 0:
            raise ValueError(f"k must be >= 0, got {k}")
        if k == 0:
            return []
        chosen = self._select(values, k, rng)
        if len(chosen) != k:  # a broken operator must not shrink the population silently
            raise RuntimeError(f"{self!r} selected {len(chosen)} members instead of {k}")
        return chosen

    @abstractmethod
    def _select(self, fitnesses: list[float], k: int, rng: np.random.Generator) -> list[int]: ...


class Tournament(Selection):
    """``k`` tournaments, each the best of ``size`` members drawn with replacement (ties: first drawn)."""

    def __init__(self, size: int = 3) -> None:
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            raise ValueError(f"tournament size must be an integer >= 1, got {size!r}")
        self.size = size

    def _select(self, fitnesses: list[float], k: int, rng: np.random.Generator) -> list[int]:
        candidates = [_Candidate(i, f) for i, f in enumerate(fitnesses)]
        with deap_random(rng):
            chosen = tools.selTournament(candidates, k, tournsize=self.size)
        return [c.index for c in chosen]

    def __repr__(self) -> str:
        return f"Tournament(size={self.size})"


class Roulette(Selection):
    """Fitness-proportionate selection; needs fitness >= 0. All zero: every member equally likely."""

    by_order = False

    def _select(self, fitnesses: list[float], k: int, rng: np.random.Generator) -> list[int]:
        if min(fitnesses) < 0:
            raise ValueError(f"roulette selection needs fitness >= 0, got a minimum of {min(fitnesses)}")
        if sum(fitnesses) <= 0:
            # selRoulette would return nothing at all (its wheel has no slots).
            return [int(i) for i in rng.integers(0, len(fitnesses), size=k)]
        if sum(fitnesses) < 1e-300:
            # Subnormal totals: selRoulette's ``random() * total`` rounds to the total itself and
            # its wheel never closes (no member chosen). The same proportions, rescaled to a
            # maximum of 1; normal fitnesses are left as they are (bitwise the same selections).
            top = max(fitnesses)
            fitnesses = [f / top for f in fitnesses]
        # Sorted best first, as selRoulette sorts them: its wheel total and its running sum then
        # add the same numbers in the same order, so the last slot always closes the wheel.
        order = sorted(range(len(fitnesses)), key=lambda i: -fitnesses[i])
        candidates = [_Candidate(i, fitnesses[i]) for i in order]
        with deap_random(rng):
            chosen = tools.selRoulette(candidates, k)
        return [c.index for c in chosen]

    def __repr__(self) -> str:
        return "Roulette()"


def linear_ranking_probabilities(fitnesses: Sequence[float], pressure: float) -> np.ndarray:
    """Baker's linear ranking: ``p(rank r) = (2 - s + 2 (s - 1) (r - 1) / (N - 1)) / N``.

    ``r`` is 1 for the worst and ``N`` for the best member, ``s`` = ``pressure`` in ``[1, 2]``:
    the best is chosen ``s`` times, the worst ``2 - s`` times as often as the average member.
    Tied members share the mean of their ranks, so equal fitness means equal chance.
    """
    if not 1.0 <= pressure <= 2.0:
        raise ValueError(f"ranking pressure must be within [1, 2], got {pressure!r}")
    values = np.asarray(fitnesses, dtype=float)
    n = values.size
    if n == 1:
        return np.ones(1)
    order = np.argsort(values, kind="stable")
    ranks = np.empty(n)
    ranks[order] = np.arange(1, n + 1)
    for value in np.unique(values):  # average the ranks of ties
        tied = values == value
        ranks[tied] = ranks[tied].mean()
    probabilities = (2.0 - pressure + 2.0 * (pressure - 1.0) * (ranks - 1.0) / (n - 1)) / n
    return probabilities / probabilities.sum()  # exact to rounding already; keeps numpy's check happy


class LinearRanking(Selection):
    """Selection by rank rather than by fitness value: insensitive to the fitness scale."""

    def __init__(self, pressure: float = 1.5) -> None:
        if not 1.0 <= pressure <= 2.0:
            raise ValueError(f"ranking pressure must be within [1, 2], got {pressure!r}")
        self.pressure = float(pressure)

    def _select(self, fitnesses: list[float], k: int, rng: np.random.Generator) -> list[int]:
        probabilities = linear_ranking_probabilities(fitnesses, self.pressure)
        return [int(i) for i in rng.choice(len(fitnesses), size=k, p=probabilities)]

    def __repr__(self) -> str:
        return f"LinearRanking(pressure={self.pressure})"


#: Selection kind (``ga.selection.kind``) -> operator class.
SELECTIONS: dict[str, type[Selection]] = {
    "tournament": Tournament,
    "roulette": Roulette,
    "rank": LinearRanking,
}


def selection_from_config(config: SelectionConfig) -> Selection:
    if isinstance(config, TournamentSelection):
        return Tournament(config.size)
    if isinstance(config, RouletteSelection):
        return Roulette()
    if isinstance(config, RankSelection):
        return LinearRanking(config.pressure)
    raise TypeError(f"no selection operator for {config!r}")
