"""The evaluation policy of a run: what a generation trains, and how its trainings become the
fitness the GA is told (``fitness.cache`` chooses between the two here; ``fitness.fidelity:
successive_halving`` the third, :mod:`ga_nas.runner.fidelity`, where
:func:`~ga_nas.runner.fidelity.policy_from_config` chooses among all three).

A policy works on the run's :class:`Evaluations` (every key's record, and every training where
the policy keeps them) and trains through a :class:`Trainer` round (the session's: worker pool,
journal, kept networks and progress). The session never asks which policy it has.

- :class:`EvaluateNewKeys` (``fitness.cache: true``, the default): a network is trained once in
  a run, with :func:`~ga_nas.evolution.evaluation_seed` of its key; a key seen before (in an
  earlier generation, or in the journal of an interrupted one) is not trained again.
- :class:`TrainEveryMember` (``fitness.cache: false``; thesis Sec. 4.3.6, "each network in the
  population of each generation has to be trained"): every member of every generation is
  trained anew, as ``"<key>@<generation>#<j>"`` (the ``j``-th member with that key) with
  :func:`~ga_nas.evolution.training_seed`; a key's fitness in a generation is its best training
  there, its record the best training of the run.

Contract (``ga_nas.testing.policy_contract``): the scores cover every pending key of the batch;
a policy trains nothing twice (a training in :class:`Evaluations` is not trained again, so a
resumed generation trains only what its journal lacks); the counts do not depend on
interruptions (a resumed run's history equals the uninterrupted one's).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

from ga_nas.encoding import Architecture
from ga_nas.evolution import Batch, evaluation_seed, training_seed
from ga_nas.evolution.reuse import ByKey, EveryMember, FitnessReuse
from ga_nas.fitness.evaluate import EvaluationTask
from ga_nas.storage.records import EvaluationRecord, FailureKind, keep_best_training, training_rank_key

#: The fitness and the accuracy of every key a generation's tell() needs (and, from a
#: multi-fidelity policy, the fidelity each was taken at).
Scores = tuple[dict[str, float], dict[str, float]] | tuple[dict[str, float], dict[str, float], dict[str, float]]


@dataclass
class Evaluations:
    """The run's evaluations: ``records`` (key -> its record: its evaluation, or its best
    training) and ``trainings`` (training id -> record, for a policy that keeps them)."""

    records: dict[str, EvaluationRecord] = field(default_factory=dict)
    trainings: dict[str, EvaluationRecord] = field(default_factory=dict)


class Trainer(Protocol):
    """A round of trainings (the session's): runs the tasks on the worker pool, saves the networks
    worth keeping (:meth:`EvaluationPolicy.may_keep_network`), journals each finished one (with
    its task id as its ``training`` id where ``trainings``), enters it with
    :meth:`EvaluationPolicy.keep`, and reports progress. Returns ``False`` if asked to stop before
    every task finished."""

    def train(self, tasks: Mapping[str, EvaluationTask], *, trainings: bool) -> bool: ...


@dataclass(frozen=True)
class Counts:
    """A generation's figures that do not depend on interruptions (history.csv); ``epochs`` and
    ``cpu_time_s``: the compute of its trainings (:func:`compute_of`; CPU seconds measure the
    machine)."""

    cache_hits: int
    failures: int
    trainings: int
    epochs: int = 0
    cpu_time_s: float = 0.0


def compute_of(trained: list[EvaluationRecord]) -> dict[str, Any]:
    """The epochs and CPU seconds of the trainings ``trained`` together (a record that did not
    record them counts none)."""
    return {"epochs": sum(r.epochs_spent or 0 for r in trained),
            "cpu_time_s": round(sum(r.cpu_time_s or 0.0 for r in trained), 6)}


class EvaluationPolicy(ABC):
    """See the module docstring."""

    #: The GA's side: whether a told fitness stays the network's (:mod:`ga_nas.evolution.reuse`).
    reuse: ClassVar[FitnessReuse]
    #: Whether the checkpoint keeps every training (``RunState.trainings``).
    keeps_trainings: ClassVar[bool] = False

    def __init__(self, master_seed: int) -> None:
        self.master_seed = master_seed

    def fresh(self) -> EvaluationPolicy:
        """A new policy with the same settings (what a resumed process builds)."""
        return type(self)(self.master_seed)

    @abstractmethod
    def absorb(self, record: EvaluationRecord, done: Evaluations) -> bool:
        """Take a journaled record into ``done`` (a resume); whether it added an evaluation."""

    @abstractmethod
    def evaluate(self, batch: Batch, done: Evaluations, trainer: Trainer, *, progress: Any,
                 n_generations: int) -> Scores | None:
        """Train what ``batch`` needs; the scores of every pending key (``None``: asked to stop first)."""

    def may_keep_network(self, record: EvaluationRecord, done: Evaluations) -> bool:
        """Whether a finished training's network may be kept as its key's (asked before ``keep``)."""
        return True

    @abstractmethod
    def keep(self, record: EvaluationRecord, done: Evaluations) -> None:
        """Enter a finished (journaled) training's record into ``done``."""

    @abstractmethod
    def counts(self, batch: Batch, ga_row: Mapping[str, Any], done: Evaluations) -> Counts:
        """The generation's counts for history.csv."""

    def _task(self, batch: Batch, key: str, architecture: Architecture, seed: int) -> EvaluationTask:
        genome = next(m.genome for m in batch.members if m.key == key)
        return EvaluationTask(key=key, genome=genome.to_str(), architecture=architecture.to_dict(), seed=seed,
                              generation=batch.generation)


class EvaluateNewKeys(EvaluationPolicy):
    """``fitness.cache: true`` (see the module docstring)."""

    reuse: ClassVar[FitnessReuse] = ByKey()

    def absorb(self, record: EvaluationRecord, done: Evaluations) -> bool:
        if record.failure_kind is FailureKind.INFRASTRUCTURE or record.key in done.records:
            return False  # a worker that died or ran out of time: not the member's fault, evaluate again
        done.records[record.key] = record
        return True

    def evaluate(self, batch: Batch, done: Evaluations, trainer: Trainer, *, progress: Any,
                 n_generations: int) -> Scores | None:
        pending = batch.pending()
        # keys evaluated before: in earlier generations (the GA's cache gives their fitness) or,
        # after a resume, in the journal of the interrupted generation
        todo = {key: arch for key, arch in pending.items() if key not in done.records}
        progress.on_generation_start(batch.generation, n_generations, len(todo))
        tasks = {key: self._task(batch, key, arch, evaluation_seed(self.master_seed, key)) for key, arch in todo.items()}
        if not trainer.train(tasks, trainings=False) and any(k not in done.records for k in pending):
            return None
        return {k: done.records[k].fitness for k in pending}, {k: done.records[k].accuracy for k in pending}

    def keep(self, record: EvaluationRecord, done: Evaluations) -> None:
        done.records[record.key] = record

    def counts(self, batch: Batch, ga_row: Mapping[str, Any], done: Evaluations) -> Counts:
        keys = {m.key for m in batch.members}
        new = [k for k in sorted(keys) if (r := done.records.get(k)) is not None and r.generation == batch.generation]
        return Counts(cache_hits=ga_row["n_requested"] - ga_row["n_new_keys"],
                      failures=sum(not done.records[k].trained for k in new), trainings=ga_row["n_new_keys"],
                      **compute_of([done.records[k] for k in new]))


class KeepsEveryTraining(EvaluationPolicy):
    """The bookkeeping of a policy that journals every training by its id (``fitness.cache:
    false``, and the rungs of ``fitness.fidelity``): each training is kept, a key's record is its
    best training (:func:`~ga_nas.storage.records.keep_best_training`), and its network is kept
    while it is the key's best so far."""

    keeps_trainings: ClassVar[bool] = True

    def absorb(self, record: EvaluationRecord, done: Evaluations) -> bool:
        if record.failure_kind is FailureKind.INFRASTRUCTURE:
            return False
        if record.training is None or record.training in done.trainings:
            return False
        done.trainings[record.training] = record
        keep_best_training(done.records, record)
        return True

    def may_keep_network(self, record: EvaluationRecord, done: Evaluations) -> bool:
        old = done.records.get(record.key)
        return old is None or training_rank_key(record) < training_rank_key(old)  # the key's best so far

    def keep(self, record: EvaluationRecord, done: Evaluations) -> None:
        done.trainings[str(record.training)] = record
        keep_best_training(done.records, record)


class TrainEveryMember(KeepsEveryTraining):
    """``fitness.cache: false`` (see the module docstring)."""

    reuse: ClassVar[FitnessReuse] = EveryMember()

    @staticmethod
    def member_trainings(batch: Batch) -> dict[str, tuple[str, Architecture, int]]:
        """Training id -> (key, architecture, occurrence) of every member of ``batch``: the
        ``j``-th member with a key (from 0) is trained as ``"<key>@<generation>#<j>"``."""
        seen: dict[str, int] = {}
        out: dict[str, tuple[str, Architecture, int]] = {}
        for m in batch.members:
            j = seen.get(m.key, 0)
            seen[m.key] = j + 1
            out[f"{m.key}@{batch.generation}#{j}"] = (m.key, m.architecture, j)
        return out

    def evaluate(self, batch: Batch, done: Evaluations, trainer: Trainer, *, progress: Any,
                 n_generations: int) -> Scores | None:
        trainings = self.member_trainings(batch)
        todo = {t: v for t, v in trainings.items() if t not in done.trainings}
        progress.on_generation_start(batch.generation, n_generations, len(todo))
        tasks = {t: self._task(batch, key, arch, training_seed(self.master_seed, key, batch.generation, j))
                 for t, (key, arch, j) in todo.items()}
        if not trainer.train(tasks, trainings=True) and any(t not in done.trainings for t in trainings):
            return None
        best: dict[str, EvaluationRecord] = {}
        for tid in trainings:
            keep_best_training(best, done.trainings[tid])
        return {k: r.fitness for k, r in best.items()}, {k: r.accuracy for k, r in best.items()}

    def counts(self, batch: Batch, ga_row: Mapping[str, Any], done: Evaluations) -> Counts:
        trained = [done.trainings[t] for t in self.member_trainings(batch)]
        return Counts(cache_hits=0, failures=sum(not r.trained for r in trained), trainings=len(trained),
                      **compute_of(trained))


__all__ = ["Counts", "compute_of", "EvaluateNewKeys", "EvaluationPolicy", "Evaluations", "KeepsEveryTraining", "Scores", "TrainEveryMember", "Trainer"]
