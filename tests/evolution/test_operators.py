"""Contract tests that every crossover and mutation operator passes, plus their own semantics."""

from __future__ import annotations

import numpy as np
import pytest

from ga_nas.config.ga import GaConfig
from ga_nas.encoding import Genome
from ga_nas.evolution import (
    CROSSOVERS,
    MUTATIONS,
    BitFlip,
    OnePoint,
    TwoPoint,
    Uniform,
    crossover_from_config,
    mutation_from_config,
)
from ga_nas.testing.operator_contract import CrossoverContract, MutationContract

ALL_CROSSOVERS = [OnePoint(0.8), OnePoint(1.0), TwoPoint(1.0), Uniform(1.0), Uniform(0.5, swap_prob=0.2)]
ALL_MUTATIONS = [BitFlip(0.05), BitFlip(0.5), BitFlip(1.0), BitFlip(0.0)]


def test_every_registered_operator_is_in_the_contract_suite():
    assert {type(op) for op in ALL_CROSSOVERS} == set(CROSSOVERS.values())
    assert {type(op) for op in ALL_MUTATIONS} == set(MUTATIONS.values())


class TestCrossovers(CrossoverContract):
    @pytest.fixture(params=ALL_CROSSOVERS, ids=repr)
    def crossover(self, request):
        return request.param


class TestMutations(MutationContract):
    @pytest.fixture(params=ALL_MUTATIONS, ids=repr)
    def mutation(self, request):
        return request.param


# Thesis Fig. 4.10: the last four bits of A and B are swapped.
A = Genome("101110100111001")
B = Genome("100101100010111")
A_STAR = Genome("101110100110111")
B_STAR = Genome("100101100011001")


def test_fig_4_10_crossover_after_bit_11():
    assert (Genome(A.bits[:11] + B.bits[11:]), Genome(B.bits[:11] + A.bits[11:])) == (A_STAR, B_STAR)
    # The DEAP-backed operator: every outcome is a one-point cut, all cuts occur, and the cut
    # after bit 11 gives exactly the figure's new members.
    seen_cuts = set()
    for seed in range(300):
        child_a, child_b = OnePoint(1.0)(A, B, np.random.default_rng(seed))
        cuts = [c for c in range(1, 15) if child_a.bits == A.bits[:c] + B.bits[c:]]
        assert cuts and all(child_b.bits == B.bits[:c] + A.bits[c:] for c in cuts)
        seen_cuts.update(cuts)
        if 11 in cuts:
            assert (child_a, child_b) == (A_STAR, B_STAR)
    assert seen_cuts == set(range(1, 15))


def test_two_point_swaps_one_inner_segment():
    a, b = Genome("0" * 12), Genome("1" * 12)
    for seed in range(50):
        child, _ = TwoPoint(1.0)(a, b, np.random.default_rng(seed))
        text = child.to_str()
        assert text.strip("0").count("0") == 0 and "1" in text  # one run of ones


def test_crossover_probability_is_honoured():
    a, b = Genome("0" * 20), Genome("1" * 20)
    rng = np.random.default_rng(0)
    crossed = sum(OnePoint(0.3)(a, b, rng)[0] != a for _ in range(4000))
    assert abs(crossed / 4000 - 0.3) < 0.03
    assert all(OnePoint(0.0)(a, b, rng) == (a, b) for _ in range(50))


def test_uniform_swap_probability_and_bit_flip_rate():
    rng = np.random.default_rng(1)
    a, b = Genome("0" * 1000), Genome("1" * 1000)
    child, _ = Uniform(1.0, swap_prob=0.2)(a, b, rng)
    assert abs(sum(child.bits) / 1000 - 0.2) < 0.04
    flipped = BitFlip(0.05)(a, rng)
    assert abs(sum(flipped.bits) / 1000 - 0.05) < 0.02


def test_too_short_genomes_pass_through_and_mismatched_parents_are_refused():
    rng = np.random.default_rng(0)
    assert OnePoint(1.0)(Genome("1"), Genome("0"), rng) == (Genome("1"), Genome("0"))
    assert Uniform(1.0, 1.0)(Genome("1"), Genome("0"), rng) == (Genome("0"), Genome("1"))
    with pytest.raises(ValueError, match="different lengths"):
        OnePoint(1.0)(Genome("10"), Genome("101"), rng)
    with pytest.raises(ValueError, match="within \\[0, 1\\]"):
        BitFlip(1.5)


def test_operators_from_config():
    config = GaConfig.model_validate({"crossover": {"kind": "uniform", "prob": 0.7, "swap_prob": 0.3}})
    op = crossover_from_config(config.crossover)
    assert isinstance(op, Uniform) and (op.prob, op.swap_prob) == (0.7, 0.3)
    assert isinstance(crossover_from_config(GaConfig().crossover), OnePoint)
    assert mutation_from_config(GaConfig().mutation).bit_prob == 0.05
