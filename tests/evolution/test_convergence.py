"""Convergence on problems with a known answer: a synthetic fitness peaked at one architecture."""

from __future__ import annotations

import pytest

from ga_nas.config.ga import GaConfig
from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.evolution import GeneticAlgorithm, evolve

INPUTS = ("Fy", "Mz", "Fz")
OUTPUTS = ("alpha", "mu")


def peaked_at(target: Architecture):
    """Fitness 1 at ``target``, falling smoothly with the distance from it (node counts, inputs, activations)."""

    def padded(values, fill):
        return [*values, *[fill] * (2 - len(values))]

    target_hidden, target_acts = padded(target.hidden, 0), padded(target.activations, None)

    def fitness(arch: Architecture, seed: int) -> float:
        distance = len(set(arch.inputs) ^ set(target.inputs))
        hidden = padded(arch.hidden, 0)
        distance += abs(hidden[0] - target_hidden[0]) / 4 + abs(hidden[1] - target_hidden[1]) / 2
        distance += sum(a != b for a, b in zip(padded(arch.activations, None), target_acts, strict=True))
        distance += arch.output_activation != target.output_activation
        return 1.0 / (1.0 + distance)

    return fitness


def search(code: str, target: Architecture, seed: int, generations: int):
    # The thesis' run settings (population 20, tournament, one-point crossover, elitism 1).
    layout = GenomeLayout(INPUTS, OUTPUTS, hidden=[(0, 16), (0, 8)], code=code)  # type: ignore[arg-type]
    config = GaConfig.model_validate({"generations": generations, "stop": {"fitness_goal": 1.0}})
    return evolve(GeneticAlgorithm(layout, config, seed), peaked_at(target))


# Measured by bench/ga_convergence.py over seeds 0..99: all 100 runs find this target within 30
# generations, typically after 9.
ONE_LAYER = Architecture(INPUTS, OUTPUTS, [10], ["tanh"], "linear")
# A two-layer target with plain binary codes stalls in about one run in ten on a Hamming cliff
# (hidden-2: 3 -> 4 nodes is code 0111 -> 1000); with Gray codes 98 of 100 runs find it in 50.
TWO_LAYERS = Architecture(("Fy", "Fz"), OUTPUTS, [12, 3], ["tanh", "logistic"], "linear")


@pytest.mark.parametrize("seed", range(6))
def test_finds_a_one_layer_optimum_within_30_generations(seed):
    result = search("binary", ONE_LAYER, seed, generations=30)
    assert result.best_architecture == ONE_LAYER and result.best.fitness == 1.0
    assert result.stop_reason == "fitness_goal"
    assert result.n_evaluations < 600  # out of 7 * (3 + 16*3*3 + 16*8*27) = 25221 networks


def test_finds_a_two_layer_optimum_with_gray_codes():
    found = [
        search("gray", TWO_LAYERS, seed, generations=50).best_architecture == TWO_LAYERS for seed in range(10)
    ]
    assert sum(found) >= 9


def test_search_beats_random_sampling_of_the_same_budget():
    import numpy as np

    layout = GenomeLayout(INPUTS, OUTPUTS, hidden=[(0, 16), (0, 8)])
    fitness = peaked_at(TWO_LAYERS)
    ga_best, random_best = [], []
    for seed in range(5):
        result = search("binary", TWO_LAYERS, seed, generations=20)
        ga_best.append(result.best.fitness)
        rng = np.random.default_rng(seed)
        samples = {
            layout.key(g): layout.decode(g) for g in (layout.random(rng) for _ in range(result.n_evaluations))
        }
        random_best.append(max(fitness(a, 0) for a in samples.values()))
    assert all(g > r for g, r in zip(ga_best, random_best, strict=True))
