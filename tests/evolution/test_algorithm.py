"""The ask/tell loop: composition of a generation, elitism, caching, determinism, resume."""

from __future__ import annotations

import json
import random

import numpy as np
import pytest

from ga_nas.config.ga import GaConfig
from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.errors import CheckpointError
from ga_nas.evolution import GeneticAlgorithm, evaluation_seed, evolve

INPUTS = ("Fy", "Mz", "Fz")
OUTPUTS = ("alpha", "mu")


def pseudo_random_fitness(architecture: Architecture, seed: int) -> float:
    """A fitness that depends only on the evaluation seed (hence on the key): rugged, deterministic."""
    return (seed % 100_003) / 100_003


def small_config(**changes) -> GaConfig:
    data = {"population": 12, "generations": 8, "elitism": 2, "immigrants": 0.2, "hall_of_fame": 5}
    data.update(changes)
    return GaConfig.model_validate(data)


def run(layout, config, seed, evaluate=pseudo_random_fitness):
    ga = GeneticAlgorithm(layout, config, seed)
    evolve(ga, evaluate)
    return ga


def test_first_generation_is_random_and_pending(layout):
    ga = GeneticAlgorithm(layout, small_config(), seed=3)
    batch = ga.ask()
    assert batch.generation == 0 and len(batch) == 12
    assert all(m.origin == "initial" and m.fitness is None for m in batch)
    assert list(batch.pending()) == list(batch.pending_keys) == list(batch.keys)
    assert ga.ask() is batch  # idempotent until tell
    assert all(len(m.genome) == layout.length and layout.decode(m.genome) == m.architecture for m in batch)


def test_composition_of_later_generations(layout):
    config = small_config(population=12, elitism=2, immigrants=0.25)
    ga = GeneticAlgorithm(layout, config, seed=1)
    ga.tell({k: pseudo_random_fitness(a, evaluation_seed(1, k)) for k, a in ga.ask().pending().items()})
    origins = [m.origin for m in ga.ask()]
    assert origins == ["elite"] * 2 + ["offspring"] * 7 + ["immigrant"] * 3


def test_elitism_keeps_the_best_unchanged(layout):
    ga = GeneticAlgorithm(layout, small_config(generations=10, elitism=2), seed=5)
    while not ga.done:
        previous = ga.population
        batch = ga.ask()
        if previous:
            ranked = sorted(previous, key=lambda m: -m.fitness)
            elites = [m for m in batch if m.origin == "elite"]
            assert elites[0].genome == ranked[0].genome and elites[0].fitness == ranked[0].fitness
            assert elites[1].fitness == max(m.fitness for m in ranked if m.key != ranked[0].key)
        ga.tell({k: pseudo_random_fitness(a, evaluation_seed(5, k)) for k, a in batch.pending().items()})
    maxima = [r.max_fitness for r in ga.history]
    assert maxima == sorted(maxima)  # with elitism the best never gets lost
    assert ga.best.fitness == maxima[-1] == ga.history[-1].best_fitness_so_far


def test_without_elitism_the_best_may_be_lost_but_the_hall_of_fame_keeps_it(layout):
    ga = run(layout, small_config(elitism=0, generations=12, hall_of_fame=3), seed=2)
    assert ga.best.fitness == max(r.max_fitness for r in ga.history)
    assert [e.fitness for e in ga.hall_of_fame] == sorted((e.fitness for e in ga.hall_of_fame), reverse=True)
    assert len({e.key for e in ga.hall_of_fame}) == 3


def test_cached_networks_are_not_evaluated_again(layout):
    calls = []

    def evaluate(arch, seed):
        calls.append(arch.key)
        return pseudo_random_fitness(arch, seed)

    ga = GeneticAlgorithm(layout, small_config(generations=15), seed=4)
    evolve(ga, evaluate)
    assert len(calls) == len(set(calls)) == len(ga.evaluated)
    assert sum(r.n_new_keys for r in ga.history) == len(calls)
    assert all(r.n_requested == r.n_members - r.n_elites for r in ga.history)
    assert any(r.n_new_keys < r.n_requested for r in ga.history[1:])  # some hits


def test_the_same_seed_gives_identical_runs_and_different_seeds_differ(layout):
    config = small_config()
    first, second = run(layout, config, 11), run(layout, config, 11)
    assert first.history == second.history and first.state_dict() == second.state_dict()
    assert run(layout, config, 12).history != first.history


def test_results_do_not_depend_on_evaluation_order_or_global_random(layout):
    config = small_config()
    reference = run(layout, config, 8)
    ga = GeneticAlgorithm(layout, config, 8)
    while not ga.done:
        pending = list(ga.ask().pending().items())
        random.shuffle(pending)  # another worker order
        random.seed(random.random())  # and outside code using the global generator
        np.random.seed(0)
        ga.tell(dict((k, pseudo_random_fitness(a, evaluation_seed(8, k))) for k, a in pending))
    assert ga.history == reference.history


def test_the_run_leaves_the_global_random_generator_alone(layout):
    random.seed(42)
    state = random.getstate()
    run(layout, small_config(), 1)
    assert random.getstate() == state


@pytest.mark.parametrize("k", [0, 1, 3, 7])
def test_resume_from_json_state_continues_exactly(layout, k):
    config = small_config(generations=8)
    straight = run(layout, config, 21)

    ga = GeneticAlgorithm(layout, config, 21)
    for _ in range(k):
        ga.tell(
            {key: pseudo_random_fitness(a, evaluation_seed(21, key)) for key, a in ga.ask().pending().items()}
        )
    ga.ask()  # a pending, unanswered batch is not part of the state
    text = json.dumps(ga.state_dict(), allow_nan=False)
    resumed = GeneticAlgorithm.from_state(
        GenomeLayout(INPUTS, OUTPUTS, hidden=[(0, 16), (0, 8)]), config, json.loads(text)
    )
    assert resumed.generation == k
    evolve(resumed, pseudo_random_fitness)
    assert resumed.history == straight.history
    assert resumed.state_dict() == straight.state_dict()


def test_a_finished_run_can_be_extended(layout):
    short = run(layout, small_config(generations=4), 6)
    longer = GeneticAlgorithm.from_state(layout, small_config(generations=9), short.state_dict())
    assert not longer.done
    evolve(longer, pseudo_random_fitness)
    assert longer.history == run(layout, small_config(generations=9), 6).history


def test_from_state_refuses_other_layouts_configs_and_corrupt_states(layout):
    state = run(layout, small_config(generations=2), 6).state_dict()
    other_layout = GenomeLayout(INPUTS, OUTPUTS, hidden=[(0, 15), (0, 8)])
    with pytest.raises(CheckpointError, match="another genome layout"):
        GeneticAlgorithm.from_state(other_layout, small_config(generations=2), state)
    with pytest.raises(CheckpointError, match="ga.population, ga.selection"):
        GeneticAlgorithm.from_state(
            layout, small_config(population=13, selection={"kind": "roulette"}), state
        )
    GeneticAlgorithm.from_state(layout, small_config(population=13), state, allow_config_change=True)
    with pytest.raises(CheckpointError, match="schema"):
        GeneticAlgorithm.from_state(layout, small_config(), {**state, "schema": "x"})
    broken = json.loads(json.dumps(state))
    broken["population"][0]["genome"] = broken["population"][0]["genome"][::-1] + "0"
    with pytest.raises(CheckpointError, match="malformed"):
        GeneticAlgorithm.from_state(layout, small_config(generations=2), broken)
    broken = json.loads(json.dumps(state))
    broken["hall_of_fame"][0]["key"] = "in=Fy|h=-|out=alpha+mu:linear"
    with pytest.raises(CheckpointError, match="hall_of_fame"):
        GeneticAlgorithm.from_state(layout, small_config(generations=2), broken)
    broken = json.loads(json.dumps(state))
    del broken["history"][0]
    with pytest.raises(CheckpointError, match="disagrees"):
        GeneticAlgorithm.from_state(layout, small_config(generations=2), broken)


def test_tell_is_strict(layout):
    ga = GeneticAlgorithm(layout, small_config(), 1)
    with pytest.raises(RuntimeError, match="ask"):
        ga.tell({})
    batch = ga.ask()
    keys = list(batch.pending_keys)
    with pytest.raises(ValueError, match="no fitness for 1 pending"):
        ga.tell(dict.fromkeys(keys[:-1], 0.5))
    with pytest.raises(ValueError, match="not a member"):
        ga.tell({**dict.fromkeys(keys, 0.5), "in=x|h=-|out=y:linear": 0.1})
    with pytest.raises(ValueError, match="finite"):
        ga.tell({**dict.fromkeys(keys, 0.5), keys[0]: float("nan")})
    with pytest.raises(ValueError, match="must be a number"):
        ga.tell({**dict.fromkeys(keys, 0.5), keys[0]: "good"})
    ga.tell(dict.fromkeys(keys, np.float64(0.5)))  # numpy scalars are fine
    batch = ga.ask()
    elite = next(m for m in batch if m.origin == "elite")
    pending = dict.fromkeys(batch.pending_keys, 0.25)
    with pytest.raises(ValueError, match="already has fitness 0.5"):
        ga.tell({**pending, elite.key: 0.7})
    ga.tell({**pending, elite.key: 0.5})  # repeating a known value is allowed
    assert ga.generation == 2


def test_stop_from_a_callback_and_asking_a_finished_run(layout):
    def stop_after_three(ga, record):
        if record.generation == 2:
            ga.stop("time budget")

    ga = GeneticAlgorithm(layout, small_config(generations=50), 1)
    result = evolve(ga, pseudo_random_fitness, callbacks=[stop_after_three])
    assert result.stop_reason == "time budget" and len(result.history) == 3
    with pytest.raises(RuntimeError, match="finished"):
        ga.ask()


def test_callbacks_with_on_generation_get_every_record(layout):
    class Recorder:
        def __init__(self):
            self.generations = []

        def on_generation(self, ga, record):
            self.generations.append(record.generation)
            json.dumps(ga.state_dict(), allow_nan=False)  # a checkpoint can be taken here

    recorder = Recorder()
    result = evolve(
        GeneticAlgorithm(layout, small_config(generations=5), 1), pseudo_random_fitness, callbacks=[recorder]
    )
    assert recorder.generations == [0, 1, 2, 3, 4] and result.stop_reason == "generations"
    assert result.best_architecture == layout.decode(result.best.genome)
    assert result.best.key == layout.key(result.best.genome)
    assert result.n_evaluations == sum(r.n_new_keys for r in result.history)


@pytest.mark.parametrize(
    "changes",
    [
        {"selection": {"kind": "roulette"}},
        {"selection": {"kind": "rank", "pressure": 1.8}},
        {"selection": {"kind": "tournament", "size": 1}},
        {"crossover": {"kind": "two_point", "prob": 1.0}},
        {"crossover": {"kind": "uniform", "prob": 0.5}},
        {"population": 2, "elitism": 1, "immigrants": 0.0},
        {"population": 5, "elitism": 0, "immigrants": 1.0},
    ],
    ids=repr,
)
def test_every_operator_kind_runs_end_to_end(layout, changes):
    ga = run(layout, small_config(**changes), 3)
    assert len(ga.history) == ga.config.generations
    assert all(r.n_members == ga.config.population for r in ga.history)


def test_history_records(layout):
    ga = run(layout, small_config(), 9)
    for record in ga.history:
        assert record.min_fitness <= record.mean_fitness <= record.max_fitness
        assert record.n_unique_keys / record.n_members == record.unique_fraction
        assert 0 <= record.mean_hamming <= layout.length
        assert layout.key(record.best_genome) == record.best_key
    assert ga.history[0].n_new_keys == ga.history[0].n_unique_keys


def test_a_layout_with_a_single_network(layout):
    single = GenomeLayout(
        ["a"], ["y"], hidden=[(3, 3)], hidden_activations=["tanh"], output_activations=["linear"]
    )
    ga = run(single, small_config(generations=3), 0)
    assert len(ga.evaluated) == 1 and ga.history[-1].unique_fraction == 1 / 12


def test_extra_terminations_come_first_and_the_generation_count_still_applies(layout):
    from ga_nas.evolution import FitnessGoal

    ga = GeneticAlgorithm(layout, small_config(generations=4), 1, terminations=[FitnessGoal(0.0)])
    evolve(ga, pseudo_random_fitness)
    assert ga.stop_reason == "fitness_goal" and len(ga.history) == 1
    never = GeneticAlgorithm(layout, small_config(generations=4), 1, terminations=[FitnessGoal(2.0)])
    assert evolve(never, pseudo_random_fitness).stop_reason == "generations"


def test_evaluation_seed_of_the_run(layout):
    ga = GeneticAlgorithm(layout, small_config(), 17)
    key = ga.ask().keys[0]
    assert ga.evaluation_seed(key) == evaluation_seed(17, key)


def test_seed_must_be_valid(layout):
    with pytest.raises(ValueError, match="integer >= 0"):
        GeneticAlgorithm(layout, small_config(), -3)


def test_without_the_cache_every_member_is_pending_in_every_generation(layout):
    """``cache=False`` (thesis Sec. 4.3.6): elites and repeated keys are evaluated again, the new
    fitness is taken, and a resumed GA continues exactly."""
    ga = GeneticAlgorithm(layout, small_config(generations=6), seed=4, cache=False)
    calls = 0
    for generation in range(6):
        batch = ga.ask()
        assert set(batch.pending()) == {m.key for m in batch.members}
        assert all(m.fitness is None for m in batch.members)
        calls += len(batch.pending())
        # a new draw per generation: the same key gets another fitness
        ga.tell({k: pseudo_random_fitness(a, evaluation_seed(generation, k)) for k, a in batch.pending().items()})
        if generation == 2:
            state = json.loads(json.dumps(ga.state_dict()))
    assert calls == sum(r.n_unique_keys for r in ga.history)
    assert any(r.n_elites for r in ga.history[1:])
    resumed = GeneticAlgorithm.from_state(layout, small_config(generations=6), state)
    assert resumed.cache is False
    for generation in range(3, 6):
        batch = resumed.ask()
        resumed.tell({k: pseudo_random_fitness(a, evaluation_seed(generation, k)) for k, a in batch.pending().items()})
    assert [r.to_dict() for r in resumed.history] == [r.to_dict() for r in ga.history]
