from __future__ import annotations

import itertools

import pytest

from ga_nas.encoding import Genome
from ga_nas.evolution import GenerationRecord, HallOfFame, HallOfFameEntry, mean_pairwise_hamming
from ga_nas.evolution.termination import FitnessGoal, MaxGenerations, Stagnation


def test_mean_pairwise_hamming_equals_the_direct_count():
    genomes = [Genome(s) for s in ("0000", "1111", "1010", "1010", "0111")]
    direct = [a.hamming(b) for a, b in itertools.combinations(genomes, 2)]
    assert mean_pairwise_hamming(genomes) == pytest.approx(sum(direct) / len(direct))
    assert mean_pairwise_hamming(genomes[:1]) == 0.0 and mean_pairwise_hamming([Genome("")] * 3) == 0.0


def entry(key, fitness, generation=0):
    return HallOfFameEntry(key, Genome("01"), fitness, generation)


def test_hall_of_fame_keeps_distinct_best_networks_in_order():
    hall = HallOfFame(3)
    hall.update([entry("a", 0.5), entry("b", 0.9), entry("a", 0.5, 1), entry("c", 0.5, 2), entry("d", 0.1)])
    assert [(e.key, e.generation) for e in hall] == [("b", 0), ("a", 0), ("c", 2)]  # ties: first found first
    hall.update([entry("e", 0.95, 3)])
    assert [e.key for e in hall] == ["e", "b", "a"] and hall.best.key == "e"
    assert HallOfFame(3, (HallOfFameEntry.from_dict(d) for d in hall.to_list())).entries == hall.entries


def test_under_multi_fidelity_the_higher_fidelity_ranks_first():
    """A fitness at 25 epochs does not outrank a full training's, however high (and a network seen
    again fully trained takes its place at that fidelity)."""
    hall = HallOfFame(3)
    hall.update([HallOfFameEntry("a", Genome("01"), 0.99, 0, 25.0), HallOfFameEntry("b", Genome("01"), 0.7, 0),
                 HallOfFameEntry("c", Genome("01"), 0.8, 0, 75.0)])
    assert [e.key for e in hall] == ["b", "c", "a"] and hall.best.key == "b"
    hall.update([HallOfFameEntry("a", Genome("01"), 0.9, 1)])  # "a" fully trained in generation 1
    assert [(e.key, e.fitness, e.generation) for e in hall] == [("a", 0.9, 1), ("b", 0.7, 0), ("c", 0.8, 0)]
    hall.update([HallOfFameEntry("c", Genome("01"), 0.95, 2, 25.0)])  # a lower fidelity changes nothing
    assert [e.key for e in hall][2] == "c" and hall.entries[2].fidelity == 75.0
    assert HallOfFame(3, (HallOfFameEntry.from_dict(d) for d in hall.to_list())).entries == hall.entries
    assert "fidelity" not in hall.entries[0].to_dict() and hall.entries[2].to_dict()["fidelity"] == 75.0


def record(generation, max_fitness, best_so_far):
    return GenerationRecord(
        generation, max_fitness, 0.0, 0.0, 0.0, "k", "01", best_so_far, 2, 1, 0.5, 0.0, 2, 1, 0, 0
    )


def test_record_round_trip():
    r = record(3, 0.5, 0.7)
    assert GenerationRecord.from_dict(r.to_dict()) == r
    with pytest.raises(KeyError, match="lacks"):
        GenerationRecord.from_dict({"generation": 1})


def test_terminations():
    history = [
        record(0, 0.5, 0.5),
        record(1, 0.4, 0.5),
        record(2, 0.6, 0.6),
        record(3, 0.6, 0.6),
        record(4, 0.1, 0.6),
    ]
    assert MaxGenerations(5).reason(history) == "generations" and MaxGenerations(6).reason(history) is None
    assert FitnessGoal(0.6).reason(history[:4]) == "fitness_goal" and FitnessGoal(0.6).reason(history) is None
    assert Stagnation(2).reason(history) == "stagnation"  # no gain over generations 3 and 4
    assert Stagnation(3).reason(history) is None  # generation 2 improved on generation 1
    assert Stagnation(1).reason(history[:2]) == "stagnation" and Stagnation(1).reason(history[:1]) is None
