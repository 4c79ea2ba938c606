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
A survival (:mod:`ga_nas.evolution.survival`, ``SurvivalContract`` with a ``survival`` fixture)
keeps a pool of members of the old pool and the generation only, no larger than the generation
(or its ``size``), hands out at most ``k`` elites from its pool (distinct networks before
repeats), draws ``k`` parent indices into its pool from the given stream only, leaves the global
generator alone and is deterministic. Properties are checked on random genomes and populations
with hypothesis (60 examples each).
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
_SETTINGS = settings(max_examples=60, deadline=None,
                     suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.differing_executors])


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


def _architectures() -> list[Any]:
    from ga_nas.encoding import Architecture

    return [Architecture(("Fy", "Mz"), ("mu",), (h,), (act,)) for h in range(1, 9) for act in ("tanh", "logistic")]


def populations(max_size: int = 12) -> st.SearchStrategy[list[tuple[int, float, float]]]:
    """Members as ``(network index, fitness, accuracy)``; a network has one fitness and accuracy."""
    n_networks = len(_architectures())
    member = st.integers(0, n_networks - 1)
    return st.lists(member, min_size=1, max_size=max_size).flatmap(
        lambda idx: st.tuples(st.just(idx), st.lists(st.floats(0.0, 1.0), min_size=n_networks, max_size=n_networks))
    ).map(lambda t: [(i, t[1][i], t[1][(i + 1) % n_networks]) for i in t[0]])


class SurvivalContract:
    """Subclasses provide the ``survival`` fixture (a :class:`~ga_nas.evolution.survival.Survival`)."""

    @pytest.fixture
    def survival(self) -> Any:  # pragma: no cover - a subclass provides it
        raise NotImplementedError("a SurvivalContract subclass must define the survival fixture")

    @staticmethod
    def _members(entries: list[tuple[int, float, float]], origin: str) -> tuple[list[Any], dict[str, float]]:
        from ga_nas.encoding import Genome
        from ga_nas.evolution.members import Member

        archs = _architectures()
        members = [Member(Genome([i % 2]), archs[i], origin, fitness) for i, fitness, _ in entries]
        return members, {archs[i].key: accuracy for i, _, accuracy in entries}

    @_SETTINGS
    @given(old=populations(), new=populations(), k=st.integers(0, 5), seed=st.integers(0, 2**32))
    def test_survival_contract(self, survival: Any, old, new, k: int, seed: int) -> None:
        previous, acc_old = self._members(old, "offspring")
        generation, acc_new = self._members(new, "offspring")
        accuracy = {**acc_old, **acc_new}

        def objectives(member):
            return (accuracy[member.key], float(member.architecture.n_params))

        random_state = random.getstate()
        pool = survival.pool(tuple(previous), tuple(generation), objectives)
        assert pool == survival.pool(tuple(previous), tuple(generation), objectives)  # deterministic
        assert all(m in previous or m in generation for m in pool)
        assert 0 < len(pool) <= max(len(generation), getattr(survival, "size", 0))
        elites = survival.elites(pool, k)
        assert len(elites) == min(k, len(pool)) and all(m in pool for m in elites)
        keys = [m.key for m in elites]
        first_repeat = next((i for i, key in enumerate(keys) if key in keys[:i]), len(keys))
        assert len(set(keys[:first_repeat])) == first_repeat  # distinct networks ...
        assert first_repeat == len(keys) or first_repeat >= min(k, len({m.key for m in pool}))  # ... before repeats
        parents = survival.parents(pool, k, np.random.default_rng(seed), objectives)
        assert len(parents) == k and all(isinstance(i, int) and 0 <= i < len(pool) for i in parents)
        assert survival.parents(pool, k, np.random.default_rng(seed), objectives) == parents
        assert random.getstate() == random_state  # the global generator is left alone
        # what a checkpoint keeps of the pool gives the pool back
        assert survival.restored_pool(survival.saved_pool(pool), tuple(generation)) == pool


__all__ = ["CrossoverContract", "MutationContract", "SurvivalContract", "genomes", "pairs_of_genomes", "populations"]
