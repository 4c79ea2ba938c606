"""Variation operators on genomes: crossover and mutation, backed by DEAP's.

The contract of every operator: it takes immutable :class:`~ga_nas.encoding.Genome`\\ s and a
``numpy.random.Generator``, returns new genomes of the same length, and never changes its
inputs. The base classes own the bookkeeping (the application probability, copying into the
mutable lists DEAP works on, the :func:`~ga_nas.evolution.seeding.deap_random` context); a new
operator overrides one small method. A new operator joins the contract tests through
``CROSSOVERS`` / ``MUTATIONS``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
from deap import tools

from ga_nas.config.ga import Crossover as CrossoverConfig
from ga_nas.config.ga import MutationConfig, OnePointCrossover, TwoPointCrossover, UniformCrossover
from ga_nas.encoding import Genome
from ga_nas.evolution.seeding import deap_random


def _check_probability(name: str, value: float) -> float:
    value = float(value)
    if not 0.0 <= value <= 1.0:  # also refuses NaN
        raise ValueError(f"{name} must be a probability within [0, 1], got {value!r}")
    return value


class Crossover(ABC):
    """Two parents -> two children (thesis Fig. 4.10), applied to a pair with probability ``prob``.

    A pair that is not crossed (or too short to cut: fewer than ``min_length`` bits) is returned
    unchanged. The draw that decides is always made, so the stream's consumption does not depend
    on the outcome.
    """

    min_length: int = 2

    def __init__(self, prob: float) -> None:
        self.prob = _check_probability("crossover prob", prob)

    def __call__(self, parent_a: Genome, parent_b: Genome, rng: np.random.Generator) -> tuple[Genome, Genome]:
        if len(parent_a) != len(parent_b):
            raise ValueError(f"parents of different lengths: {len(parent_a)} and {len(parent_b)}")
        crossed = rng.random() < self.prob
        if not crossed or len(parent_a) < self.min_length:
            return parent_a, parent_b
        child_a, child_b = list(parent_a.bits), list(parent_b.bits)
        with deap_random(rng):
            self._mate(child_a, child_b)
        return Genome(child_a), Genome(child_b)

    @abstractmethod
    def _mate(self, a: list[int], b: list[int]) -> None:
        """Recombine two equal-length lists of bits in place (draws from the global ``random``)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(prob={self.prob})"


class OnePoint(Crossover):
    """Swap the tails after a cut point drawn uniformly from ``1 .. length - 1`` (``cxOnePoint``)."""

    def _mate(self, a: list[int], b: list[int]) -> None:
        tools.cxOnePoint(a, b)


class TwoPoint(Crossover):
    """Swap the segment between two distinct cut points (``cxTwoPoint``)."""

    def _mate(self, a: list[int], b: list[int]) -> None:
        tools.cxTwoPoint(a, b)


class Uniform(Crossover):
    """Swap each bit independently with probability ``swap_prob`` (``cxUniform``)."""

    min_length = 1

    def __init__(self, prob: float, swap_prob: float = 0.5) -> None:
        super().__init__(prob)
        self.swap_prob = _check_probability("crossover swap_prob", swap_prob)

    def _mate(self, a: list[int], b: list[int]) -> None:
        tools.cxUniform(a, b, self.swap_prob)

    def __repr__(self) -> str:
        return f"Uniform(prob={self.prob}, swap_prob={self.swap_prob})"


class Mutation(ABC):
    """One genome -> a mutated copy of the same length."""

    def __call__(self, genome: Genome, rng: np.random.Generator) -> Genome:
        bits = list(genome.bits)
        with deap_random(rng):
            self._mutate(bits)
        return Genome(bits)

    @abstractmethod
    def _mutate(self, bits: list[int]) -> None:
        """Change a list of bits in place (draws from the global ``random``)."""


class BitFlip(Mutation):
    """Flip every bit independently with probability ``bit_prob`` (``mutFlipBit``; thesis "fresh blood")."""

    def __init__(self, bit_prob: float) -> None:
        self.bit_prob = _check_probability("mutation bit_prob", bit_prob)

    def _mutate(self, bits: list[int]) -> None:
        tools.mutFlipBit(bits, self.bit_prob)

    def __repr__(self) -> str:
        return f"BitFlip(bit_prob={self.bit_prob})"


#: Crossover kind (``ga.crossover.kind``) -> operator class.
CROSSOVERS: dict[str, type[Crossover]] = {"one_point": OnePoint, "two_point": TwoPoint, "uniform": Uniform}
#: Mutation operators by name (the config has one kind: bit flip).
MUTATIONS: dict[str, type[Mutation]] = {"bit_flip": BitFlip}


def crossover_from_config(config: CrossoverConfig) -> Crossover:
    if isinstance(config, UniformCrossover):
        return Uniform(config.prob, config.swap_prob)
    if isinstance(config, OnePointCrossover | TwoPointCrossover):
        return CROSSOVERS[config.kind](config.prob)
    raise TypeError(f"no crossover operator for {config!r}")


def mutation_from_config(config: MutationConfig) -> Mutation:
    return BitFlip(config.bit_prob)
