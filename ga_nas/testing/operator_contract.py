"""The contract every GA crossover and mutation operator keeps, as pytest suites a new operator
joins by a fixture (as Optuna's sampler tests)::

    from ga_nas.testing.operator_contract import CrossoverContract, MutationContract

    class TestMyCrossover(CrossoverContract):
        @pytest.fixture
        def crossover(self):
            return MyCrossover(1.0)

A crossover leaves the global random generator and its parents alone, returns two children of
the parents' length whose bits at each position are the parents' pair of bits, and is
deterministic given its stream. A mutation leaves the global generator and its genome alone,
keeps the length, is deterministic, and with ``bit_prob`` 0 or 1 changes no bit or every bit.
Properties are checked on random genomes with hypothesis (60 examples each).
"""

from __future__ import annotations

import random
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ga_nas.encoding import Genome

# The operator fixtures hand out stateless operators, so one instance per test is fine.
_SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def genomes(min_size: int = 0, max_size: int = 40) -> st.SearchStrategy[Genome]:
    return st.lists(st.integers(0, 1), min_size=min_size, max_size=max_size).map(Genome)


def pairs_of_genomes(min_size: int = 0, max_size: int = 40) -> st.SearchStrategy[tuple[Genome, Genome]]:
    """Two genomes of one (random) length."""
    return st.integers(min_size, max_size).flatmap(lambda n: st.tuples(genomes(n, n), genomes(n, n)))


class CrossoverContract:
    """Subclasses provide the ``crossover`` fixture."""

    @pytest.fixture
    def crossover(self) -> Any:  # pragma: no cover - a subclass provides it
        raise NotImplementedError("a CrossoverContract subclass must define the crossover fixture")

    @_SETTINGS
    @given(parents=pairs_of_genomes(), seed=st.integers(0, 2**32))
    def test_crossover_contract(self, crossover: Any, parents: tuple[Genome, Genome], seed: int) -> None:
        a, b = parents
        a_bits, b_bits = a.to_str(), b.to_str()
        random_state = random.getstate()
        child_a, child_b = crossover(a, b, np.random.default_rng(seed))
        assert random.getstate() == random_state  # the global generator is left alone
        assert (a.to_str(), b.to_str()) == (a_bits, b_bits)  # parents unchanged
        assert isinstance(child_a, Genome) and isinstance(child_b, Genome)
        assert len(child_a) == len(child_b) == len(a)
        # Bits are exchanged position by position: each position keeps its pair of values.
        for i in range(len(a)):
            assert sorted((child_a[i], child_b[i])) == sorted((a[i], b[i]))
        # Deterministic given the stream.
        assert crossover(a, b, np.random.default_rng(seed)) == (child_a, child_b)


class MutationContract:
    """Subclasses provide the ``mutation`` fixture."""

    @pytest.fixture
    def mutation(self) -> Any:  # pragma: no cover - a subclass provides it
        raise NotImplementedError("a MutationContract subclass must define the mutation fixture")

    @_SETTINGS
    @given(genome=genomes(), seed=st.integers(0, 2**32))
    def test_mutation_contract(self, mutation: Any, genome: Genome, seed: int) -> None:
        bits = genome.to_str()
        random_state = random.getstate()
        child = mutation(genome, np.random.default_rng(seed))
        assert random.getstate() == random_state
        assert genome.to_str() == bits
        assert isinstance(child, Genome) and len(child) == len(genome)
        assert mutation(genome, np.random.default_rng(seed)) == child
        if mutation.bit_prob == 0.0:
            assert child == genome
        if mutation.bit_prob == 1.0:
            assert child.hamming(genome) == len(genome)


__all__ = ["CrossoverContract", "MutationContract", "genomes", "pairs_of_genomes"]
