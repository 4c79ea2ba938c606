"""The run's central noun: the typed evaluation record, its status words and its ranking.

An :class:`EvaluationRecord` is what one training of one member produced: its identity (key,
genome, architecture, seed, generation), its outcome (status, fitness, accuracy, the errors of
every split) and, once the runner has it, how it ran (worker, attempts, wall time). It is frozen,
and its JSON form (:meth:`EvaluationRecord.to_json`) is the line of ``evaluations.jsonl`` and the
value of a checkpoint's ``records``, byte for byte what the runner wrote before the record had a
type, so every journal written so far still loads (:meth:`EvaluationRecord.from_json`).

Its ``architecture`` is the :class:`~ga_nas.encoding.Architecture` (the JSON form holds
``Architecture.to_dict()``). Scripts that read the files read plain JSON; the package reads the
records through this type only.

One ranking for the whole package: :func:`rank_key` (the higher fitness first, ties by the
smaller key) orders members, :func:`training_rank_key` (ties by the smaller training id) orders
the trainings of one key when ``fitness.cache`` is off. The runner, ``ga-nas status``, the report
and the export all rank with these two.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, fields, replace
from enum import StrEnum
from functools import cached_property
from typing import Any, Protocol

from ga_nas.encoding import Architecture
from ga_nas.errors import CheckpointError, GaNasError
from ga_nas.storage.journal import CHECKSUM_FIELD, schema_problem

#: Version of the record layout; written as ``record_version`` only from version 2 on (a record
#: without it is version 1, the layout of every journal written so far).
RECORD_VERSION = 1
READABLE_RECORD_VERSIONS = (1,)


class EvalStatus(StrEnum):
    """How an evaluation ended: ``ok``; ``diverged`` (trained, but NaN or inf); ``failed``
    (the evaluation itself raised, or its worker died or ran past its time limit)."""

    OK = "ok"
    DIVERGED = "diverged"
    FAILED = "failed"


#: Statuses of a trained network (``failed``: no network).
TRAINED = (EvalStatus.OK, EvalStatus.DIVERGED)


class FailureKind(StrEnum):
    """Why a failed evaluation failed: its worker (evaluated again on resume) or its member."""

    INFRASTRUCTURE = "infrastructure"
    MEMBER = "member"

    @classmethod
    def of(cls, reason: str) -> FailureKind:
        infrastructure = reason.startswith(("worker process died", "ran past the time limit"))
        return cls.INFRASTRUCTURE if infrastructure else cls.MEMBER


class RunStatus(StrEnum):
    """The one vocabulary of a run's state.

    ``run.json`` holds what the writing process last said (running, finished, stopped,
    interrupted); :meth:`observed` turns it into what is true now: a run whose ``run.json`` says
    running while no process holds its lock was killed (or crashed) and is ``interrupted``.
    """

    RUNNING = "running"
    FINISHED = "finished"
    STOPPED = "stopped"
    INTERRUPTED = "interrupted"

    @classmethod
    def observed(cls, written: RunStatus | str | None, *, live: bool) -> RunStatus:
        """The state of a run whose ``run.json`` says ``written`` (the status or its word) and
        whose lock is ``live``."""
        if live:
            return cls.RUNNING
        try:
            status = cls(written) if written is not None else None
        except ValueError:
            status = None
        if status is None or status is cls.RUNNING:
            return cls.INTERRUPTED  # never written, an unknown word, or the writer did not finish it
        return status

    @property
    def resumable(self) -> bool:
        """A run in this state continues with ``ga-nas resume``."""
        return self in (RunStatus.STOPPED, RunStatus.INTERRUPTED)

    @property
    def state(self) -> str:
        """What can be done with the run: ``running``, ``finished`` or ``resumable``."""
        return "resumable" if self.resumable else self.value


_CORE = (
    "key", "genome", "generation", "seed", "architecture", "n_params", "status", "reason", "fitness",
    "accuracy", "nrmse", "errors", "epochs", "stop_reason", "train_time_s", "time_s",
)
#: Fields written only when set (the compute a training spent, issue 22, then what the runner adds
#: after the worker's evaluation): a record written before a field existed reads it as ``None``
#: and writes it back as it was (without it).
_OPTIONAL = ("epochs_spent", "cpu_time_s", "fidelity", "resume", "failure_kind", "worker", "attempts",
             "failures", "wall_time_s", "training")

#: Fields that say where and how long a training ran (they measure the machine), not what it is:
#: left out when two runs' records are compared.
HOW_FIELDS = ("worker", "wall_time_s", "time_s", "train_time_s", "cpu_time_s")


@dataclass(frozen=True, eq=False)
class EvaluationRecord:
    """One evaluation of one member (see the module docstring).

    Attributes:
        key: the member's canonical key (its network).
        genome: the bitstring it was decoded from.
        generation: the generation the evaluation was made in.
        seed: its training seed.
        architecture: the network (:class:`~ga_nas.encoding.Architecture`).
        n_params: trainable parameters.
        status: how the evaluation ended.
        reason: why it is not ``ok`` (``None`` when it is).
        fitness: Eq. 4.14 on the validation split (0 when not ``ok``).
        accuracy: the accuracy term of Eq. 4.14 (0 when not ``ok``).
        nrmse: normalised validation RMSE per output (``None`` when failed).
        errors: RMSE per split and output (``{"train": {...}, "val": {...}, "test": {...}}``).
        epochs: epochs trained (the best restart's).
        stop_reason: why training stopped.
        train_time_s, time_s: training and evaluation time in the worker [s].
        epochs_spent: the epochs the training ran, all its restarts together (its compute;
            ``None`` in records written before it was recorded, and for a failed evaluation).
        cpu_time_s: CPU seconds the worker process spent in the training (all its threads;
            ``None`` where not recorded).
        fidelity: the epochs the fitness was taken at, under a multi-fidelity evaluation
            (``fitness.fidelity``; :func:`fidelity_of`): the rung's epoch cap, or the full
            ``training.epochs`` when the training reached them or ended on its own stopping rules
            before the cap; ``None`` (the default evaluation): a full training.
        resume: of a multi-fidelity training below the full fidelity, the paused training a
            promotion continues from (the JSON form of :class:`ga_nas.training.resume.TrainingState`:
            every restart's weights, optimiser state and stopping bookkeeping; journaled, so a run
            killed between rungs resumes from it; dropped from the checkpoint once the generation
            is told).
        failure_kind: of a failed evaluation (:class:`FailureKind`).
        worker, attempts, failures, wall_time_s: how it ran (set by the runner).
        training: the training id ``key@generation#j`` when ``fitness.cache`` is off.
        extra: fields this version does not know (kept, written back unchanged).
    """

    key: str
    genome: str
    generation: int
    seed: int
    architecture: Architecture
    n_params: int
    status: EvalStatus
    fitness: float
    accuracy: float
    reason: str | None = None
    nrmse: Mapping[str, float] | None = None
    errors: Mapping[str, Any] = field(default_factory=lambda: {"train": None, "val": None, "test": None})
    epochs: int = 0
    stop_reason: str | None = None
    train_time_s: float = 0.0
    time_s: float = 0.0
    epochs_spent: int | None = None
    cpu_time_s: float | None = None
    fidelity: int | None = None
    resume: Mapping[str, Any] | None = None
    failure_kind: FailureKind | None = None
    worker: str | None = None
    attempts: int | None = None
    failures: tuple[str, ...] | None = None
    wall_time_s: float | None = None
    training: str | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    # -- construction ----------------------------------------------------------------------
    def __post_init__(self) -> None:
        if not isinstance(self.architecture, Architecture):
            object.__setattr__(self, "architecture", Architecture.from_dict(dict(self.architecture)))

    @classmethod
    def failed(
        cls, *, key: str, genome: str, generation: int, seed: int, architecture: Architecture | Mapping[str, Any],
        n_params: int, reason: str,
    ) -> EvaluationRecord:
        """The record of a member whose evaluation failed every attempt: fitness 0."""
        return cls(
            key=key, genome=genome, generation=generation, seed=seed, architecture=_architecture(architecture),
            n_params=n_params, status=EvalStatus.FAILED, reason=reason, fitness=0.0, accuracy=0.0,
            failure_kind=FailureKind.of(reason),
        )

    def with_run(self, *, worker: str, attempts: int, failures: Iterable[str], wall_time_s: float,
                 generation: int | None = None, training: str | None = None) -> EvaluationRecord:
        """This record with how the runner ran it."""
        return replace(
            self, worker=worker, attempts=attempts, failures=tuple(failures), wall_time_s=wall_time_s,
            generation=self.generation if generation is None else generation,
            training=training if training is not None else self.training,
        )

    # -- JSON --------------------------------------------------------------------------------
    @cached_property
    def _json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {}
        for name in _CORE:
            value = getattr(self, name)
            doc[name] = _plain(value)
        for name in _OPTIONAL:
            value = getattr(self, name)
            if value is not None:
                doc[name] = _plain(value)
        for name, value in self.extra.items():
            doc.setdefault(name, value)
        return doc

    def to_json(self) -> dict[str, Any]:
        """The record as plain JSON data (a fresh dict; the journal line and checkpoint form)."""
        return _copy(self._json)

    @classmethod
    def from_json(cls, doc: Mapping[str, Any], *, where: str = "record") -> EvaluationRecord:
        """The record of a journal line or checkpoint entry; :class:`CheckpointError` naming
        ``where`` and the field if it is not one. A ``sha256`` field (the journal's checksum)
        is dropped; fields this version does not know are kept in :attr:`extra`."""
        if isinstance(doc, EvaluationRecord):
            return doc
        problem = schema_problem(dict(doc) if isinstance(doc, Mapping) else doc)
        if problem is not None:
            raise CheckpointError(f"{where} {problem}")
        version = doc.get("record_version", 1)
        if version not in READABLE_RECORD_VERSIONS:
            raise CheckpointError(
                f"{where} has record_version {version!r}; this version of ga-nas reads "
                f"{', '.join(map(str, READABLE_RECORD_VERSIONS))} (upgrade ga-nas)"
            )
        known = set(_CORE) | set(_OPTIONAL)
        kwargs: dict[str, Any] = {name: doc[name] for name in _CORE if name in doc}
        kwargs.update({name: doc[name] for name in _OPTIONAL if doc.get(name) is not None})
        kwargs["status"] = EvalStatus(doc["status"])
        try:
            kwargs["architecture"] = _architecture(doc["architecture"])
        except (GaNasError, TypeError, ValueError, KeyError) as exc:
            raise CheckpointError(f"{where} has an invalid architecture ({exc})") from None
        if "failure_kind" in kwargs:
            try:
                kwargs["failure_kind"] = FailureKind(kwargs["failure_kind"])
            except ValueError:
                raise CheckpointError(
                    f"{where} has failure_kind = {kwargs['failure_kind']!r}; expected one of "
                    f"{', '.join(k.value for k in FailureKind)}"
                ) from None
        if "failures" in kwargs:
            kwargs["failures"] = tuple(kwargs["failures"])
        if "resume" in kwargs and not isinstance(kwargs["resume"], Mapping):
            raise CheckpointError(f"{where} has resume = {kwargs['resume']!r:.60}; expected a training state mapping")
        for name in ("fidelity",):
            if name in kwargs and (isinstance(kwargs[name], bool) or not isinstance(kwargs[name], int)
                                   or kwargs[name] < 0):
                raise CheckpointError(f"{where} has {name} = {kwargs[name]!r}; expected an integer >= 0")
        kwargs["extra"] = {
            k: v for k, v in doc.items() if k not in known and k not in (CHECKSUM_FIELD, "record_version")
        }
        return cls(**kwargs)

    # -- reading -----------------------------------------------------------------------------
    @property
    def trained(self) -> bool:
        """A network was trained (``ok`` or ``diverged``)."""
        return self.status in TRAINED

    @property
    def ok(self) -> bool:
        return self.status is EvalStatus.OK

    @property
    def inputs(self) -> list[str]:
        return list(self.architecture.inputs)

    @property
    def n_inputs(self) -> int:
        return len(self.inputs)

    def error(self, split: str, output: str) -> float | None:
        """The RMSE of ``output`` on ``split`` (``None`` if not recorded)."""
        errors = self.errors.get(split) if isinstance(self.errors, Mapping) else None
        value = errors.get(output) if isinstance(errors, Mapping) else None
        return float(value) if isinstance(value, (int, float)) else None

    def brief(self) -> dict[str, Any]:
        """What ``run.json`` and ``ga-nas status`` show of the best member."""
        return {k: self._json.get(k) for k in ("key", "genome", "fitness", "accuracy", "n_params", "errors", "generation")}

    def __eq__(self, other: object) -> bool:
        if isinstance(other, EvaluationRecord):
            return self._json == other._json
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"EvaluationRecord(key={self.key!r}, status={self.status.value!r}, fitness={self.fitness!r})"


def _architecture(value: Architecture | Mapping[str, Any]) -> Architecture:
    return value if isinstance(value, Architecture) else Architecture.from_dict(dict(value))


def _plain(value: Any) -> Any:
    if isinstance(value, Architecture):
        return value.to_dict()
    if isinstance(value, StrEnum):
        return value.value
    if isinstance(value, tuple):
        return list(value)
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value


# ---------------------------------------------------------------------------------------------
# the ranking
# ---------------------------------------------------------------------------------------------
class Ranked(Protocol):
    """What the ranking reads: a network's key and fitness (a record, a population member)."""

    key: str
    fitness: float | None


def _fitness(record: Ranked) -> float:
    value = record.fitness
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else 0.0


def fidelity_of(record: Any) -> float:
    """The fidelity a record's fitness was taken at, for comparing like with like: its
    ``fidelity`` (epochs), or infinity for a full training of the default evaluation."""
    value = getattr(record, "fidelity", None)
    return math.inf if value is None else float(value)


def at_top_fidelity(records: Iterable[EvaluationRecord]) -> list[EvaluationRecord]:
    """The records whose fidelity is the highest of them (all of them without a multi-fidelity
    evaluation): what a front or a comparison across networks may put side by side."""
    records = list(records)
    top = max((fidelity_of(r) for r in records), default=math.inf)
    return [r for r in records if fidelity_of(r) == top]


def rank_key(record: Ranked) -> tuple[float, float, str]:
    """Best first: the higher fidelity (a multi-fidelity run's fitness is compared only between
    equal fidelities: :func:`fidelity_of`), then the higher fitness, then the smaller key. The
    one member ranking of ga-nas."""
    return (-fidelity_of(record), -_fitness(record), str(record.key))


def training_rank_key(record: EvaluationRecord) -> tuple[float, float, str]:
    """The trainings of one key, best first: the higher fidelity, the higher fitness, then the
    smaller training id."""
    return (-fidelity_of(record), -_fitness(record), str(record.training or ""))


def ranking(records: Iterable[EvaluationRecord]) -> list[EvaluationRecord]:
    """The records of trained networks (``ok`` or ``diverged``), best first."""
    return sorted((r for r in records if r.trained), key=rank_key)


def best_record(records: Iterable[EvaluationRecord]) -> EvaluationRecord | None:
    """The best record that is not ``failed`` (``None`` if there is none)."""
    ranked = ranking(records)
    return ranked[0] if ranked else None


def keep_best_training(records: dict[str, EvaluationRecord], record: EvaluationRecord) -> bool:
    """Make ``record`` its key's entry in ``records`` if it is the key's best training so far
    (ties: the smaller training id, so the choice does not depend on the order trainings finish)."""
    old = records.get(record.key)
    if old is not None and training_rank_key(old) <= training_rank_key(record):
        return False
    records[record.key] = record
    return True


def record_fields() -> tuple[str, ...]:
    """The names of the record's fields (for documentation and tests)."""
    return tuple(f.name for f in fields(EvaluationRecord) if f.name != "extra")
