"""NSGA-II (``ga.selection: {kind: nsga2}``): finds a known front, keeps it, and resumes exactly."""

from __future__ import annotations

import functools
import itertools
import json

import numpy as np
import pytest

from ga_nas.config.ga import GaConfig
from ga_nas.encoding import Genome, GenomeLayout
from ga_nas.errors import CheckpointError, ConfigError
from ga_nas.evolution import GeneticAlgorithm
from ga_nas.evolution.multiobjective import Nsga2, dominates, non_dominated, objective_vector

LAYOUT = GenomeLayout(
    ("Fy", "Mz", "Fz"), ("alpha", "mu"), hidden=[(0, 8), (0, 4)],
    hidden_activations=["logistic", "tanh"], output_activations=["linear"],
)
OBJECTIVES = ("accuracy", "n_params")


def synthetic_accuracy(arch) -> float:
    """More hidden nodes help up to 4 (then 2 in layer 2), Fy and Mz help, tanh helps a little.
    Exact binary fractions, so that equal networks give bit-equal accuracies."""
    h = [*arch.hidden, 0, 0]
    value = 0.375 + 0.125 * min(h[0], 4) + 0.0625 * min(h[1], 2)
    value += 0.125 * ("Fy" in arch.inputs) + 0.0625 * ("Mz" in arch.inputs)
    value += 0.03125 * bool(arch.activations and arch.activations[0] == "tanh")
    return value


@functools.cache
def true_front() -> frozenset[tuple[float, ...]]:
    networks = {}
    for bits in itertools.product("01", repeat=LAYOUT.length):
        arch = LAYOUT.decode(Genome("".join(bits)))
        networks[arch.key] = arch
    vectors = [objective_vector(a, synthetic_accuracy(a), OBJECTIVES) for a in networks.values()]
    return frozenset(vectors[i] for i in non_dominated(vectors, (1.0, -1.0)))


def config(**changes) -> GaConfig:
    doc = {"population": 20, "generations": 40, "selection": {"kind": "nsga2"}, "elitism": 2,
           "immigrants": 0.1, "mutation": {"bit_prob": 0.1}, **changes}
    return GaConfig.model_validate(doc)


def step(ga: GeneticAlgorithm) -> None:
    pending = ga.ask().pending()
    accuracy = {k: synthetic_accuracy(a) for k, a in pending.items()}
    ga.tell(accuracy, accuracy)


def test_nsga2_finds_the_known_front_within_40_generations_for_9_of_10_seeds_and_keeps_it():
    """Measured over seeds 0-19: all 20 find the 10-member front, in 11 to 39 generations (median 24.5)."""
    front = true_front()
    assert len(front) == 10  # from 4 to 28 parameters
    generations_needed = []
    kept_checked = False
    for seed in range(10):
        ga = GeneticAlgorithm(LAYOUT, config(generations=43), seed=seed)
        seen: dict = {}
        needed = None
        while ga.generation < 40 and needed is None:
            batch = ga.ask()
            seen.update({m.key: m.architecture for m in batch})
            step(ga)
            vectors = [objective_vector(seen[k], ga.accuracies[k], OBJECTIVES) for k in ga.evaluated]
            if {vectors[i] for i in non_dominated(vectors, (1.0, -1.0))} == front:
                needed = ga.generation
        generations_needed.append(needed)
        if needed is not None and not kept_checked:
            kept_checked = True
            for _ in range(3):  # elitist survival: a population of 20 keeps the whole front
                step(ga)
                assert front <= {ga.objectives(m) for m in ga.parents}
    assert sum(g is not None for g in generations_needed) >= 9, generations_needed
    assert kept_checked


def test_survivors_are_the_first_fronts_then_the_least_crowded():
    nsga2 = Nsga2(OBJECTIVES)
    rng = np.random.default_rng(0)
    for _ in range(50):
        vectors = [(float(rng.integers(0, 5)), float(rng.integers(1, 6))) for _ in range(12)]
        ranks, crowding = nsga2.rank_and_crowding(vectors)
        # rank 0 is exactly the non-dominated set; each later rank is non-dominated after removing earlier ones
        assert {i for i, r in enumerate(ranks) if r == 0} == set(non_dominated(vectors, (1.0, -1.0)))
        for i, j in itertools.permutations(range(len(vectors)), 2):
            if dominates(vectors[i], vectors[j], (1.0, -1.0)):
                assert ranks[i] < ranks[j]
        chosen = nsga2.survivors(vectors, 6)
        assert len(chosen) == len(set(chosen)) == 6
        worst_rank = max(ranks[i] for i in chosen)
        assert {i for i in range(12) if ranks[i] < worst_rank} <= set(chosen)  # whole better fronts first
        assert [(ranks[i], -crowding[i]) for i in chosen] == sorted((ranks[i], -crowding[i]) for i in chosen)


def test_parents_win_binary_tournaments_by_rank_then_crowding():
    nsga2 = Nsga2(OBJECTIVES)
    # 0 dominates 1 dominates 2; a tournament between two of them picks the lower index
    vectors = [(0.9, 5.0), (0.8, 6.0), (0.7, 7.0)]
    picks = nsga2.parents(vectors, 2000, np.random.default_rng(1))
    counts = np.bincount(picks, minlength=3) / 2000
    # P(win) = 1 - (rank position / 3)^2-style: best 5/9, middle 3/9, worst 1/9
    assert counts == pytest.approx([5 / 9, 3 / 9, 1 / 9], abs=0.03)


def test_tell_needs_the_accuracies_under_nsga2():
    ga = GeneticAlgorithm(LAYOUT, config(), seed=1)
    pending = ga.ask().pending()
    with pytest.raises(ValueError, match="NSGA-II needs the accuracy"):
        ga.tell({k: 0.5 for k in pending})


def test_k_generations_then_from_state_equals_straight():
    straight = GeneticAlgorithm(LAYOUT, config(generations=8), seed=5)
    while not straight.done:
        step(straight)
    first = GeneticAlgorithm(LAYOUT, config(generations=3), seed=5)
    while not first.done:
        step(first)
    state = json.loads(json.dumps(first.state_dict()))
    resumed = GeneticAlgorithm.from_state(LAYOUT, config(generations=8), state)
    while not resumed.done:
        step(resumed)
    a, b = straight.state_dict(), resumed.state_dict()
    for part in ("population", "parents", "history", "evaluated", "accuracy", "hall_of_fame"):
        assert a[part] == b[part], part


def test_a_state_without_parents_is_refused_for_nsga2():
    ga = GeneticAlgorithm(LAYOUT, config(generations=3), seed=5)
    step(ga)
    state = json.loads(json.dumps(ga.state_dict()))
    state["parents"] = []
    with pytest.raises(CheckpointError, match="NSGA-II run needs its parents"):
        GeneticAlgorithm.from_state(LAYOUT, config(generations=3), state)


@pytest.mark.parametrize(
    ("objectives", "message"),
    [
        (["n_params", "n_inputs"], "must include accuracy"),
        (["accuracy", "accuracy"], "repeated: accuracy"),
        (["accuracy"], "at least 2"),
        (["accuracy", "size"], "n_params"),
    ],
)
def test_bad_objectives_are_refused(objectives, message):
    from ga_nas.config import validate

    with pytest.raises(ConfigError, match=message):
        validate(GaConfig, {"selection": {"kind": "nsga2"}, "objectives": objectives}, "ga")
