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

What a generation trains is the run's evaluation policy (:mod:`ga_nas.runner.policies`:
each new key once, or with ``fitness.cache: false`` every member anew); the files written after
each generation are :class:`~ga_nas.runner.run_files.RunFiles`'.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from ga_nas.encoding import Architecture
from ga_nas.errors import GaNasError
from ga_nas.evolution import Batch, EpochBudget, GeneticAlgorithm
from ga_nas.fitness.evaluate import EvaluationTask, evaluate_member
from ga_nas.runner.fidelity import policy_from_config
from ga_nas.runner.policies import EvaluationPolicy, Evaluations
from ga_nas.runner.progress import Progress, RunSummary, Silent
from ga_nas.runner.run_files import RunFiles
from ga_nas.runner.setup import RunSetup
from ga_nas.runner.signals import StopFlag
from ga_nas.runner.slots import TaskOutcome
from ga_nas.runner.weights import WeightStore
from ga_nas.storage import RunDirectory
from ga_nas.storage.history import GenerationRow, GenerationStats
from ga_nas.storage.identity import config_hash
from ga_nas.storage.populations import Population, PopulationMember
from ga_nas.storage.records import EvaluationRecord, RunStatus, rank_key
from ga_nas.storage.run_info import RunState


class Session:
    """One process's part of a run: from a fresh GA or a restored state to finished or stopped."""

    def __init__(
        self, setup: RunSetup, run_dir: RunDirectory, *, progress: Progress | None, stop: StopFlag | None = None,
        policy: EvaluationPolicy | None = None,
    ) -> None:
        self.setup = setup
        self.config = setup.config
        self.rd = run_dir
        self.progress = progress or Silent()
        self.journal = run_dir.journal()
        self.policy = policy if policy is not None else policy_from_config(self.config)
        self.done = Evaluations()
        ga = self.config.ga
        self.weights = WeightStore(
            run_dir, keep=self.config.storage.keep_best, data_fingerprint=setup.data.fingerprint,
            objectives=tuple(ga.objectives) if ga.multiobjective else None,
        )
        self.files = RunFiles(run_dir, objectives=ga.objectives, keep_checkpoints=self.config.storage.keep_checkpoints)
        self.populations: list[Population] = []
        self.stats: list[GenerationStats] = []
        self.stop = stop if stop is not None else StopFlag()
        self.ga: GeneticAlgorithm | None = None
        max_epochs = self.config.ga.stop.max_epochs
        self.budget = EpochBudget(max_epochs) if max_epochs is not None else None

    @property
    def records(self) -> dict[str, EvaluationRecord]:
        """Key -> record of every evaluated network (with ``fitness.cache`` off, its best training)."""
        return self.done.records

    @property
    def trainings(self) -> dict[str, EvaluationRecord]:
        """Training id -> record of every training, where the policy keeps them."""
        return self.done.trainings

    # -- setup --------------------------------------------------------------------------------
    def fresh(self) -> None:
        self.ga = GeneticAlgorithm(self.setup.layout, self.config.ga, seed=self.config.seed, reuse=self.policy.reuse)

    def restore(self, state: RunState, journal: Iterable[EvaluationRecord]) -> int:
        """Restore a checkpoint's state; returns how many journaled records it adds."""
        self.ga = GeneticAlgorithm.from_state(self.setup.layout, self.config.ga, dict(state.ga))
        self.done = Evaluations(records=dict(state.records), trainings=dict(state.trainings or {}))
        self.weights.best_keys = list(state.best_keys)
        self.populations = [Population.from_json(p, where="the checkpoint") for p in state.populations]
        self.stats = list(state.stats)
        self._stop_at_budget()  # a run that had reached its epoch budget stays finished
        return self.absorb_journal(journal)

    def absorb_journal(self, journal: Iterable[EvaluationRecord]) -> int:
        added = sum(self.policy.absorb(record, self.done) for record in journal)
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
                scores = self.policy.evaluate(batch, self.done, _Round(self, batch, pools), progress=self.progress,
                                              n_generations=self.config.ga.generations)
                if scores is None:
                    break  # asked to stop before the generation's evaluations were all done
                told = ga.tell(*scores)
                self._generation_done(batch, told, started)
        status = RunStatus.STOPPED if self.stop.requested and not ga.done else RunStatus.FINISHED
        return self.summary(status)

    # -- one finished evaluation ---------------------------------------------------------------
    def finish(self, outcome: TaskOutcome, task: EvaluationTask, generation: int, training: str | None) -> EvaluationRecord:
        """Journal a finished task (its network saved first, if kept) and enter its record."""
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
        if network is not None and self.policy.may_keep_network(record, self.done) and self.weights.wanted(
                record, self.records):
            self.weights.save(record, network, self.records)
        self.journal.append(record.to_json())  # after the weights: a journaled best member always has them
        self.policy.keep(record, self.done)
        return record

    # -- per generation -----------------------------------------------------------------------
    def _generation_done(self, batch: Batch, told: Any, started: float) -> None:
        assert self.ga is not None
        members = []
        for m in self.ga.population:
            rec = self.records.get(m.key)
            members.append(PopulationMember(
                key=m.key, genome=m.genome.to_str(), origin=m.origin, fitness=m.fitness,
                architecture=m.architecture, n_params=m.architecture.n_params,
                accuracy=None if rec is None else rec.accuracy, status=None if rec is None else rec.status.value,
            ))
        self.populations.append(Population(batch.generation, tuple(members)))
        ga_row = told.to_dict()
        counts = self.policy.counts(batch, ga_row, self.done)
        stats = GenerationStats(
            generation=batch.generation, cache_hits=counts.cache_hits, failures=counts.failures,
            time_s=round(time.perf_counter() - started, 3), trainings=counts.trainings,
            epochs=counts.epochs, cpu_time_s=counts.cpu_time_s,
        )
        self.stats.append(stats)
        self._stop_at_budget()
        front = self.files.tables(self.history_rows(), self.populations, self.records.values())
        if self.config.ga.multiobjective:
            self.weights.keep_only({*self.weights.best_keys, *(m.key for m in front)})
        self.files.checkpoint(self.ga.generation, self.state())
        self.progress.on_generation_end(GenerationRow.join(ga_row, stats))

    def _stop_at_budget(self) -> None:
        """End the run when the epochs trained so far reach ``ga.stop.max_epochs`` (the rule of
        :class:`~ga_nas.evolution.EpochBudget`; a run already ended keeps its reason)."""
        assert self.ga is not None
        reason = self.budget.reason(self.stats) if self.budget is not None else None
        if reason is not None and not self.ga.done:
            self.ga.stop(reason)

    def history_rows(self) -> list[GenerationRow]:
        assert self.ga is not None
        return [GenerationRow.join(rec.to_dict(), stats) for rec, stats in zip(self.ga.history, self.stats, strict=True)]

    def state(self) -> RunState:
        assert self.ga is not None
        return RunState(
            ga=self.ga.state_dict(), records=dict(self.records), best_keys=tuple(self.weights.best_keys),
            populations=tuple(p.to_json() for p in self.populations), stats=tuple(self.stats),
            trainings=dict(self.trainings) if self.policy.keeps_trainings else None,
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


class _Round:
    """A generation's trainings on the session's pool (the :class:`~ga_nas.runner.policies.Trainer`
    the policy trains through): failures are journaled when the round's trainings end, after the
    check that not all of them failed for one reason."""

    def __init__(self, session: Session, batch: Batch, pools: _LazyPool) -> None:
        self.session, self.batch, self.pools = session, batch, pools

    def train(self, tasks: Mapping[str, EvaluationTask], *, trainings: bool) -> bool:
        session, stop = self.session, self.session.stop
        if tasks:
            failed: list[TaskOutcome] = []
            for outcome in self.pools.get().map(evaluate_member, tasks.items(), stop=lambda: stop.requested):
                if not outcome.ok and stop.requested:
                    continue  # possibly caused by the interrupt itself: evaluate again on resume
                if not outcome.ok:
                    failed.append(outcome)  # journaled when the round's evaluations end
                    continue
                self._finish(outcome, tasks[outcome.task_id], trainings)
            _stop_if_all_failed(failed, len(tasks), self.batch.generation, session.rd)
            for outcome in failed:
                self._finish(outcome, tasks[outcome.task_id], trainings)
        return not stop.requested

    def _finish(self, outcome: TaskOutcome, task: EvaluationTask, trainings: bool) -> None:
        record = self.session.finish(outcome, task, self.batch.generation, outcome.task_id if trainings else None)
        self.session.progress.on_evaluation(record)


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
