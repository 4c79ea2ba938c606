"""The study folder and ``study.json``: :class:`StudyFolder` names every file, :class:`StudyInfo` types it.

A study folder::

    study.json                       StudyInfo: the config and its hash, the seeds, the baselines,
                                     the state, the aggregates once every run has finished
    study.lock                       held while a ga-nas study process works in the folder
    runs/seed-<seed>/                one ordinary run directory per seed (ga-nas status/report/export)
    baselines/<name>/seed-<seed>/    one run directory per baseline and seed (a single training)
    tables/*.csv                     the aggregates, one table each (ga_nas.study.tables)
    figures/*.png                    inputs, hidden nodes, activations, fitness of every seed, test errors
    logs/<run>.log                   what a run printed when it ran in a process of its own
    data/<key>.parquet, .json        data generated from the config's spec, once for every run
                                     (ga_nas.datasets.cache; removable: it is generated again)
    report/index.html                ga-nas report STUDY (the figures and tables on one page)
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_json
from ga_nas.errors import CheckpointError
from ga_nas.storage.lock import RunLock

STUDY_SCHEMA = "ga_nas.study/1"
STUDY_JSON = "study.json"


class StudyFolder:
    """The paths of a study folder (nothing is read or written by naming them)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    @property
    def study_json(self) -> Path:
        return self.path / STUDY_JSON

    @property
    def lock_path(self) -> Path:
        return self.path / "study.lock"

    @property
    def tables_dir(self) -> Path:
        return self.path / "tables"

    @property
    def figures_dir(self) -> Path:
        return self.path / "figures"

    @property
    def logs_dir(self) -> Path:
        return self.path / "logs"

    @property
    def report_dir(self) -> Path:
        return self.path / "report"

    @property
    def data_dir(self) -> Path:
        """The data the runs generate from the config's ``data.generate``, kept once for all of them."""
        return self.path / "data"

    def run_dir(self, seed: int) -> Path:
        return self.path / "runs" / f"seed-{seed}"

    def baseline_dir(self, slug: str, seed: int) -> Path:
        return self.path / "baselines" / slug / f"seed-{seed}"

    def log_path(self, run_dir: Path) -> Path:
        return self.logs_dir / ("-".join(run_dir.relative_to(self.path).parts) + ".log")

    def relative(self, path: Path) -> str:
        """``path`` as ``study.json`` names it: relative to the folder."""
        return path.relative_to(self.path).as_posix()

    def lock(self) -> RunLock:
        return RunLock(self.lock_path)

    def exists(self) -> bool:
        return self.study_json.is_file()

    def read(self) -> StudyInfo:
        """``study.json``; :class:`CheckpointError` when it is missing or damaged."""
        try:
            doc = json.loads(self.study_json.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise CheckpointError(f"{self.path}: not a ga-nas study folder (no {STUDY_JSON})") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise CheckpointError(f"{self.study_json}: damaged ({exc})") from None
        return StudyInfo.from_json(doc, where=str(self.study_json))

    def write(self, info: StudyInfo) -> None:
        atomic_write_json(self.study_json, info.to_json())


def is_study(path: str | Path) -> bool:
    """Whether ``path`` is a study folder (it holds ``study.json``)."""
    return StudyFolder(path).exists()


@dataclass(frozen=True)
class StudyRun:
    """One run of a study as ``study.json`` lists it: its seed, its folder (relative), its
    baseline (``None``: a run of the GA) and what it was when the study last looked."""

    seed: int
    run_dir: str
    baseline: str | None = None
    state: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {"seed": self.seed, "run_dir": self.run_dir, "baseline": self.baseline, "state": self.state}

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> StudyRun:
        return cls(int(doc["seed"]), str(doc["run_dir"]), doc.get("baseline"), doc.get("state"))


@dataclass(frozen=True)
class StudyInfo:
    """``study.json`` (schema :data:`STUDY_SCHEMA`).

    Attributes:
        name: the config's name.
        created, updated: ISO times of the study's start and its last write.
        config_hash: :func:`ga_nas.study.plan.study_hash` of the config.
        config: the config document (paths resolved), which a study continued from its folder runs.
        config_path: the file it was read from (``None``: built in Python), for messages.
        seeds: the seeds, in order; ``seed_rule`` how they derive from ``config.seed``.
        baselines: the fixed architectures trained over the seeds (``Baseline.to_json()``).
        runs: every run, GA runs first.
        status: ``running``, ``stopped`` (some runs are not finished) or ``finished``.
        aggregates: the aggregates (:func:`ga_nas.study.aggregate.aggregate`) once every run finished.
        execution: how the runs were spread: ``runs_at_once``, ``workers_per_run``, ``backend``, ``wall_s``.
    """

    name: str
    created: str
    updated: str
    config_hash: str
    config: Mapping[str, Any]
    seeds: tuple[int, ...]
    seed_rule: str
    baselines: tuple[Mapping[str, Any], ...] = ()
    runs: tuple[StudyRun, ...] = ()
    status: str = "running"
    config_path: str | None = None
    aggregates: Mapping[str, Any] | None = None
    execution: Mapping[str, Any] | None = None
    versions: Mapping[str, str] = field(default_factory=dict)
    schema: str = STUDY_SCHEMA

    def with_(self, **changes: Any) -> StudyInfo:
        return replace(self, **changes)

    def to_json(self) -> dict[str, Any]:
        return {
            "schema": self.schema, "name": self.name, "created": self.created, "updated": self.updated,
            "status": self.status, "config_hash": self.config_hash, "config_path": self.config_path,
            "seed_rule": self.seed_rule, "seeds": list(self.seeds), "baselines": [dict(b) for b in self.baselines],
            "runs": [r.to_json() for r in self.runs], "execution": None if self.execution is None else dict(self.execution),
            "versions": dict(self.versions), "config": dict(self.config),
            "aggregates": None if self.aggregates is None else dict(self.aggregates),
        }

    @classmethod
    def from_json(cls, doc: Any, *, where: str = STUDY_JSON) -> StudyInfo:
        if not isinstance(doc, Mapping) or doc.get("schema") != STUDY_SCHEMA:
            found = doc.get("schema") if isinstance(doc, Mapping) else type(doc).__name__
            raise CheckpointError(f"{where}: schema {found!r}, expected {STUDY_SCHEMA!r}")
        try:
            return cls(
                name=str(doc["name"]), created=str(doc["created"]), updated=str(doc["updated"]),
                config_hash=str(doc["config_hash"]), config=dict(doc["config"]),
                seeds=tuple(int(s) for s in doc["seeds"]), seed_rule=str(doc["seed_rule"]),
                baselines=tuple(dict(b) for b in doc.get("baselines") or ()),
                runs=tuple(StudyRun.from_json(r) for r in doc.get("runs") or ()),
                status=str(doc.get("status", "running")), config_path=doc.get("config_path"),
                aggregates=doc.get("aggregates"), execution=doc.get("execution"),
                versions=dict(doc.get("versions") or {}),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"{where}: missing or malformed entry ({exc})") from None
