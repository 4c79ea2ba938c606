"""The evaluation policies join the policy contract (ga_nas/testing/policy_contract.py), and the
configuration chooses the policy."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from run_helpers import small_config

from ga_nas.runner.fidelity import SuccessiveHalving, by_nsga2, policy_from_config
from ga_nas.runner.policies import EvaluateNewKeys, TrainEveryMember
from ga_nas.testing.policy_contract import PolicyContract


class TestEvaluateNewKeys(PolicyContract):
    @pytest.fixture
    def policy(self):
        return EvaluateNewKeys(master_seed=3)


class TestTrainEveryMember(PolicyContract):
    @pytest.fixture
    def policy(self):
        return TrainEveryMember(master_seed=3)


class TestSuccessiveHalvingByKey(PolicyContract):
    @pytest.fixture
    def policy(self):
        return SuccessiveHalving(master_seed=3, rungs=(1, 3, 9), eta=3)


class TestSuccessiveHalvingEveryMember(PolicyContract):
    @pytest.fixture
    def policy(self):
        return SuccessiveHalving(master_seed=3, rungs=(2, 4), eta=2, cache=False)


class TestSuccessiveHalvingNsga2(PolicyContract):
    @pytest.fixture
    def policy(self):
        return SuccessiveHalving(master_seed=3, rungs=(1, 3, 9), eta=2, ranking=by_nsga2(("accuracy", "n_params")))


def test_successive_halving_promotes_the_best_third_rung_by_rung():
    """Rung 0 trains every new key; the best ceil(n / eta) by the rung's fitness continue from
    the rung's weights (the task names them), and each key's fitness is its last rung's."""
    from ga_nas.evolution import GeneticAlgorithm
    from ga_nas.runner.policies import Evaluations
    from ga_nas.testing.policy_contract import _CONFIG, _LAYOUT, RecordingTrainer, _Silent

    policy = SuccessiveHalving(1, rungs=(1, 3, 9), eta=3)
    ga = GeneticAlgorithm(_LAYOUT, _CONFIG, seed=1, reuse=policy.reuse)
    done = Evaluations()
    batch = ga.ask()
    scores = policy.evaluate(batch, done, RecordingTrainer(policy, done), progress=_Silent(), n_generations=1)
    n = len(batch.pending_keys)
    by_rung = {cap: [r for t, r in done.trainings.items() if t.endswith(f"~e{cap}")] for cap in (1, 3, 9)}
    assert [len(by_rung[c]) for c in (1, 3, 9)] == [n, math.ceil(n / 3), math.ceil(math.ceil(n / 3) / 3)]
    best_at_1 = sorted(by_rung[1], key=lambda r: -r.fitness)[: math.ceil(n / 3)]
    assert {r.key for r in by_rung[3]} == {r.key for r in best_at_1}
    fitness, _, fidelity = scores
    for key in batch.pending_keys:
        last = max((r for r in done.trainings.values() if r.key == key), key=lambda r: r.fidelity)
        assert fitness[key] == last.fitness and fidelity[key] == last.fidelity
    assert all(r.resume is None for r in done.trainings.values())  # the paused states leave once scored
    assert ga.tell(*scores).n_new_keys == n


def test_a_promotion_continues_the_journaled_state_or_trains_straight_without_one():
    """A promoted unit's task carries its rung's paused training; a rung record without one (a
    trainer that keeps no state) makes the next rung a straight training to its cap."""
    from ga_nas.evolution import GeneticAlgorithm
    from ga_nas.runner.policies import Evaluations
    from ga_nas.testing.policy_contract import _CONFIG, _LAYOUT, RecordingTrainer, _Silent

    for keeps_state in (True, False):
        policy = SuccessiveHalving(1, rungs=(1, 3, 9), eta=3)
        done = Evaluations()
        batch = GeneticAlgorithm(_LAYOUT, _CONFIG, seed=1, reuse=policy.reuse).ask()
        trainer = RecordingTrainer(policy, done)
        tasks = {}
        train = trainer.train

        def spy(todo, *, trainings, train=train, keeps_state=keeps_state, tasks=tasks, done=done):
            tasks.update(todo)
            ok = train(todo, trainings=trainings)
            if not keeps_state:
                for tid in todo:
                    done.trainings[tid] = replace(done.trainings[tid], resume=None)
            return ok

        trainer.train = spy
        policy.evaluate(batch, done, trainer, progress=_Silent(), n_generations=1)
        promoted = [tid for tid in tasks if not tid.endswith("~e1")]
        assert promoted
        for tid in promoted:
            unit, cap = tid.rsplit("~e", 1)
            before = {"3": "~e1", "9": "~e3"}[cap]
            assert tasks[tid].epochs == int(cap)
            assert tasks[tid].resume == ({"value": trainer.journal[trainer.trained.index(unit + before)].fitness}
                                         if keeps_state else None), tid


def test_the_config_chooses_successive_halving_with_its_rungs():
    chosen = policy_from_config(small_config(**{"fitness.fidelity": {"kind": "successive_halving", "min_epochs": 1,
                                                                     "eta": 3}, "seed": 5}))
    assert type(chosen) is SuccessiveHalving and chosen.rungs == (1, 3, 8) and chosen.eta == 3
    assert chosen.master_seed == 5 and chosen.reuse.cache and chosen.keeps_trainings
    off = policy_from_config(small_config(**{"fitness.fidelity": {"kind": "successive_halving", "min_epochs": 8},
                                             "fitness.cache": False}))
    assert off.rungs == (8,) and not off.reuse.cache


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


def test_a_complete_training_is_carried_up_the_rungs_without_training():
    """A rung-0 training that ended on its own rules (its record's fidelity is the full one) is
    not trained again; while it ranks among the best it climbs the rungs, and the GA is told the
    last rung it reached (a complete but poor one stays at its rung)."""
    from ga_nas.evolution import GeneticAlgorithm
    from ga_nas.runner.policies import Evaluations
    from ga_nas.testing.policy_contract import _CONFIG, _LAYOUT, RecordingTrainer, _Silent

    class Completing(RecordingTrainer):
        def train(self, tasks, *, trainings):
            ok = super().train(tasks, trainings=trainings)
            for tid in tasks:  # every second rung-0 training ends on its own: fidelity full, no weights
                record = self.done.trainings[tid]
                if tid.endswith("~e1") and int(record.fitness * 1000) % 2:
                    self.done.trainings[tid] = done.records[record.key] = replace(record, fidelity=9, resume=None)
            return ok

    policy = SuccessiveHalving(1, rungs=(1, 3, 9), eta=2)
    ga = GeneticAlgorithm(_LAYOUT, _CONFIG, seed=2, reuse=policy.reuse)
    done = Evaluations()
    trainer = Completing(policy, done)
    batch = ga.ask()
    _, _, level = policy.evaluate(batch, done, trainer, progress=_Silent(), n_generations=1)
    complete = {t.rsplit("~e", 1)[0] for t, r in done.trainings.items() if t.endswith("~e1") and r.fidelity == 9}
    assert complete and not any(t.rsplit("~e", 1)[0] in complete for t in trainer.trained if not t.endswith("~e1"))
    ranked = sorted((r for t, r in done.trainings.items() if t.endswith("~e1")), key=lambda r: -r.fitness)
    top = ranked[: math.ceil(len(ranked) / 2)]
    for record in ranked:
        if record.key in complete:
            assert (level[record.key] > 1) == any(record is t for t in top)
