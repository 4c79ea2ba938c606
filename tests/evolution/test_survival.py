"""The survival strategies join the survival contract (ga_nas/testing/operator_contract.py), and
the GA's loop uses the one the config names."""

from __future__ import annotations

import pytest

from ga_nas.config.ga import GaConfig
from ga_nas.evolution import GeneticAlgorithm, LinearRanking, Roulette, Tournament
from ga_nas.evolution.multiobjective import Nsga2
from ga_nas.evolution.survival import FitnessSurvival, Nsga2Survival, survival_from_config
from ga_nas.testing.operator_contract import SurvivalContract


class TestTournamentSurvival(SurvivalContract):
    @pytest.fixture
    def survival(self):
        return FitnessSurvival(Tournament(3))


class TestRouletteSurvival(SurvivalContract):
    @pytest.fixture
    def survival(self):
        return FitnessSurvival(Roulette())


class TestRankingSurvival(SurvivalContract):
    @pytest.fixture
    def survival(self):
        return FitnessSurvival(LinearRanking(1.5))


class TestNsga2Survival(SurvivalContract):
    @pytest.fixture
    def survival(self):
        return Nsga2Survival(Nsga2(["accuracy", "n_params"]), size=6)


@pytest.mark.parametrize(("selection", "expected"), [
    ({"kind": "tournament", "size": 2}, "FitnessSurvival(Tournament(size=2))"),
    ({"kind": "roulette"}, "FitnessSurvival(Roulette())"),
    ({"kind": "rank", "pressure": 1.2}, "FitnessSurvival(LinearRanking(pressure=1.2))"),
    ({"kind": "nsga2"}, "Nsga2Survival(Nsga2(objectives=['accuracy', 'n_params']), size=8)"),
])
def test_the_config_chooses_the_survival(selection, expected):
    config = GaConfig(population=8, generations=2, selection=selection)
    assert repr(survival_from_config(config)) == expected


def test_a_survival_given_replaces_the_configs(layout):
    config = GaConfig(population=6, generations=2, selection={"kind": "nsga2"})
    chosen = FitnessSurvival(Tournament(2))
    ga = GeneticAlgorithm(layout, config, seed=1, survival=chosen)
    assert ga.survival is chosen
    batch = ga.ask()
    ga.tell({key: 0.5 for key in batch.pending_keys})  # no accuracies: this survival needs none
    assert ga.parents == ()  # a fitness survival keeps no pool of its own
