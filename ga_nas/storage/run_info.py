"""``run.json`` and the checkpoint payload, typed: :class:`RunInfo` and :class:`RunState`.

``run.json`` (schema version :data:`RUN_SCHEMA_VERSION`) says what the run is (its name, config
and hash, the data it trains on, the versions it ran with) and what its writer last said of it
(status, stop reason, the best member). Fields a version of ga-nas did not write read as
``None``; fields this version does not know are kept and written back.

A checkpoint's payload (:class:`RunState`, ``schema`` :data:`CHECKPOINT_SCHEMA`) is everything
the runner needs to continue: the GA's state, every record, the kept best keys, the populations
and the runner's per-generation counts.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

from ga_nas.errors import CheckpointError
from ga_nas.storage.history import GenerationStats
from ga_nas.storage.records import EvaluationRecord, RunStatus

RUN_SCHEMA_VERSION = 1
CHECKPOINT_SCHEMA = "ga_nas.run.checkpoint/1"


@dataclass(frozen=True)
class RunInfo:
    """``run.json`` (see the module docstring)."""

    name: str | None = None
    created: str | None = None
    config_hash: str | None = None
    config: Mapping[str, Any] | None = None
    data_fingerprint: str | None = None
    data_source: str | None = None
    data_rows: Mapping[str, int] | None = None
    data_utilisation: str | None = None
    #: The data's digest (:func:`ga_nas.datasets.digest.data_digest`; from issue 24 on).
    data_digest: Mapping[str, Any] | None = None
    genome_length: int | None = None
    versions: Mapping[str, str] | None = None
    #: The machine the run started on (:func:`ga_nas.machine.machine_record`; from issue 24 on).
    machine: Mapping[str, Any] | None = None
    #: The other machines it was resumed on (their records, in order; ``None``: none).
    resumed_on: tuple[Mapping[str, Any], ...] | list[Mapping[str, Any]] | None = None
    #: What the writing process last said of the run (``None``: never written).
    status: RunStatus | None = None
    pid: int | None = None
    stop_reason: str | None = None
    finished: str | None = None
    generations: int | None = None
    evaluations: int | None = None
    best: Mapping[str, Any] | None = None
    schema_version: int = RUN_SCHEMA_VERSION
    extra: Mapping[str, Any] = field(default_factory=dict)
    #: The fields ``run.json`` holds (``data_utilisation`` only from issue 11 on: a run without
    #: it derived mu as the resultant utilisation).
    present: frozenset[str] = field(default_factory=frozenset, compare=False)

    @classmethod
    def from_json(cls, doc: Any, *, where: str = "run.json") -> RunInfo:
        if not isinstance(doc, Mapping):
            raise CheckpointError(f"{where}: not a JSON object")
        if doc.get("schema_version") != RUN_SCHEMA_VERSION:
            raise CheckpointError(f"{where}: schema version {doc.get('schema_version')!r} is not supported")
        names = {f.name for f in fields(cls)} - {"extra", "present"}
        values = {k: doc[k] for k in names if k in doc}
        if values.get("status") is not None:
            try:
                values["status"] = RunStatus(values["status"])
            except ValueError:
                allowed = ", ".join(s.value for s in RunStatus)
                raise CheckpointError(f"{where}: status {values['status']!r} is not one of {allowed}") from None
        return cls(
            **values,
            extra={k: v for k, v in doc.items() if k not in names},
            present=frozenset(doc),
        )

    def to_json(self) -> dict[str, Any]:
        doc: dict[str, Any] = {"schema_version": self.schema_version}
        for f in fields(self):
            if f.name in ("schema_version", "extra", "present"):
                continue
            value = getattr(self, f.name)
            if value is not None or f.name in self.present:
                doc[f.name] = value.value if isinstance(value, RunStatus) else value
        doc.update({k: v for k, v in self.extra.items() if k not in doc})
        return doc

    def update(self, **changes: Any) -> RunInfo:
        """This info with ``changes`` (``None`` clears a field but keeps it in the file)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise TypeError(f"run.json has no field {', '.join(sorted(unknown))}")
        if changes.get("status") is not None:
            changes["status"] = RunStatus(changes["status"])  # the status, or its word
        return replace(self, **changes, present=self.present | frozenset(changes))

    def machines(self) -> list[Any]:
        """Every machine the run computed on: where it started (``None`` if unrecorded) and where it resumed."""
        return [self.machine, *(self.resumed_on or ())]

    def run_status(self, *, live: bool) -> RunStatus:
        return RunStatus.observed(self.status, live=live)


@dataclass(frozen=True)
class RunState:
    """A checkpoint's payload (see the module docstring).

    ``records`` holds every key's record (with ``fitness.cache`` off, its best training);
    ``trainings`` every training by id (``fitness.cache`` off only, else ``None``).
    """

    ga: Mapping[str, Any]
    records: Mapping[str, EvaluationRecord]
    best_keys: tuple[str, ...]
    populations: tuple[Mapping[str, Any], ...]
    stats: tuple[GenerationStats, ...]
    config_hash: str
    data_fingerprint: str
    trainings: Mapping[str, EvaluationRecord] | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "schema": CHECKPOINT_SCHEMA,
            "ga": self.ga,
            "records": {k: r.to_json() for k, r in self.records.items()},
            "best_keys": list(self.best_keys),
            "populations": list(self.populations),
            "stats": [s.to_json() for s in self.stats],
            **({"trainings": {k: r.to_json() for k, r in self.trainings.items()}} if self.trainings is not None else {}),
            "config_hash": self.config_hash,
            "data_fingerprint": self.data_fingerprint,
        }

    @classmethod
    def from_json(cls, payload: Any, *, where: str = "checkpoint") -> RunState:
        if not isinstance(payload, Mapping) or payload.get("schema") != CHECKPOINT_SCHEMA:
            schema = payload.get("schema") if isinstance(payload, Mapping) else None
            raise CheckpointError(f"{where}: checkpoint schema {schema!r}, expected {CHECKPOINT_SCHEMA!r}")
        try:
            records = {k: EvaluationRecord.from_json(v, where=f"{where}: record {k!r}") for k, v in payload["records"].items()}
            trainings = payload.get("trainings")
            return cls(
                ga=payload["ga"],
                records=records,
                best_keys=tuple(payload["best_keys"]),
                populations=tuple(payload["populations"]),
                stats=tuple(GenerationStats.from_json(s) for s in payload["stats"]),
                config_hash=str(payload["config_hash"]),
                data_fingerprint=str(payload["data_fingerprint"]),
                trainings=None if trainings is None else {
                    k: EvaluationRecord.from_json(v, where=f"{where}: training {k!r}") for k, v in trainings.items()
                },
            )
        except (KeyError, TypeError, AttributeError) as exc:
            raise CheckpointError(f"{where}: the payload lacks or mistypes {exc}") from None
