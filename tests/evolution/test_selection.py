"""Contract tests that every selection operator passes, plus their selection probabilities."""

from __future__ import annotations

import random
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ga_nas.config.ga import GaConfig
from ga_nas.evolution import (
    SELECTIONS,
    LinearRanking,
    Roulette,
    Tournament,
    linear_ranking_probabilities,
    selection_from_config,
)

ALL_SELECTIONS = [Tournament(1), Tournament(3), Roulette(), LinearRanking(1.0), LinearRanking(2.0)]


def test_every_registered_selection_is_in_the_contract_suite():
    assert {type(op) for op in ALL_SELECTIONS} == set(SELECTIONS.values())


@pytest.mark.parametrize("selection", ALL_SELECTIONS, ids=repr)
@settings(max_examples=60, deadline=None)
@given(
    fitnesses=st.lists(st.floats(0, 10, allow_nan=False) | st.just(0.0), min_size=1, max_size=25),
    k=st.integers(0, 30),
    seed=st.integers(0, 2**32),
)
def test_selection_contract(selection, fitnesses, k, seed):
    random_state = random.getstate()
    chosen = selection(fitnesses, k, np.random.default_rng(seed))
    assert random.getstate() == random_state
    assert len(chosen) == k and all(isinstance(i, int) and 0 <= i < len(fitnesses) for i in chosen)
    assert selection(fitnesses, k, np.random.default_rng(seed)) == chosen


def frequencies(selection, fitnesses, n=40_000, seed=0) -> np.ndarray:
    counts = Counter(selection(fitnesses, n, np.random.default_rng(seed)))
    return np.array([counts[i] for i in range(len(fitnesses))]) / n


def test_roulette_is_fitness_proportionate():
    fitnesses = [1.0, 0.0, 3.0, 4.0]
    assert np.allclose(frequencies(Roulette(), fitnesses), [0.125, 0.0, 0.375, 0.5], atol=0.01)
    assert np.allclose(frequencies(Roulette(), [0.0, 0.0, 0.0, 0.0]), 0.25, atol=0.01)
    with pytest.raises(ValueError, match="fitness >= 0"):
        Roulette()([0.5, -0.1], 3, np.random.default_rng(0))


def test_tournament_probabilities():
    # Best of 2 drawn with replacement from 3 distinct members: P(rank r from the bottom) = (2r - 1) / 9.
    assert np.allclose(frequencies(Tournament(2), [0.1, 0.5, 0.9]), [1 / 9, 3 / 9, 5 / 9], atol=0.01)
    assert np.allclose(frequencies(Tournament(1), [0.1, 0.5, 0.9]), 1 / 3, atol=0.01)


def test_linear_ranking_probabilities_closed_form():
    # N = 3, s = 1.5: worst (2 - s)/N, middle 1/N, best s/N, whatever the fitness values.
    assert np.allclose(linear_ranking_probabilities([7.0, -1.0, 1e6], 1.5), [1 / 3, 0.5 / 3, 1.5 / 3])
    assert np.allclose(linear_ranking_probabilities([1.0, 2.0, 3.0, 4.0], 1.0), 0.25)
    # Ties share the mean of their ranks.
    tied = linear_ranking_probabilities([1.0, 5.0, 5.0, 0.0], 2.0)
    assert tied[1] == tied[2] and tied.sum() == pytest.approx(1.0)
    assert np.allclose(
        frequencies(LinearRanking(1.5), [7.0, -1.0, 1e6]), [1 / 3, 0.5 / 3, 1.5 / 3], atol=0.01
    )


def test_bad_inputs_are_refused():
    with pytest.raises(ValueError, match="finite"):
        Tournament(2)([0.1, float("nan")], 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="empty"):
        Tournament(2)([], 2, np.random.default_rng(0))
    with pytest.raises(ValueError, match="integer >= 1"):
        Tournament(0)
    with pytest.raises(ValueError, match="within \\[1, 2\\]"):
        LinearRanking(2.5)


def test_selections_from_config():
    assert isinstance(selection_from_config(GaConfig().selection), Tournament)
    rank = selection_from_config(
        GaConfig.model_validate({"selection": {"kind": "rank", "pressure": 1.2}}).selection
    )
    assert isinstance(rank, LinearRanking) and rank.pressure == 1.2
    roulette = GaConfig.model_validate({"selection": {"kind": "roulette"}}).selection
    assert isinstance(selection_from_config(roulette), Roulette)


@pytest.mark.parametrize("fitnesses", [[5e-324], [5e-324, 0.0, 1e-320], [2e-310, 3e-310]])
def test_roulette_chooses_k_members_also_for_subnormal_fitnesses(fitnesses):
    # found by the contract suite: selRoulette's wheel does not close when random() * total rounds
    # up to the (subnormal) total, and it then chose no member at all
    for seed in range(40):
        chosen = Roulette()._select(list(fitnesses), 5, np.random.default_rng(seed))
        assert len(chosen) == 5 and all(0 <= i < len(fitnesses) for i in chosen)
    largest = int(np.argmax(fitnesses))
    counts = np.bincount(Roulette()._select(list(fitnesses), 4000, np.random.default_rng(1)), minlength=len(fitnesses))
    assert counts[largest] == counts.max()
