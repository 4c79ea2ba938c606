"""Multi-fidelity evaluation: synchronous successive halving within each generation
(``fitness.fidelity: {kind: successive_halving, min_epochs, eta}``; issue 22).

The generation's new trainings (with ``fitness.cache`` on, each new key once; off, every member,
as :class:`~ga_nas.runner.policies.TrainEveryMember`) are its *units*. Each rung ``r`` has an
epoch cap ``c_r = min_epochs * eta**r`` counted from the start of a unit's training, the last
being ``training.epochs``
(:meth:`~ga_nas.config.ga.SuccessiveHalvingFidelity.rungs`):

1. rung 0 trains every unit to ``c_0`` epochs, from the seeded initial weights of its restarts
   (the seed of the full evaluation, so the same networks start from the same weights);
2. of the ``n`` units that reached rung ``r``, the best ``ceil(n / eta)`` (by the fitness at that
   rung; under NSGA-II by non-domination rank and crowding distance on the objectives) are
   promoted: each continues its training where rung ``r`` paused it, to ``c_{r+1}`` epochs
   (:class:`~ga_nas.fitness.evaluate.EvaluationTask`'s ``resume``: every restart's weights,
   optimiser state and stopping bookkeeping), so its record at every cap is bit for bit the one
   of a straight training to that cap; a unit
   whose training ended on its own stopping rules before the cap is complete (a full training
   gives the same bits: the record's ``fidelity`` is the full one) and is not trained again,
   is carried up the rungs without training while it ranks among the best (its fitness at every
   higher cap is the one it has);
3. a unit's fitness is the one of the last rung it reached, and its *level* is that rung's cap:
   the GA is told the level as the member's fidelity and compares members at equal level only,
   the higher level first (:mod:`ga_nas.evolution.survival`). The record's ``fidelity`` says
   what its fitness is worth: the cap, or ``training.epochs`` where the fitness is a full
   training's (the last rung, or a complete training); the run's ranking, its winner and its
   front hold those (:func:`~ga_nas.storage.records.rank_key`), so the winner is a fully
   trained network.

Every rung's training is journaled as ``<unit>~e<cap>`` with the training to continue from, so a
run killed between (or within) rungs resumes where it was and equals an uninterrupted one; the
rung's ranking is computed in the main process from the journaled records only, so the number of
workers and the backend change nothing. The paused trainings leave the records once the generation is told
(the checkpoint keeps the figures). A unit is ranked and promoted only within its own generation:
with ``fitness.cache`` on, a network met again later keeps the fitness and fidelity it reached.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from typing import Any

from ga_nas.encoding import Architecture
from ga_nas.evolution import Batch, evaluation_seed, training_seed
from ga_nas.evolution.multiobjective import Nsga2, objective_vector
from ga_nas.evolution.reuse import ByKey, EveryMember, FitnessReuse
from ga_nas.fitness.evaluate import EvaluationTask
from ga_nas.runner.policies import (
    Counts,
    EvaluateNewKeys,
    EvaluationPolicy,
    Evaluations,
    KeepsEveryTraining,
    Scores,
    Trainer,
    TrainEveryMember,
    compute_of,
)
from ga_nas.storage.records import EvaluationRecord

#: Orders a rung's records best first (the promotion's ranking).
Ranking = Callable[[Sequence[EvaluationRecord]], list[EvaluationRecord]]


def by_fitness(records: Sequence[EvaluationRecord]) -> list[EvaluationRecord]:
    """Best first: the higher fitness, then the smaller training id."""
    return sorted(records, key=lambda r: (-r.fitness, str(r.training)))


def by_nsga2(objectives: Sequence[str]) -> Ranking:
    """Best first by NSGA-II's survivor order (rank, then crowding distance) on ``objectives``."""
    nsga2 = Nsga2(objectives)

    def rank(records: Sequence[EvaluationRecord]) -> list[EvaluationRecord]:
        ordered = sorted(records, key=lambda r: str(r.training))
        vectors = [objective_vector(r.architecture, r.accuracy, objectives) for r in ordered]
        return [ordered[i] for i in nsga2.survivors(vectors, len(ordered))]

    return rank


def rung_id(unit: str, cap: int) -> str:
    """The training id of ``unit``'s training to the epoch cap ``cap``."""
    return f"{unit}~e{cap}"


class SuccessiveHalving(KeepsEveryTraining):
    """``fitness.fidelity: {kind: successive_halving}`` (see the module docstring)."""

    def __init__(self, master_seed: int, rungs: Sequence[int] = (1,), eta: int = 3, *, cache: bool = True,
                 ranking: Ranking = by_fitness) -> None:
        super().__init__(master_seed)
        if eta < 2 or not rungs or list(rungs) != sorted(set(rungs)) or rungs[0] < 1:
            raise ValueError(f"successive halving needs eta >= 2 and rising epoch caps >= 1, got {eta}, {list(rungs)}")
        self.rungs, self.eta, self.cache, self.ranking = tuple(int(c) for c in rungs), int(eta), bool(cache), ranking
        self.reuse: FitnessReuse = ByKey() if cache else EveryMember()  # type: ignore[misc]

    @property
    def full(self) -> int:
        return self.rungs[-1]

    def fresh(self) -> SuccessiveHalving:
        return SuccessiveHalving(self.master_seed, self.rungs, self.eta, cache=self.cache, ranking=self.ranking)

    # -- the units of a generation ------------------------------------------------------------
    def units(self, batch: Batch, done: Evaluations) -> dict[str, tuple[str, Architecture, int]]:
        """Unit id -> (key, architecture, seed) of what ``batch`` trains."""
        if self.cache:
            return {key: (key, arch, evaluation_seed(self.master_seed, key))
                    for key, arch in batch.pending().items()
                    if key not in done.records or done.records[key].generation == batch.generation}
        return {tid: (key, arch, training_seed(self.master_seed, key, batch.generation, j))
                for tid, (key, arch, j) in TrainEveryMember.member_trainings(batch).items()}

    def _rung_task(self, batch: Batch, unit: tuple[str, Architecture, int], r: int,
                   previous: EvaluationRecord | None) -> EvaluationTask:
        key, arch, seed = unit
        task = replace(self._task(batch, key, arch, seed), epochs=self.rungs[r])
        # a promotion continues the paused training; a trainer that cannot pause one (no state)
        # trains the unit straight to the new cap, which gives the same result
        return task if previous is None or previous.resume is None else replace(task, resume=previous.resume)

    def promotable(self, record: EvaluationRecord) -> bool:
        """Whether a rung's record can continue: trained and not complete."""
        return record.ok and (record.fidelity or self.full) < self.full

    # -- the policy -----------------------------------------------------------------------------
    def evaluate(self, batch: Batch, done: Evaluations, trainer: Trainer, *, progress: Any,
                 n_generations: int) -> Scores | None:
        units = self.units(batch, done)
        progress.on_generation_start(batch.generation, n_generations, len(units))
        alive = list(units)
        final: dict[str, EvaluationRecord] = {}  # each unit's last training
        level: dict[str, int] = {}  # each unit's last rung (its fidelity for the GA)
        for r, cap in enumerate(self.rungs):
            # a complete unit (its training ended on its own rules) is carried up without training
            todo = [u for u in alive if u not in final or self.promotable(final[u])]
            tasks = {rung_id(u, cap): self._rung_task(batch, units[u], r, final.get(u))
                     for u in todo if rung_id(u, cap) not in done.trainings}
            if not trainer.train(tasks, trainings=True) and any(rung_id(u, cap) not in done.trainings for u in todo):
                return None
            final.update({u: done.trainings[rung_id(u, cap)] for u in todo})
            level.update(dict.fromkeys(alive, cap))
            if r == len(self.rungs) - 1:
                break
            best = self.ranking([final[u] for u in alive])[: math.ceil(len(alive) / self.eta)]
            promoted = {id(rec) for rec in best if rec.ok}
            alive = [u for u in alive if id(final[u]) in promoted]
        return self._scores(batch, done, units, final, level)

    def _scores(self, batch: Batch, done: Evaluations, units: Mapping[str, tuple[str, Architecture, int]],
                final: Mapping[str, EvaluationRecord], level: Mapping[str, int]) -> Scores:
        """Per key: the fitness of its best unit (the highest rung first), and that rung."""
        best: dict[str, tuple[int, EvaluationRecord]] = {}
        for u in sorted(final, key=lambda u: (-level[u], -final[u].fitness, u)):
            best.setdefault(units[u][0], (level[u], final[u]))
        self._forget_weights(done, batch.generation)
        return ({k: r.fitness for k, (_, r) in best.items()}, {k: r.accuracy for k, (_, r) in best.items()},
                {k: float(cap) for k, (cap, _) in best.items()})

    @staticmethod
    def _forget_weights(done: Evaluations, generation: int) -> None:
        """The generation is scored: its records need their paused trainings no more (the journal
        keeps them)."""
        for tid, record in list(done.trainings.items()):
            if record.generation == generation and record.resume is not None:
                done.trainings[tid] = light = replace(record, resume=None)
                if done.records.get(record.key) is record:
                    done.records[record.key] = light

    def counts(self, batch: Batch, ga_row: Mapping[str, Any], done: Evaluations) -> Counts:
        trained = sorted((r for r in done.trainings.values() if r.generation == batch.generation),
                         key=lambda r: str(r.training))
        units: dict[str, EvaluationRecord] = {}
        for record in trained:  # each unit's last rung
            unit = str(record.training).rsplit("~e", 1)[0]
            if unit not in units or (record.fidelity or 0) >= (units[unit].fidelity or 0):
                units[unit] = record
        hits = ga_row["n_requested"] - ga_row["n_new_keys"] if self.cache else 0
        return Counts(cache_hits=hits, failures=sum(not r.trained for r in units.values()), trainings=len(units),
                      **compute_of(trained))


def policy_from_config(config: Any) -> EvaluationPolicy:
    """The evaluation policy of a run configuration (``fitness.fidelity``, ``fitness.cache``),
    seeded with the run's master seed (here, beside the policy that builds on the other two)."""
    if config.fitness.fidelity.kind == "successive_halving":
        return fidelity_policy(config)
    return (EvaluateNewKeys if config.fitness.cache else TrainEveryMember)(config.seed)


def fidelity_policy(config: Any) -> SuccessiveHalving:
    """The successive-halving policy of a run configuration whose ``fitness.fidelity`` asks for it."""
    fidelity = config.fitness.fidelity
    ga = config.ga
    ranking = by_nsga2(tuple(ga.objectives)) if ga.multiobjective else by_fitness
    return SuccessiveHalving(config.seed, fidelity.rungs(int(config.training.epochs)), fidelity.eta,
                             cache=bool(config.fitness.cache), ranking=ranking)


__all__ = ["Ranking", "SuccessiveHalving", "by_fitness", "by_nsga2", "fidelity_policy", "policy_from_config", "rung_id"]
