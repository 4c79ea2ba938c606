"""The generation loop of a run: ask -> evaluate -> tell, one generation at a time::

    batch = ga.ask()                               # the generation's members
    evaluate the keys never seen before            # in worker processes, journaled one by one
    ga.tell(fitness of every pending key)
    write history.csv, generations.json, pareto.csv, a checkpoint

Each finished evaluation is appended to ``evaluations.jsonl`` at once (flushed, fsynced), and the
networks of the ``storage.keep_best`` best members are saved as they appear, before their journal
line (:mod:`ga_nas.runner.weights`). A stopped or killed run therefore resumes from its last
checkpoint, and the members of the interrupted generation that reached the journal are not
trained again: their records stand in for the evaluation. Every random draw derives from the
master seed, so the resumed run is identical to an uninterrupted one, whatever the number of
workers or the backend.

With ``fitness.cache: false`` every member of every generation is trained anew
(:meth:`Session._run_trainings`); a key's fitness in a generation is the best of its trainings
there, and its record the best training of the run.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterable
from typing import Any

from ga_nas.encoding import Architecture
from ga_nas.errors import GaNasError
from ga_nas.evolution import GeneticAlgorithm, evaluation_seed, training_seed
from ga_nas.fitness.evaluate import EvaluationTask, evaluate_member
from ga_nas.runner.identity import config_hash
from ga_nas.runner.pareto import write_run_pareto
from ga_nas.runner.pool import TaskOutcome
from ga_nas.runner.progress import Progress, RunSummary, Silent
from ga_nas.runner.setup import RunSetup
from ga_nas.runner.signals import StopFlag
from ga_nas.runner.weights import WeightStore
from ga_nas.storage import RunDirectory, atomic_write_json
from ga_nas.storage.history import GenerationRow, GenerationStats, write_history
from ga_nas.storage.records import (
    EvaluationRecord,
    FailureKind,
    RunStatus,
    keep_best_training,
    rank_key,
    training_rank_key,
)
from ga_nas.storage.run_info import RunState

#: The fitness and the accuracy of every key a generation's tell() needs.
_Scores = tuple[dict[str, float], dict[str, float]]


class Session:
    """One process's part of a run: from a fresh GA or a restored state to finished or stopped."""

    def __init__(
        self, setup: RunSetup, run_dir: RunDirectory, *, progress: Progress | None, stop: StopFlag | None = None,
    ) -> None:
        self.setup = setup
        self.config = setup.config
        self.rd = run_dir
        self.progress = progress or Silent()
        self.journal = run_dir.journal()
        self.checkpoints = run_dir.checkpoints(keep=self.config.storage.keep_checkpoints)
        self.records: dict[str, EvaluationRecord] = {}  # key -> record of every finished evaluation
        # fitness.cache: false: training id -> record of every training (a key's record above is
        # its best training); see member_trainings
        self.cache = self.config.fitness.cache
        self.trainings: dict[str, EvaluationRecord] = {}
        ga = self.config.ga
        self.weights = WeightStore(
            run_dir, keep=self.config.storage.keep_best, data_fingerprint=setup.data.fingerprint,
            objectives=tuple(ga.objectives) if ga.multiobjective else None,
        )
        self.populations: list[dict[str, Any]] = []
        self.stats: list[GenerationStats] = []
        self.stop = stop if stop is not None else StopFlag()
        self.ga: GeneticAlgorithm | None = None

    # -- setup --------------------------------------------------------------------------------
    def fresh(self) -> None:
        self.ga = GeneticAlgorithm(self.setup.layout, self.config.ga, seed=self.config.seed, cache=self.cache)

    def restore(self, state: RunState, journal: Iterable[EvaluationRecord]) -> int:
        """Restore a checkpoint's state; returns how many journaled records it adds."""
        self.ga = GeneticAlgorithm.from_state(self.setup.layout, self.config.ga, dict(state.ga))
        self.records = dict(state.records)
        self.weights.best_keys = list(state.best_keys)
        self.populations = [dict(p) for p in state.populations]
        self.stats = list(state.stats)
        self.trainings = dict(state.trainings or {})
        return self.absorb_journal(journal)

    def absorb_journal(self, journal: Iterable[EvaluationRecord]) -> int:
        added = 0
        for record in journal:
            if record.failure_kind is FailureKind.INFRASTRUCTURE:
                continue  # the worker died or ran out of time: not the member's fault, evaluate it again
            if not self.cache:
                if record.training is not None and record.training not in self.trainings:
                    self.trainings[record.training] = record
                    keep_best_training(self.records, record)
                    added += 1
                continue
            if record.key not in self.records:
                self.records[record.key] = record
                added += 1
        if added:
            self.weights.rank_from(self.records)
        return added

    # -- the loop -----------------------------------------------------------------------------
    def run(self, pool_factory: Callable[[], Any]) -> RunSummary:
        assert self.ga is not None
        ga = self.ga
        with contextlib.ExitStack() as stack:
            pools = _LazyPool(pool_factory, stack)
            while not ga.done and not self.stop.requested:
                started = time.perf_counter()
                batch = ga.ask()
                scores = self._evaluate_new_keys(batch, pools) if self.cache else self._run_trainings(batch, pools)
                if scores is None:
                    break  # asked to stop before the generation's evaluations were all done
                told = ga.tell(*scores)
                self._generation_done(batch, told, started)
        status = RunStatus.STOPPED if self.stop.requested and not ga.done else RunStatus.FINISHED
        return self.summary(status)

    def _evaluate_new_keys(self, batch: Any, pools: _LazyPool) -> _Scores | None:
        """Evaluate the pending keys never evaluated before; the fitness and accuracy of every
        pending key (``None``: asked to stop first)."""
        pending = batch.pending()
        # Keys evaluated before: in earlier generations (the GA's cache gives their fitness) or,
        # after a resume, in the journal of the interrupted generation.
        todo = {k: a for k, a in pending.items() if k not in self.records}
        self.progress.on_generation_start(batch.generation, self.config.ga.generations, len(todo))
        if todo:
            tasks = {key: self._task(key, arch, batch) for key, arch in todo.items()}
            failed: list[TaskOutcome] = []
            for outcome in pools.get().map(evaluate_member, tasks.items(), stop=lambda: self.stop.requested):
                if not outcome.ok and self.stop.requested:
                    continue  # possibly caused by the interrupt itself: evaluate again on resume
                if not outcome.ok:
                    failed.append(outcome)  # journaled when the generation's evaluations end
                    continue
                self.progress.on_evaluation(self._finish(outcome, tasks[outcome.task_id], batch.generation))
            _stop_if_all_failed(failed, len(todo), batch.generation, self.rd)
            for outcome in failed:
                self.progress.on_evaluation(self._finish(outcome, tasks[outcome.task_id], batch.generation))
        if self.stop.requested and any(k not in self.records for k in pending):
            return None
        return {k: self.records[k].fitness for k in pending}, {k: self.records[k].accuracy for k in pending}

    def _task(self, key: str, arch: Architecture, batch: Any, occurrence: int | None = None) -> EvaluationTask:
        genome = next(m.genome for m in batch.members if m.key == key)
        seed = (
            evaluation_seed(self.config.seed, key)
            if occurrence is None
            else training_seed(self.config.seed, key, batch.generation, occurrence)
        )
        return EvaluationTask(key=key, genome=genome.to_str(), architecture=arch.to_dict(), seed=seed,
                              generation=batch.generation)

    # -- fitness.cache: false -------------------------------------------------------------------
    @staticmethod
    def member_trainings(batch: Any) -> dict[str, tuple[str, Architecture, int]]:
        """Training id -> (key, architecture, occurrence) of every member of ``batch``: the
        ``j``-th member with a key (from 0) is trained as ``"<key>@<generation>#<j>"``."""
        seen: dict[str, int] = {}
        out: dict[str, tuple[str, Architecture, int]] = {}
        for m in batch.members:
            j = seen.get(m.key, 0)
            seen[m.key] = j + 1
            out[f"{m.key}@{batch.generation}#{j}"] = (m.key, m.architecture, j)
        return out

    def _run_trainings(self, batch: Any, pools: _LazyPool) -> _Scores | None:
        """Train every member of ``batch`` not trained yet (in the journal after a resume); each
        key's fitness is its best training's in this generation, and so is its accuracy (the
        objective of NSGA-II) (``None``: asked to stop before all were done)."""
        trainings = self.member_trainings(batch)
        todo = {t: v for t, v in trainings.items() if t not in self.trainings}
        self.progress.on_generation_start(batch.generation, self.config.ga.generations, len(todo))
        if todo:
            tasks = {t: self._task(key, arch, batch, occurrence=j) for t, (key, arch, j) in todo.items()}
            for outcome in pools.get().map(evaluate_member, tasks.items(), stop=lambda: self.stop.requested):
                if not outcome.ok and self.stop.requested:
                    continue
                record = self._finish(outcome, tasks[outcome.task_id], batch.generation, training=outcome.task_id)
                self.progress.on_evaluation(record)
        if self.stop.requested and any(t not in self.trainings for t in trainings):
            return None
        best: dict[str, EvaluationRecord] = {}
        for tid in trainings:
            keep_best_training(best, self.trainings[tid])
        return {k: r.fitness for k, r in best.items()}, {k: r.accuracy for k, r in best.items()}

    # -- one finished evaluation ---------------------------------------------------------------
    def _finish(
        self, outcome: TaskOutcome, task: EvaluationTask, generation: int, training: str | None = None
    ) -> EvaluationRecord:
        if outcome.ok:
            record, network = outcome.value.record, outcome.value.network
        else:
            record = EvaluationRecord.failed(
                key=task.key, genome=task.genome, generation=task.generation, seed=task.seed,
                architecture=task.architecture, n_params=Architecture.from_dict(task.architecture).n_params,
                reason=outcome.error or "failed",
            )
            network = None
        record = record.with_run(
            worker=outcome.worker, attempts=outcome.attempts, failures=outcome.failures,
            wall_time_s=outcome.time_s, generation=generation, training=training,
        )
        if training is not None:
            best_of_key = (
                task.key not in self.records or training_rank_key(record) < training_rank_key(self.records[task.key])
            )
            if network is not None and best_of_key and self.weights.wanted(record, self.records):
                self.weights.save(record, network, self.records)
            self.journal.append(record.to_json())  # every training is journaled
            self.trainings[training] = record
            keep_best_training(self.records, record)
            return record
        if network is not None and self.weights.wanted(record, self.records):
            self.weights.save(record, network, self.records)
        self.journal.append(record.to_json())  # after the weights: a journaled best member always has them
        self.records[task.key] = record
        return record

    # -- per generation -----------------------------------------------------------------------
    def _generation_done(self, batch: Any, told: Any, started: float) -> None:
        assert self.ga is not None
        members = []
        for m in self.ga.population:
            rec = self.records.get(m.key)
            members.append({
                "key": m.key, "genome": m.genome.to_str(), "origin": m.origin, "fitness": m.fitness,
                "architecture": m.architecture.to_dict(), "n_params": m.architecture.n_params,
                "accuracy": None if rec is None else rec.accuracy,
                "status": None if rec is None else rec.status.value,
            })
        self.populations.append({"generation": batch.generation, "members": members})
        ga_row = told.to_dict()
        # Only figures that do not depend on interruptions, so that a resumed run's history
        # equals the uninterrupted one's (time_s aside).
        if self.cache:
            new_keys = {m["key"] for m in members if (r := self.records.get(m["key"])) and r.generation == batch.generation}
            cache_hits = ga_row["n_requested"] - ga_row["n_new_keys"]
            failures = sum(not self.records[k].trained for k in new_keys)
            trainings = ga_row["n_new_keys"]
        else:
            done = [self.trainings[t] for t in self.member_trainings(batch)]
            cache_hits, failures, trainings = 0, sum(not r.trained for r in done), len(done)
        stats = GenerationStats(
            generation=batch.generation, cache_hits=cache_hits, failures=failures,
            time_s=round(time.perf_counter() - started, 3), trainings=trainings,
        )
        self.stats.append(stats)
        write_history(self.rd.history_path, self.history_rows())
        atomic_write_json(self.rd.generations_path, self.populations, indent=None)
        front = write_run_pareto(self.rd.pareto_path, self.records.values(), self.config.ga.objectives)
        if self.config.ga.multiobjective:
            self.weights.keep_only({*self.weights.best_keys, *(m.key for m in front)})
        self.checkpoints.save(self.ga.generation, self.state().to_json())
        self.progress.on_generation_end(GenerationRow.join(ga_row, stats))

    def history_rows(self) -> list[GenerationRow]:
        assert self.ga is not None
        return [GenerationRow.join(rec.to_dict(), stats) for rec, stats in zip(self.ga.history, self.stats, strict=True)]

    def state(self) -> RunState:
        assert self.ga is not None
        return RunState(
            ga=self.ga.state_dict(), records=dict(self.records), best_keys=tuple(self.weights.best_keys),
            populations=tuple(self.populations), stats=tuple(self.stats),
            trainings=None if self.cache else dict(self.trainings),
            config_hash=config_hash(self.config), data_fingerprint=self.setup.data.fingerprint,
        )

    def summary(self, status: RunStatus) -> RunSummary:
        assert self.ga is not None
        best = None
        if self.weights.best_keys:
            best = self.records[self.weights.best_keys[0]]
        elif self.records:  # no network kept (every evaluation failed or diverged)
            best = min(self.records.values(), key=rank_key)
        return RunSummary(
            run_dir=self.rd.path, status=status, stop_reason=self.ga.stop_reason, generations=self.ga.generation,
            evaluations=len(self.records), best=best, history=self.history_rows(),
        )


class _LazyPool:
    """The run's worker pool, started when the first evaluation needs it (not for a generation
    whose members are all cached) and closed when the loop ends."""

    def __init__(self, factory: Callable[[], Any], stack: contextlib.ExitStack) -> None:
        self._factory, self._stack, self._pool = factory, stack, None

    def get(self) -> Any:
        if self._pool is None:
            self._pool = self._stack.enter_context(self._factory())
        return self._pool


def _stop_if_all_failed(failed: list[TaskOutcome], n_tasks: int, generation: int, rd: RunDirectory) -> None:
    """Every evaluation of a generation failed for one reason: the cause is not the members."""
    if n_tasks < 2 or len(failed) != n_tasks:
        return
    reasons = {outcome.error for outcome in failed}
    if len(reasons) == 1:
        raise GaNasError(
            f"generation {generation}: all {n_tasks} evaluations failed with the same reason: {reasons.pop()}; "
            f"the run is stopped (none of them was journaled): fix the cause, then `ga-nas resume {rd.path}`"
        )
