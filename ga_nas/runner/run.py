"""A GA run from start to finish: ``start_run`` and ``resume_run``.

The loop is plainly ask -> evaluate -> tell, one generation at a time::

    batch = ga.ask()                               # the generation's members
    evaluate the keys never seen before            # in worker processes, journaled one by one
    ga.tell(fitness of every pending key)
    write history.csv, generations.json, a checkpoint

Each finished evaluation is appended to ``evaluations.jsonl`` at once (flushed, fsynced), and the
networks of the ``storage.keep_best`` best members are saved as they appear, before their journal
line. A stopped or killed run therefore resumes from its last checkpoint, and the members of the
interrupted generation that reached the journal are not trained again: their records stand in
for the evaluation. Every random draw derives from the master seed (the GA's per-generation
streams, and each member's training seed from the seed and its canonical key), so the resumed
run is identical to an uninterrupted one, whatever the number of workers or the backend.

Ctrl-C (SIGINT) or SIGTERM asks the run to stop: no further evaluation starts, the running ones
finish and are journaled, and the command prints how to resume. A second Ctrl-C aborts the
running evaluations at once.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Protocol

import yaml

from ga_nas import __version__
from ga_nas.config import validate
from ga_nas.config.run import RESUMABLE_CHANGES, RunConfig
from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.errors import CheckpointError, ConfigError
from ga_nas.evolution import GeneticAlgorithm, evaluation_seed, training_seed
from ga_nas.fitness.evaluate import EvaluationContext, EvaluationTask, evaluate_member, failed_record
from ga_nas.fitness.penalty import FitnessFunction
from ga_nas.runner.data import RunData, load_run_data
from ga_nas.runner.guards import cost_warnings
from ga_nas.runner.pareto import keep_weights, on_front, write_run_pareto
from ga_nas.runner.pool import DaskPool, InlinePool, LokyPool, TaskOutcome
from ga_nas.runner.preflight import preflight
from ga_nas.runner.reporting import load_data_reported, report_warnings
from ga_nas.storage import RunDirectory, atomic_write_json, atomic_write_text

CHECKPOINT_SCHEMA = "ga_nas.run.checkpoint/1"

HISTORY_COLUMNS = (
    "generation", "max_fitness", "mean_fitness", "min_fitness", "std_fitness", "best_key", "best_genome",
    "best_fitness_so_far", "unique_fraction", "mean_hamming", "n_members", "n_requested", "n_new_keys",
    "cache_hits", "failures", "trainings", "time_s",
)
#: History columns that measure the machine, not the search; left out of reproducibility checks.
TIMING_COLUMNS = ("time_s",)


# ---------------------------------------------------------------------------------------------
# progress reporting
# ---------------------------------------------------------------------------------------------
class Progress(Protocol):
    """What a run reports while it goes (the CLI draws a progress display from it)."""

    def on_generation_start(self, generation: int, n_generations: int, n_evaluations: int) -> None: ...

    def on_evaluation(self, record: Mapping[str, Any]) -> None: ...

    def on_generation_end(self, row: Mapping[str, Any]) -> None: ...

    def message(self, text: str) -> None: ...


class _Silent:
    def on_generation_start(self, generation: int, n_generations: int, n_evaluations: int) -> None:
        pass

    def on_evaluation(self, record: Mapping[str, Any]) -> None:
        pass

    def on_generation_end(self, row: Mapping[str, Any]) -> None:
        pass

    def message(self, text: str) -> None:
        pass


@dataclass(frozen=True)
class RunSummary:
    run_dir: Path
    status: str  # finished | stopped
    stop_reason: str | None
    generations: int
    evaluations: int
    best: dict[str, Any] | None
    history: list[dict[str, Any]] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# configuration identity
# ---------------------------------------------------------------------------------------------
def config_document(config: RunConfig) -> dict[str, Any]:
    return config.model_dump(mode="json", exclude_none=False)


def _without(doc: Mapping[str, Any], dotted: tuple[str, ...]) -> dict[str, Any]:
    out = json.loads(json.dumps(doc))
    for key in dotted:
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.get(part, {})
        if isinstance(node, dict):
            node.pop(parts[-1], None)
    return out


def config_hash(config: RunConfig) -> str:
    """SHA-256 of the configuration, leaving out what a resume may change."""
    doc = _without(config_document(config), RESUMABLE_CHANGES)
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out: list[str] = []
        for key in sorted(set(a) | set(b)):
            out += _differences(a.get(key), b.get(key), f"{prefix}{key}.")
        return out
    return [] if a == b else [prefix.rstrip(".")]


# ---------------------------------------------------------------------------------------------
# the run
# ---------------------------------------------------------------------------------------------
@dataclass
class _Stop:
    requested: bool = False


class _Session:
    def __init__(
        self,
        config: RunConfig,
        run_dir: RunDirectory,
        data: RunData,
        *,
        progress: Progress | None,
        trainer: Any = None,
        stop: _Stop | None = None,
    ) -> None:
        self.config = config
        self.rd = run_dir
        self.data = data
        self.progress = progress or _Silent()
        self.layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
        self.fitness = FitnessFunction.from_config(config.fitness, self.layout)
        self.context = EvaluationContext(
            data=data.training,
            trainer_config=config.trainer_config().model_dump(mode="json"),
            fitness=self.fitness,
            trainer=trainer,
        )
        self.journal = run_dir.journal()
        self.checkpoints = run_dir.checkpoints(keep=config.storage.keep_checkpoints)
        self.records: dict[str, dict[str, Any]] = {}  # key -> record of every finished evaluation
        # fitness.cache: false: training id -> record of every training (a key's record above is
        # its best training); see _member_trainings
        self.cache = config.fitness.cache
        self.trainings: dict[str, dict[str, Any]] = {}
        self.best_keys: list[str] = []  # keys whose networks are kept, best first
        self.populations: list[dict[str, Any]] = []
        self.stats: list[dict[str, Any]] = []
        self.stop = stop if stop is not None else _Stop()
        self.ga: GeneticAlgorithm | None = None

    # -- setup --------------------------------------------------------------------------------
    def fresh(self) -> None:
        self.ga = GeneticAlgorithm(self.layout, self.config.ga, seed=self.config.seed, cache=self.cache)

    def restore(self, payload: Mapping[str, Any], journal_records: list[dict[str, Any]]) -> int:
        """Restore the state of a checkpoint; returns how many journaled records it adds."""
        if payload.get("schema") != CHECKPOINT_SCHEMA:
            raise CheckpointError(f"checkpoint schema {payload.get('schema')!r}, expected {CHECKPOINT_SCHEMA!r}")
        self.ga = GeneticAlgorithm.from_state(self.layout, self.config.ga, payload["ga"])
        self.records = {k: dict(v) for k, v in payload["records"].items()}
        self.best_keys = list(payload["best_keys"])
        self.populations = list(payload["populations"])
        self.stats = list(payload["stats"])
        self.trainings = {k: dict(v) for k, v in (payload.get("trainings") or {}).items()}
        return self.absorb_journal(journal_records)

    def absorb_journal(self, journal_records: list[dict[str, Any]]) -> int:
        added = 0
        for record in journal_records:
            key = record.get("key")
            if record.get("status") == "failed" and record.get("failure_kind") == INFRASTRUCTURE:
                continue  # the worker died or ran out of time: not the member's fault, evaluate it again
            if not self.cache:
                tid = record.get("training")
                if (isinstance(key, str) and isinstance(tid, str) and tid not in self.trainings
                        and record.get("status") in ("ok", "diverged", "failed")):
                    self.trainings[tid] = record
                    self._keep_best_training(record)
                    added += 1
                continue
            if isinstance(key, str) and key not in self.records and record.get("status") in ("ok", "diverged", "failed"):
                self.records[key] = record
                added += 1
        if added:
            self._rank_best_from_records()
        return added

    # -- the loop -----------------------------------------------------------------------------
    def run(self, pool_factory: Callable[[], Any]) -> RunSummary:
        assert self.ga is not None
        ga = self.ga
        with contextlib.ExitStack() as stack:
            pool = None
            while not ga.done and not self.stop.requested:
                started = time.perf_counter()
                batch = ga.ask()
                if not self.cache:
                    holder = [pool]
                    self._run_trainings(batch, pool_factory, stack, holder)
                    pool = holder[0]
                    trainings = self._member_trainings(batch)
                    if self.stop.requested and any(t not in self.trainings for t in trainings):
                        break
                    fitness: dict[str, float] = {}
                    for tid, (key, _, _) in trainings.items():
                        fitness[key] = max(fitness.get(key, -math.inf), float(self.trainings[tid]["fitness"]))
                    record = ga.tell(fitness)
                    self._generation_done(batch, record, started)
                    continue
                pending = batch.pending()
                # Keys evaluated before: in earlier generations (the GA's cache gives their
                # fitness) or, after a resume, in the journal of the interrupted generation.
                todo = {k: a for k, a in pending.items() if k not in self.records}
                self.progress.on_generation_start(batch.generation, self.config.ga.generations, len(todo))
                if todo:
                    if pool is None:
                        pool = stack.enter_context(pool_factory())
                    tasks = {key: self._task(key, arch, batch) for key, arch in todo.items()}
                    failed: list[TaskOutcome] = []
                    for outcome in pool.map(evaluate_member, tasks.items(), stop=lambda: self.stop.requested):
                        if not outcome.ok and self.stop.requested:
                            continue  # possibly caused by the interrupt itself: evaluate again on resume
                        if not outcome.ok:
                            failed.append(outcome)  # journaled when the generation's evaluations end
                            continue
                        self.progress.on_evaluation(self._finish(outcome, tasks[outcome.task_id], batch.generation))
                    _stop_if_all_failed(failed, len(todo), batch.generation, self.rd.path)
                    for outcome in failed:
                        self.progress.on_evaluation(self._finish(outcome, tasks[outcome.task_id], batch.generation))
                if self.stop.requested and any(k not in self.records for k in pending):
                    break
                record = ga.tell(
                    {k: self.records[k]["fitness"] for k in pending},
                    {k: self.records[k]["accuracy"] for k in pending},
                )
                self._generation_done(batch, record, started)
        status = "stopped" if self.stop.requested and not ga.done else "finished"
        return self._summary(status)

    def _task(self, key: str, arch: Architecture, batch: Any, occurrence: int | None = None) -> EvaluationTask:
        genome = next(m.genome for m in batch.members if m.key == key)
        seed = (
            evaluation_seed(self.config.seed, key)
            if occurrence is None
            else training_seed(self.config.seed, key, batch.generation, occurrence)
        )
        return EvaluationTask(
            key=key,
            genome=genome.to_str(),
            architecture=arch.to_dict(),
            seed=seed,
            generation=batch.generation,
        )

    # -- fitness.cache: false -------------------------------------------------------------------
    @staticmethod
    def _member_trainings(batch: Any) -> dict[str, tuple[str, Architecture, int]]:
        """Training id -> (key, architecture, occurrence) of every member of ``batch``: the
        ``j``-th member with a key (from 0) is trained as ``"<key>@<generation>#<j>"``."""
        seen: dict[str, int] = {}
        out: dict[str, tuple[str, Architecture, int]] = {}
        for m in batch.members:
            j = seen.get(m.key, 0)
            seen[m.key] = j + 1
            out[f"{m.key}@{batch.generation}#{j}"] = (m.key, m.architecture, j)
        return out

    def _run_trainings(self, batch: Any, pool_factory: Callable[[], Any], stack: Any, holder: list[Any]) -> None:
        """Train every member of ``batch`` not trained yet (in the journal after a resume)."""
        trainings = self._member_trainings(batch)
        todo = {t: v for t, v in trainings.items() if t not in self.trainings}
        self.progress.on_generation_start(batch.generation, self.config.ga.generations, len(todo))
        if not todo:
            return
        if holder[0] is None:
            holder[0] = stack.enter_context(pool_factory())
        tasks = {t: self._task(key, arch, batch, occurrence=j) for t, (key, arch, j) in todo.items()}
        for outcome in holder[0].map(evaluate_member, tasks.items(), stop=lambda: self.stop.requested):
            if not outcome.ok and self.stop.requested:
                continue
            record = self._finish(outcome, tasks[outcome.task_id], batch.generation, training=outcome.task_id)
            self.progress.on_evaluation(record)

    def _keep_best_training(self, record: dict[str, Any]) -> bool:
        """Make ``record`` its key's record if it is the key's best training so far (ties: the
        smaller training id, so that the choice does not depend on the order trainings finish)."""
        key = record["key"]
        old = self.records.get(key)
        if old is not None and _training_rank(old) <= _training_rank(record):
            return False
        self.records[key] = record
        return True

    def _finish(
        self, outcome: TaskOutcome, task: EvaluationTask, generation: int, training: str | None = None
    ) -> dict[str, Any]:
        if outcome.ok:
            result = outcome.value
            record = dict(result.record)
            record["generation"] = generation
            network = result.network
        else:
            n_params = Architecture.from_dict(task.architecture).n_params
            record = failed_record(task, outcome.error or "failed", n_params=n_params)
            record["failure_kind"] = failure_kind(record["reason"])
            network = None
        record["worker"] = outcome.worker
        record["attempts"] = outcome.attempts
        record["failures"] = list(outcome.failures)
        record["wall_time_s"] = outcome.time_s
        if training is not None:
            record["training"] = training
            best_of_key = (
                task.key not in self.records or _training_rank(record) < _training_rank(self.records[task.key])
            )
            if network is not None and best_of_key and (self._enters_best(record) or self._keeps_front(record)):
                self._save_network(record, network)
            self.journal.append(record)  # every training is journaled
            self.trainings[training] = record
            self._keep_best_training(record)
            return record
        if network is not None and (self._enters_best(record) or self._keeps_front(record)):
            self._save_network(record, network)
        self.journal.append(record)  # after the weights: a journaled best member always has them
        self.records[task.key] = record
        return record

    # -- the best members' networks ----------------------------------------------------------
    @staticmethod
    def _rank(record: Mapping[str, Any]) -> tuple[float, str]:
        return (-float(record["fitness"]), str(record["key"]))

    def _enters_best(self, record: Mapping[str, Any]) -> bool:
        if record["status"] == "failed":
            return False
        keep = self.config.storage.keep_best
        if len(self.best_keys) < keep:
            return True
        worst = self.records[self.best_keys[-1]]
        return self._rank(record) < self._rank(worst)

    def _save_network(self, record: dict[str, Any], network: Any) -> None:
        from ga_nas.models import save_network

        slug = weights_slug(record["key"])
        extra = {
            "genome": record["genome"],
            "fitness": record["fitness"],
            "errors": record["errors"],
            "seed": record["seed"],
            "key": record["key"],
            "data_fingerprint": self.data.fingerprint,
        }
        # overwrite: a run killed between saving these weights and journaling the member
        # trains it again on resume, to the same weights
        save_network(network, self.rd.weights_path(slug), extra=extra, overwrite=True)
        keys = [*(k for k in self.best_keys if k != record["key"]), record["key"]]
        keys.sort(key=lambda k: self._rank(record if k == record["key"] else self.records[k]))
        self.best_keys = keys[: self.config.storage.keep_best]
        for dropped in keys[self.config.storage.keep_best :]:
            if not self._keeps_front(record if dropped == record["key"] else self.records[dropped]):
                _remove_tree(self.rd.weights_path(weights_slug(dropped)))

    def _keeps_front(self, record: Mapping[str, Any]) -> bool:
        """Multi-objective runs also keep the networks of their Pareto front (for ``--member pareto:K``)."""
        ga = self.config.ga
        return ga.multiobjective and on_front(record, self.records.values(), ga.objectives)

    def _rank_best_from_records(self) -> None:
        have = [k for k, r in self.records.items() if r["status"] != "failed" and self.rd.weights_path(weights_slug(k)).is_dir()]
        have.sort(key=lambda k: self._rank(self.records[k]))
        self.best_keys = have[: self.config.storage.keep_best]

    # -- per generation -----------------------------------------------------------------------
    def _generation_done(self, batch: Any, record: Any, started: float) -> None:
        assert self.ga is not None
        members = []
        for m in self.ga.population:
            rec = self.records.get(m.key, {})
            members.append({
                "key": m.key,
                "genome": m.genome.to_str(),
                "origin": m.origin,
                "fitness": m.fitness,
                "architecture": m.architecture.to_dict(),
                "n_params": m.architecture.n_params,
                "accuracy": rec.get("accuracy"),
                "status": rec.get("status"),
            })
        self.populations.append({"generation": batch.generation, "members": members})
        row = record.to_dict()
        # Only figures that do not depend on interruptions, so that a resumed run's history
        # equals the uninterrupted one's (time_s aside).
        new_keys = {m["key"] for m in members if self.records.get(m["key"], {}).get("generation") == batch.generation}
        stats = {
            "generation": batch.generation,
            "cache_hits": row["n_requested"] - row["n_new_keys"],
            "failures": sum(self.records[k]["status"] == "failed" for k in new_keys),
            "time_s": round(time.perf_counter() - started, 3),
            "trainings": row["n_new_keys"],
        }
        if not self.cache:
            done = [self.trainings[t] for t in self._member_trainings(batch)]
            stats["cache_hits"] = 0
            stats["failures"] = sum(r["status"] == "failed" for r in done)
            stats["trainings"] = len(done)
        self.stats.append(stats)
        self._write_history()
        atomic_write_json(self.rd.path / "generations.json", self.populations, indent=None)
        front = write_run_pareto(self.rd.path, self.records.values(), self.config.ga.objectives)
        if self.config.ga.multiobjective:
            keep_weights(self.rd, {*self.best_keys, *(m.key for m in front)}, weights_slug)
        self.checkpoints.save(self.ga.generation, self._payload())
        self.progress.on_generation_end({**row, **stats})

    def history_rows(self) -> list[dict[str, Any]]:
        assert self.ga is not None
        rows = []
        for rec, stats in zip(self.ga.history, self.stats, strict=True):
            d = {**rec.to_dict(), **stats}
            rows.append({c: d.get(c) for c in HISTORY_COLUMNS})
        return rows

    def _write_history(self) -> None:
        import csv
        import io

        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(HISTORY_COLUMNS), lineterminator="\n")
        writer.writeheader()
        for row in self.history_rows():
            writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
        atomic_write_text(self.rd.history_path, buf.getvalue())

    def _payload(self) -> dict[str, Any]:
        assert self.ga is not None
        return {
            "schema": CHECKPOINT_SCHEMA,
            "ga": self.ga.state_dict(),
            "records": self.records,
            "best_keys": self.best_keys,
            "populations": self.populations,
            "stats": self.stats,
            **({"trainings": self.trainings} if not self.cache else {}),
            "config_hash": config_hash(self.config),
            "data_fingerprint": self.data.fingerprint,
        }

    def _summary(self, status: str) -> RunSummary:
        assert self.ga is not None
        best = None
        if self.best_keys:
            best = self.records[self.best_keys[0]]
        elif self.records:
            best = min(self.records.values(), key=self._rank)
        return RunSummary(
            run_dir=self.rd.path,
            status=status,
            stop_reason=self.ga.stop_reason,
            generations=self.ga.generation,
            evaluations=len(self.records),
            best=best,
            history=self.history_rows(),
        )


#: ``failure_kind`` of a failed evaluation: the worker died or ran past its time limit (evaluated
#: again on resume), or the member's training raised (it stays failed).
INFRASTRUCTURE, MEMBER = "infrastructure", "member"


def failure_kind(reason: str) -> str:
    return INFRASTRUCTURE if reason.startswith(("worker process died", "ran past the time limit")) else MEMBER


def _stop_if_all_failed(failed: list[TaskOutcome], n_tasks: int, generation: int, run_dir: Path) -> None:
    """Every evaluation of a generation failed for one reason: the cause is not the members."""
    if n_tasks < 2 or len(failed) != n_tasks:
        return
    reasons = {outcome.error for outcome in failed}
    if len(reasons) == 1:
        from ga_nas.errors import GaNasError

        raise GaNasError(
            f"generation {generation}: all {n_tasks} evaluations failed with the same reason: {reasons.pop()}; "
            f"the run is stopped (none of them was journaled): fix the cause, then `ga-nas resume {run_dir}`"
        )


def _training_rank(record: Mapping[str, Any]) -> tuple[float, str]:
    """Best first: the higher fitness, then the smaller training id."""
    return (-float(record["fitness"]), str(record.get("training", "")))


def weights_slug(key: str) -> str:
    """The folder name (under ``weights/``) of a member's network."""
    return hashlib.sha256(key.encode()).hexdigest()[:20]


def _remove_tree(path: Path) -> None:
    import shutil

    shutil.rmtree(path, ignore_errors=True)


# ---------------------------------------------------------------------------------------------
# pools and signals
# ---------------------------------------------------------------------------------------------
def _pool_factory(config: RunConfig, context: EvaluationContext) -> Callable[[], Any]:
    runner = config.runner

    def make() -> Any:
        if runner.backend == "loky":
            return LokyPool(runner.workers, context, timeout_s=runner.eval_timeout_s, retries=runner.retries)
        if runner.backend == "dask":
            return DaskPool(
                context, address=runner.scheduler, n_workers=runner.workers,
                timeout_s=runner.eval_timeout_s, retries=runner.retries, dashboard_address=runner.dashboard,
            )
        return InlinePool(context, retries=runner.retries)

    return make


@contextlib.contextmanager
def _stop_on_signals(stop: _Stop, progress: Progress) -> Iterator[None]:
    """SIGINT/SIGTERM -> stop at the next safe point; a second SIGINT aborts at once.

    Installed before the data is loaded, so that a signal at any moment of a run is a stop
    request (a run asked to stop before its directory exists writes nothing: KeyboardInterrupt).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        if stop.requested and signum == signal.SIGINT:
            raise KeyboardInterrupt
        stop.requested = True
        progress.message(
            f"{signal.Signals(signum).name}: stopping after the running evaluations "
            "(press Ctrl-C again to abort them)"
        )

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


# ---------------------------------------------------------------------------------------------
# public entry points
# ---------------------------------------------------------------------------------------------
def _resolve_paths(config: RunConfig, base: Path) -> RunConfig:
    """Make the data path (and a generated dataset's .tir path) absolute, so the run directory's
    config means the same thing from any working folder."""
    data = config.data
    update: dict[str, Any] = {}
    if data.path is not None and not data.path.is_absolute():
        update["path"] = (Path.cwd() / data.path).resolve()
    spec = data.generate
    if spec is not None:
        def absolute(ref: str) -> str:
            return ref if ref.startswith("builtin:") or Path(ref).is_absolute() else str((base / ref).resolve())

        tyre = getattr(spec, "tyre", None)
        tir = getattr(tyre, "tir", None)
        if isinstance(tir, str) and absolute(tir) != tir:
            spec = spec.model_copy(update={"tyre": tyre.model_copy(update={"tir": absolute(tir)})})
        vehicle = getattr(spec, "vehicle", None)
        if isinstance(vehicle, str) and absolute(vehicle) != vehicle:
            spec = spec.model_copy(update={"vehicle": absolute(vehicle)})
        if spec is not data.generate:
            update["generate"] = spec
    if not update:
        return config
    return config.model_copy(update={"data": data.model_copy(update=update)})


def default_run_dir(config: RunConfig, root: Path = Path("runs")) -> Path:
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    path = root / f"{config.name}-{stamp}"
    n = 1
    while path.exists():
        n += 1
        path = root / f"{config.name}-{stamp}-{n}"
    return path


def start_run(
    config: RunConfig,
    run_dir: str | Path | None = None,
    *,
    config_path: str | Path | None = None,
    progress: Progress | None = None,
    trainer: Any = None,
    handle_signals: bool = True,
) -> RunSummary:
    """Start a new run of ``config`` in ``run_dir`` (default ``runs/<name>-<time>``)."""
    stop = _Stop()
    signals = _stop_on_signals(stop, progress or _Silent()) if handle_signals else contextlib.nullcontext()
    with signals:
        return _start_run(config, run_dir, config_path=config_path, progress=progress, trainer=trainer, stop=stop)


def _start_run(
    config: RunConfig, run_dir: str | Path | None, *, config_path: str | Path | None, progress: Progress | None,
    trainer: Any, stop: _Stop,
) -> RunSummary:
    base = Path(config_path).parent if config_path else Path.cwd()
    config = _resolve_paths(config, base)
    # Everything that can be wrong with the inputs is found before the run directory exists.
    shown = progress or _Silent()
    data = load_data_reported(shown, config.data, lambda: load_run_data(config.data, seed=config.seed, config_dir=base))
    layout = GenomeLayout.from_config(config.encoding, config.data.inputs, config.data.outputs)
    report_warnings(shown, cost_warnings(config, layout, data.n_rows["train"]))
    rd = RunDirectory(run_dir if run_dir is not None else default_run_dir(config))
    doc = config_document(config)
    info = {
        "name": config.name,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "config_hash": config_hash(config),
        "config": doc,
        "data_fingerprint": data.fingerprint,
        "data_source": data.source,
        "data_rows": data.n_rows,
        "data_utilisation": data.utilisation,
        "genome_length": layout.length,
        "versions": _versions(),
        "status": "running",
    }
    preflight(config, data, rd.path)
    if stop.requested:
        raise KeyboardInterrupt  # asked to stop before anything was written
    rd.create(yaml.safe_dump(doc, sort_keys=False), info)
    session = _Session(config, rd, data, progress=progress, trainer=trainer, stop=stop)
    session.fresh()
    return _drive(session, rd, handle_signals=False)


def load_run_config(run_dir: str | Path) -> RunConfig:
    rd = RunDirectory(run_dir)
    info = rd.read_info()
    if not rd.config_path.is_file():
        raise CheckpointError(f"{rd.config_path}: missing; the run directory is incomplete")
    try:
        doc = yaml.safe_load(rd.config_path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise CheckpointError(f"{rd.config_path}: not valid YAML ({exc})") from None
    config = validate(RunConfig, doc, str(rd.config_path))
    saved = info.get("config")
    if isinstance(saved, dict):
        changed = [
            k for k in _differences(_without(saved, RESUMABLE_CHANGES), _without(config_document(config), RESUMABLE_CHANGES))
        ]
        if changed:
            raise ConfigError(
                f"{rd.config_path}: {', '.join(changed)} changed since the run started; a resume may change only "
                f"{', '.join(RESUMABLE_CHANGES)}"
            )
    return config


def resume_run(
    run_dir: str | Path,
    *,
    generations: int | None = None,
    workers: int | None = None,
    backend: str | None = None,
    scheduler: str | None = None,
    set_values: Mapping[str, Any] | None = None,
    progress: Progress | None = None,
    trainer: Any = None,
    handle_signals: bool = True,
    break_lock: bool = False,
) -> RunSummary:
    """Continue the run in ``run_dir`` from its last complete checkpoint.

    A finished run is left as it is (unless ``generations`` asks for more); ``generations``
    below those done is refused. ``break_lock``: take over a run lock written on another host.

    Only ``ga.generations``, ``runner.workers``, ``runner.backend`` and ``runner.scheduler`` may
    change (``set_values`` takes dotted keys); anything else, or changed data, is refused.
    """
    stop = _Stop()
    signals = _stop_on_signals(stop, progress or _Silent()) if handle_signals else contextlib.nullcontext()
    with signals:
        return _resume_run(
            run_dir, generations=generations, workers=workers, backend=backend, scheduler=scheduler,
            set_values=set_values, progress=progress, trainer=trainer, stop=stop, break_lock=break_lock,
        )


def _generations_done(rd: RunDirectory) -> int:
    """Generations finished, by the newest checkpoint that verifies (read only)."""
    checkpoint, _ = rd.checkpoints().latest()
    return checkpoint.generation if checkpoint is not None else 0


def _finished_summary(rd: RunDirectory, info: Mapping[str, Any]) -> RunSummary:
    return RunSummary(
        run_dir=rd.path, status="finished", stop_reason=info.get("stop_reason"),
        generations=int(info.get("generations") or 0), evaluations=int(info.get("evaluations") or 0),
        best=info.get("best"),
    )


def _resume_run(
    run_dir: str | Path, *, generations: int | None, workers: int | None, backend: str | None,
    scheduler: str | None, set_values: Mapping[str, Any] | None, progress: Progress | None, trainer: Any,
    stop: _Stop, break_lock: bool = False,
) -> RunSummary:
    rd = RunDirectory(run_dir)
    info = rd.read_info()
    config = load_run_config(rd.path)
    done = _generations_done(rd)
    if generations is not None and generations < done:
        raise ConfigError(
            f"resume --generations {generations}: {rd.path} has {done} generation(s) done; "
            f"give at least {done} (or leave --generations out)"
        )
    changes: dict[str, Any] = dict(set_values or {})
    if generations is not None:
        changes["ga.generations"] = generations
    if workers is not None:
        changes["runner.workers"] = workers
    if backend is not None:
        changes["runner.backend"] = backend
    if scheduler is not None:
        changes["runner.scheduler"] = scheduler
    refused = sorted(k for k in changes if k not in RESUMABLE_CHANGES)
    if refused:
        raise ConfigError(
            f"resume: {', '.join(refused)} cannot change when a run is resumed; only "
            f"{', '.join(RESUMABLE_CHANGES)} may"
        )
    if info.get("status") == "finished" and changes.get("ga.generations", config.ga.generations) == config.ga.generations:
        return _finished_summary(rd, info)  # nothing to do: change nothing, not even run.json
    if changes:
        doc = config_document(config)
        for dotted, value in changes.items():
            section, key = dotted.split(".")
            doc[section][key] = value
        config = validate(RunConfig, doc, "resume")
    if info.get("config_hash") != config_hash(config):
        raise ConfigError(f"{rd.run_json}: the configuration differs from the one the run was started with")
    data = load_data_reported(progress or _Silent(), config.data,
                              lambda: load_run_data(config.data, seed=config.seed, config_dir=rd.path))
    if data.fingerprint != info.get("data_fingerprint"):
        raise ConfigError(
            f"{data.source}: the data changed since the run started (fingerprint {data.fingerprint[:12]}..., "
            f"the run has {str(info.get('data_fingerprint'))[:12]}...); a run resumes only on the same data"
        )
    preflight(config, data, rd.path)
    lock = rd.lock()
    # held from here to the end of the run (released by _drive)
    lock.acquire(break_lock=break_lock, on_break=(progress or _Silent()).message)
    try:
        session = _Session(config, rd, data, progress=progress, trainer=trainer, stop=stop)
        checkpoint, problems = rd.checkpoints(keep=config.storage.keep_checkpoints).latest()
        for problem in problems:
            # kept under another name: the resumed run writes a new file of the same generation
            moved = rd.checkpoints().quarantine(problem.path)
            session.progress.message(f"warning: {problem}; moved aside to {moved.name}")
        # with every checkpoint damaged (or none written yet) the run starts at generation 0 and
        # the journal provides the evaluations already made
        removed = rd.journal().repair_torn_tail()
        if removed:
            session.progress.message(f"{rd.journal_path.name}: dropped a record cut short ({removed} bytes)")
        for problem in rd.journal().quarantine():
            session.progress.message(f"warning: {problem}; moved to {rd.journal_path.name}.damaged")
        journal = rd.journal().records()
        if checkpoint is not None:
            if checkpoint.payload.get("config_hash") != config_hash(config):
                raise CheckpointError(f"{checkpoint.path}: written for another configuration")
            if checkpoint.payload.get("data_fingerprint") != data.fingerprint:
                raise CheckpointError(f"{checkpoint.path}: written for other data")
            added = session.restore(checkpoint.payload, journal)
            where = f"generation {checkpoint.generation} ({checkpoint.path.name})"
        else:
            session.fresh()
            added = session.absorb_journal(journal)
            where = "generation 0 (no checkpoint yet)"
        session.progress.message(
            f"resuming {rd.path} at {where}; {added} evaluation(s) of the interrupted generation are in the journal"
        )
    except BaseException:
        lock.release()
        raise
    return _drive(session, rd, handle_signals=False, update_config=changes, lock=lock)


def _drive(
    session: _Session,
    rd: RunDirectory,
    *,
    handle_signals: bool,
    update_config: Mapping[str, Any] | None = None,
    lock: Any = None,
) -> RunSummary:
    if lock is None:
        lock = rd.lock()
        lock.acquire()
    with lock:
        if update_config:
            info = rd.read_info()
            info["config"] = config_document(session.config)
            rd.write_info(info)
            atomic_write_text(rd.config_path, yaml.safe_dump(config_document(session.config), sort_keys=False))
        rd.update_info(status="running", pid=os.getpid())
        signals = _stop_on_signals(session.stop, session.progress) if handle_signals else contextlib.nullcontext()
        try:
            with signals:
                summary = session.run(_pool_factory(session.config, session.context))
        except BaseException:
            with contextlib.suppress(OSError):  # a full disk: readers go by the lock, not this word
                rd.update_info(status="interrupted", pid=None)
            raise
        rd.update_info(
            status=summary.status,
            stop_reason=summary.stop_reason,
            finished=datetime.now(UTC).isoformat(timespec="seconds") if summary.status == "finished" else None,
            pid=None,
            generations=summary.generations,
            evaluations=summary.evaluations,
            best=_best_brief(summary.best),
        )
    return summary


def _best_brief(record: Mapping[str, Any] | None) -> dict[str, Any] | None:
    if record is None:
        return None
    return {k: record.get(k) for k in ("key", "genome", "fitness", "accuracy", "n_params", "errors", "generation")}


def _versions() -> dict[str, str]:
    # DEAP's version from its distribution metadata: only evolution imports DEAP (import contracts)
    from importlib.metadata import version

    import numpy
    import torch

    return {"ga_nas": __version__, "torch": torch.__version__, "deap": version("deap"), "numpy": numpy.__version__}
