"""The evaluation policies join the policy contract (ga_nas/testing/policy_contract.py), and the
configuration chooses the policy."""

from __future__ import annotations

import pytest
from run_helpers import small_config

from ga_nas.runner.policies import EvaluateNewKeys, TrainEveryMember, policy_from_config
from ga_nas.testing.policy_contract import PolicyContract


class TestEvaluateNewKeys(PolicyContract):
    @pytest.fixture
    def policy(self):
        return EvaluateNewKeys(master_seed=3)


class TestTrainEveryMember(PolicyContract):
    @pytest.fixture
    def policy(self):
        return TrainEveryMember(master_seed=3)


def test_the_config_chooses_the_policy_and_its_seed():
    assert type(policy_from_config(small_config())) is EvaluateNewKeys
    chosen = policy_from_config(small_config(**{"fitness.cache": False, "seed": 7}))
    assert type(chosen) is TrainEveryMember and chosen.master_seed == 7
    assert chosen.reuse.cache is False and chosen.keeps_trainings


def test_every_member_trains_each_occurrence_and_new_keys_each_key_once():
    from ga_nas.evolution import GeneticAlgorithm
    from ga_nas.runner.policies import Evaluations
    from ga_nas.testing.policy_contract import _CONFIG, _LAYOUT, RecordingTrainer, _Silent

    for policy, expected in ((EvaluateNewKeys(1), "keys"), (TrainEveryMember(1), "members")):
        ga = GeneticAlgorithm(_LAYOUT, _CONFIG, seed=1, reuse=policy.reuse)
        done = Evaluations()
        trainer = RecordingTrainer(policy, done)
        batch = ga.ask()
        policy.evaluate(batch, done, trainer, progress=_Silent(), n_generations=1)
        n = len(batch.pending_keys) if expected == "keys" else len(batch.members)
        assert len(trainer.trained) == n
