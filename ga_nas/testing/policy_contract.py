"""The contract every evaluation policy (:mod:`ga_nas.runner.policies`) keeps, as a pytest suite a
new policy joins by a fixture (as Optuna's sampler tests)::

    from ga_nas.testing.policy_contract import PolicyContract

    class TestMyPolicy(PolicyContract):
        @pytest.fixture
        def policy(self):
            return MyPolicy(master_seed=3)

On three generations of a small GA (members repeated within and across generations, elites
included), with a stand-in trainer whose fitness is a function of the task's seed:

- the scores cover every pending key of each batch, and the GA accepts them;
- nothing is trained twice: evaluating a batch again after its trainings are in the
  :class:`~ga_nas.runner.policies.Evaluations` trains nothing, and a "resume" that absorbs the
  journaled records trains nothing already journaled and gives the same scores;
- the same seeds give the same scores, and the counts do not depend on the resume.
"""

from __future__ import annotations

import hashlib
from typing import Any

import pytest

from ga_nas.config.ga import GaConfig
from ga_nas.encoding import GenomeLayout
from ga_nas.evolution import GeneticAlgorithm
from ga_nas.runner.policies import EvaluationPolicy, Evaluations
from ga_nas.storage.records import EvalStatus, EvaluationRecord

_LAYOUT = GenomeLayout(("Fy", "Mz", "Fz"), ("alpha", "mu"), hidden=[(1, 3), (0, 1)])
_CONFIG = GaConfig(population=8, generations=3, elitism=2, immigrants=0.0, selection={"kind": "tournament", "size": 2},
                   mutation={"bit_prob": 0.02})


class _Silent:
    def __getattr__(self, name: str) -> Any:
        return lambda *a, **k: None


class RecordingTrainer:
    """Trains by formula: fitness and accuracy from the task's seed (so they depend on what the
    policy chose to train); journals every record it makes."""

    def __init__(self, policy: EvaluationPolicy, done: Evaluations) -> None:
        self.policy, self.done = policy, done
        self.trained: list[str] = []
        self.journal: list[EvaluationRecord] = []

    def train(self, tasks, *, trainings: bool) -> bool:
        for task_id, task in tasks.items():
            what = f"{task.seed}" if task.epochs is None else f"{task.seed}/{task.epochs}/{task.resume}"
            value = int.from_bytes(hashlib.sha256(what.encode()).digest()[:4], "little") / 2**32
            rung = {} if task.epochs is None else {  # a multi-fidelity rung: its cap, and a state to continue
                "fidelity": task.epochs, "resume": {"value": value}, "epochs": task.epochs}
            record = EvaluationRecord(
                key=task.key, genome=task.genome, generation=task.generation, seed=task.seed,
                architecture=task.architecture, n_params=1, status=EvalStatus.OK, fitness=value, accuracy=value,
                training=task_id if trainings else None, **rung,
            )
            self.policy.may_keep_network(record, self.done)
            self.policy.keep(record, self.done)
            self.trained.append(task_id)
            self.journal.append(record)
        return True


class PolicyContract:
    """Subclasses provide the ``policy`` fixture (a fresh policy per test)."""

    @pytest.fixture
    def policy(self) -> EvaluationPolicy:  # pragma: no cover - a subclass provides it
        raise NotImplementedError("a PolicyContract subclass must define the policy fixture")

    def _run(self, policy: EvaluationPolicy, generations: int = 3) -> tuple[list[Any], Evaluations, RecordingTrainer]:
        ga = GeneticAlgorithm(_LAYOUT, _CONFIG, seed=policy.master_seed, reuse=policy.reuse)
        done = Evaluations()
        trainer = RecordingTrainer(policy, done)
        told = []
        for _ in range(generations):
            batch = ga.ask()
            scores = policy.evaluate(batch, done, trainer, progress=_Silent(), n_generations=generations)
            assert scores is not None
            fitness, accuracy = scores[0], scores[1]
            assert set(batch.pending_keys) <= set(fitness) and set(batch.pending_keys) <= set(accuracy)
            row = ga.tell(*scores)
            told.append((batch, scores, policy.counts(batch, row.to_dict(), done)))
            # the same batch again: everything it needs is done, nothing is trained
            before = len(trainer.trained)
            assert policy.evaluate(batch, done, trainer, progress=_Silent(), n_generations=generations) == scores
            assert len(trainer.trained) == before
        return told, done, trainer

    def test_scores_cover_the_pending_keys_and_nothing_is_trained_twice(self, policy: EvaluationPolicy) -> None:
        told, done, trainer = self._run(policy)
        assert len(trainer.trained) == len(set(trainer.trained))
        assert all(r.key in done.records for r in trainer.journal)

    def test_a_resume_from_the_journal_trains_only_what_it_lacks(self, policy: EvaluationPolicy) -> None:
        told, done, trainer = self._run(policy)
        batch, scores, counts = told[-1]
        # an interrupted last generation: the journal holds its first half only
        fresh = policy.fresh()
        restored = Evaluations()
        last = [r for r in trainer.journal if r.generation == batch.generation]
        earlier = [r for r in trainer.journal if r.generation < batch.generation]
        for record in [*earlier, *last[: len(last) // 2]]:
            fresh.absorb(record, restored)
        again = RecordingTrainer(fresh, restored)
        resumed = fresh.evaluate(batch, restored, again, progress=_Silent(), n_generations=3)
        assert resumed == scores
        assert len(again.trained) == len(last) - len(last) // 2
        fake_row = {"n_requested": sum(m.origin != "elite" for m in batch.members), "n_new_keys": len(batch.pending_keys)}
        assert fresh.counts(batch, fake_row, restored) == policy.counts(batch, fake_row, done)

    def test_the_same_seed_gives_the_same_scores(self, policy: EvaluationPolicy) -> None:
        first, _, _ = self._run(policy)
        second, _, _ = self._run(policy.fresh())
        assert [s for _, s, _ in first] == [s for _, s, _ in second]


__all__ = ["PolicyContract", "RecordingTrainer"]
