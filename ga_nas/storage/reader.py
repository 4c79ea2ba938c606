"""The one reader of a run directory: :class:`RunReader`, strict or tolerant.

- **Strict** (a resume): every file must be what the runner wrote. ``run.json`` and
  ``config.yaml`` must parse; the newest checkpoint that verifies is the state to continue from
  (damaged ones are reported, to be moved aside by the caller); the journal's valid records are
  the evaluations made since. :meth:`RunReader.resume_state`.
- **Tolerant** (``ga-nas status``, the report, the export of a run in progress): the run may be
  running or may have stopped at any moment. The runner writes ``run.json``, ``history.csv``,
  ``generations.json`` and the checkpoints atomically and appends to ``evaluations.jsonl`` one
  line at a time, so the only partial thing a reader meets is the journal's last line. Each file
  is taken as it is, and whatever cannot be read is listed in :attr:`RunSnapshot.problems`
  instead of stopping the reader. :meth:`RunReader.snapshot`.

In the tolerant reading ``run.json`` is required (it says the folder is a run); everything else
may be missing. ``history.csv``: rows that do not parse are skipped. ``generations.json``:
without it, the newest checkpoint gives the populations. ``evaluations.jsonl``: the first record
of a key counts (with ``fitness.cache`` off, the key's best training), as in the runner; the
newest checkpoint adds the records the journal lacks. The files are written one after another at
the end of a generation (history, populations, checkpoint), so they may differ by one generation;
each is used for what it alone says.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ga_nas.config.ga import DEFAULT_OBJECTIVES
from ga_nas.config.run import RunConfig
from ga_nas.errors import CheckpointError
from ga_nas.storage.checkpoint import Checkpoint
from ga_nas.storage.history import GenerationRow, read_history
from ga_nas.storage.journal import Journal
from ga_nas.storage.populations import Population, PopulationMember
from ga_nas.storage.records import EvalStatus, EvaluationRecord, RunStatus, keep_best_training, ranking
from ga_nas.storage.run_dir import RunDirectory
from ga_nas.storage.run_info import RunInfo, RunState


@dataclass(frozen=True)
class AskedGa:
    """What a run's configuration asks of the GA: generations, objectives, epoch budget."""

    generations: int | None
    objectives: tuple[str, ...]
    max_epochs: int | None


def asked_ga(run_config: RunConfig | None, mapping: Mapping[str, Any] | None) -> AskedGa:
    """From the validated configuration, else tolerantly from its mapping (``run.json``'s copy:
    a damaged run's status and report still show them; ``None`` where a value is not readable)."""
    if run_config is not None:
        ga = run_config.ga
        return AskedGa(ga.generations, tuple(ga.objectives), ga.stop.max_epochs)
    ga = (mapping or {}).get("ga")
    ga = ga if isinstance(ga, Mapping) else {}
    stop = ga.get("stop") if isinstance(ga.get("stop"), Mapping) else {}
    objectives = ga.get("objectives")
    whole = lambda value: value if isinstance(value, int) and not isinstance(value, bool) else None  # noqa: E731
    return AskedGa(whole(ga.get("generations")),
                   tuple(objectives) if isinstance(objectives, list) and objectives else DEFAULT_OBJECTIVES,
                   whole(stop.get("max_epochs")))


@dataclass(frozen=True)
class RunSnapshot:
    """A run directory as read at one moment (tolerantly).

    Attributes:
        path: the run directory.
        info: ``run.json``.
        config: the resolved run configuration as a mapping (``run.json``'s copy, else ``config.yaml``):
            the tolerant reading, which a damaged run still has.
        run_config: the validated configuration (``None`` where it was not validated: a snapshot
            made by the reader alone, or a configuration that does not validate); a snapshot of an
            :class:`~ga_nas.storage.opened.OpenedRun` has it whenever the run's config validates.
        live: a process holds the run's lock right now (the run is being written).
        history: ``history.csv`` rows, one per finished generation.
        populations: one :class:`~ga_nas.storage.populations.Population` per finished generation.
        records: key -> record of every evaluated network, in the order they finished.
        best_keys: the keys whose networks the newest checkpoint says are kept, best first.
        weights: key -> folder under ``weights/`` of every kept network (as its ``model.json`` says).
        checkpoint_generation: the number of the next generation in the newest valid checkpoint.
        problems: what could not be read, one sentence each.
    """

    path: Path
    info: RunInfo
    config: dict[str, Any]
    live: bool
    run_config: RunConfig | None = None
    history: list[GenerationRow] = field(default_factory=list)
    populations: list[Population] = field(default_factory=list)
    records: dict[str, EvaluationRecord] = field(default_factory=dict)
    best_keys: list[str] = field(default_factory=list)
    weights: dict[str, Path] = field(default_factory=dict)
    checkpoint_generation: int | None = None
    problems: list[str] = field(default_factory=list)

    @property
    def directory(self) -> RunDirectory:
        return RunDirectory(self.path)

    @property
    def name(self) -> str:
        return str(self.info.name or self.config.get("name") or self.path.name)

    @property
    def status(self) -> RunStatus:
        """Running (a live process), finished, stopped, or interrupted (the writer is gone)."""
        return self.info.run_status(live=self.live)

    @property
    def generations_done(self) -> int:
        return len(self.history)

    @property
    def n_generations(self) -> int | None:
        return asked_ga(self.run_config, self.config).generations

    @property
    def in_progress(self) -> bool:
        """The run has not finished (running now, stopped, or interrupted)."""
        return self.status is not RunStatus.FINISHED

    @property
    def candidate_inputs(self) -> list[str]:
        if self.run_config is not None:
            return list(self.run_config.data.inputs)
        return list(self.config.get("data", {}).get("inputs", []))

    @property
    def outputs(self) -> list[str]:
        if self.run_config is not None:
            return list(self.run_config.data.outputs)
        return list(self.config.get("data", {}).get("outputs", []))

    @property
    def objectives(self) -> list[str]:
        return list(asked_ga(self.run_config, self.config).objectives)

    @property
    def fitness_cache(self) -> bool:
        """``fitness.cache`` (a key's network trained once per run), ``True`` where unknown."""
        if self.run_config is not None:
            return self.run_config.fitness.cache
        fitness = self.config.get("fitness")
        return bool(fitness.get("cache", True)) if isinstance(fitness, Mapping) else True

    @property
    def final_population(self) -> list[PopulationMember] | None:
        """The members of the newest finished generation (``None`` before the first)."""
        return list(self.populations[-1].members) if self.populations else None

    def ranking(self) -> list[EvaluationRecord]:
        """The records of trained networks, best first (:func:`ga_nas.storage.records.rank_key`)."""
        return ranking(self.records.values())

    def has_weights(self, key: str) -> bool:
        return key in self.weights

    def count(self, status: str) -> int:
        return sum(1 for r in self.records.values() if r.status == status)


@dataclass(frozen=True)
class ResumeState:
    """What a strict reading gives a resume: the newest verified checkpoint and its state (both
    ``None`` when there is none yet), the journal's records, and the damaged checkpoints."""

    checkpoint: Checkpoint | None
    state: RunState | None
    journal: list[EvaluationRecord]
    damaged_checkpoints: list[CheckpointError]


class RunReader:
    """Reads the run directory ``run_dir`` (never writes)."""

    def __init__(self, run_dir: str | Path) -> None:
        self.rd = RunDirectory(run_dir)

    # -- strict ------------------------------------------------------------------------------
    def info(self) -> RunInfo:
        return self.rd.read_info()

    def config_document(self) -> dict[str, Any]:
        """``config.yaml`` as a mapping; :class:`CheckpointError` if it is missing or not YAML."""
        path = self.rd.config_path
        if not path.is_file():
            raise CheckpointError(f"{path}: missing; the run directory is incomplete")
        try:
            doc = yaml.safe_load(path.read_text(encoding="utf-8"))
        except yaml.YAMLError as exc:
            raise CheckpointError(f"{path}: not valid YAML ({exc})") from None
        except UnicodeDecodeError as exc:
            raise CheckpointError(f"{path}: not UTF-8 text (offset {exc.start}); the run directory is damaged") from None
        if not isinstance(doc, dict):
            raise CheckpointError(f"{path}: not a mapping of settings")
        return doc

    def generations_done(self) -> int:
        """Generations finished, by the newest checkpoint that verifies."""
        checkpoint, _ = self.rd.checkpoints().latest()
        return checkpoint.generation if checkpoint is not None else 0

    def journal_records(self) -> list[EvaluationRecord]:
        """The journal's valid records in the order written (refused lines are left out; a
        resume moves them aside first)."""
        return typed_records(self.rd.journal().records(), self.rd.journal_path)

    def resume_state(self) -> ResumeState:
        checkpoint, damaged = self.rd.checkpoints().latest()
        state = None
        if checkpoint is not None:
            state = RunState.from_json(checkpoint.payload, where=str(checkpoint.path))
        return ResumeState(checkpoint, state, self.journal_records(), list(damaged))

    # -- tolerant ----------------------------------------------------------------------------
    def snapshot(self, run_config: RunConfig | None = None) -> RunSnapshot:
        """The run as it is now (see the module docstring); ``run_config``: the run's validated
        configuration, where the caller has it (:class:`~ga_nas.storage.opened.OpenedRun`).

        Raises:
            CheckpointError: the folder is not a run directory (no readable ``run.json``).
        """
        rd = self.rd
        if not rd.path.is_dir():
            raise CheckpointError(f"{rd.path}: no such run directory")
        info = rd.read_info()
        problems: list[str] = []
        config = self._config(info, problems)
        checkpoint = None
        try:
            checkpoint, damaged = rd.checkpoints().latest()
        except OSError as exc:  # pragma: no cover - an unreadable folder
            damaged = [CheckpointError(f"{rd.checkpoint_dir}: cannot be read ({exc})")]
        problems += [str(p) for p in damaged]
        payload = checkpoint.payload if checkpoint is not None else {}

        populations = self._populations(problems)
        if populations is None:
            populations = _typed_populations(payload.get("populations"), str(getattr(checkpoint, "path", "")), problems)
            if populations and checkpoint is not None:
                problems.append(f"{rd.generations_path}: unreadable; the populations come from {checkpoint.path.name}")

        records = self._journal(problems)
        stored = payload.get("records")
        if isinstance(stored, dict) and checkpoint is not None:
            missing = {}
            for k, v in stored.items():
                if k in records:
                    continue
                try:
                    missing[k] = EvaluationRecord.from_json(v, where=f"{checkpoint.path}: record {k!r}")
                except CheckpointError as exc:
                    problems.append(f"{exc}; skipped")
            if missing:
                problems.append(f"{rd.journal_path}: lacks {len(missing)} record(s) that {checkpoint.path.name} holds; using those")
                records.update(missing)
        best_keys = [k for k in payload.get("best_keys", []) if isinstance(k, str)]
        return RunSnapshot(
            path=rd.path, info=info, config=config, live=rd.lock().is_locked(), run_config=run_config,
            history=read_history(rd.history_path, problems), populations=populations, records=records,
            best_keys=best_keys, weights=self._weights(problems),
            checkpoint_generation=checkpoint.generation if checkpoint is not None else None, problems=problems,
        )

    def _config(self, info: RunInfo, problems: list[str]) -> dict[str, Any]:
        if isinstance(info.config, Mapping):
            return dict(info.config)
        try:
            return self.config_document()
        except (OSError, UnicodeDecodeError, CheckpointError) as exc:
            problems.append(f"{exc}; the run's settings are unknown")
            return {}

    def _populations(self, problems: list[str]) -> list[Population] | None:
        """The populations, or ``None`` when the file exists but cannot be used."""
        path = self.rd.generations_path
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return []
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            problems.append(f"{path}: cannot be read ({exc})")
            return None
        if not isinstance(doc, list):
            problems.append(f"{path}: not a list of generations")
            return None
        found: list[str] = []
        pops = _typed_populations(doc, str(path), found)
        if found:
            problems += found
            return None
        return pops

    def _journal(self, problems: list[str]) -> dict[str, EvaluationRecord]:
        path = self.rd.journal_path
        try:
            found, refused = Journal(path).read()
        except OSError as exc:
            problems.append(f"{path}: cannot be read ({exc})")
            return {}
        problems += [f"{p}; skipped" for p in refused]
        records: dict[str, EvaluationRecord] = {}
        for record in typed_records(found, path, problems):
            # fitness.cache: false journals every training of a key: the key's record is its best
            if record.training is not None:
                keep_best_training(records, record)
            elif record.key not in records:
                records[record.key] = record
        return records

    def _weights(self, problems: list[str]) -> dict[str, Path]:
        """key -> model folder, from each ``weights/*/model.json`` (the key is an extra it carries).

        A folder without ``model.json`` is a network being written (the weights come first) or
        being removed, and is passed over.
        """
        found: dict[str, Path] = {}
        try:
            folders = sorted(p for p in self.rd.weights_dir.iterdir() if p.is_dir())
        except OSError:
            return found
        for model in folders:
            try:
                doc = json.loads((model / "model.json").read_text(encoding="utf-8"))
            except FileNotFoundError:
                continue
            except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
                problems.append(f"{model / 'model.json'}: cannot be read ({exc})")
                continue
            key = doc.get("key") if isinstance(doc, dict) else None
            if isinstance(key, str):
                found[key] = model
            else:
                problems.append(f"{model / 'model.json'}: names no member key")
        return found


def typed_records(docs: Iterable[Mapping[str, Any]], path: Path, problems: list[str] | None = None) -> list[EvaluationRecord]:
    """The journal lines ``docs`` (of the journal at ``path``) as records, in order. Strict
    (``problems`` is ``None``): a line that is not a record raises :class:`CheckpointError`;
    tolerant: it is skipped and described in ``problems``."""
    out = []
    for number, doc in enumerate(docs, start=1):
        try:
            out.append(EvaluationRecord.from_json(doc, where=f"{path}: record {number}"))
        except CheckpointError as exc:
            if problems is None:
                raise
            problems.append(f"{exc}; skipped")
    return out


def _typed_populations(value: Any, where: str, problems: list[str]) -> list[Population]:
    """The generations of ``value`` (a list) that read as populations; the others in ``problems``."""
    out = []
    for doc in value if isinstance(value, list) else []:
        try:
            out.append(Population.from_json(doc, where=where))
        except CheckpointError as exc:
            problems.append(str(exc))
    return out


def missing_from_journal(state: RunState, journal: Iterable[EvaluationRecord]) -> list[EvaluationRecord]:
    """The evaluations of the generations ``state`` (a checkpoint's) covers that ``journal`` lacks:
    lines lost to a torn tail, an edit moved aside, a journal emptied or cut short. With
    ``fitness.cache`` on, a key's record; off, every training (by its id)."""
    if state.trainings is not None:
        have = {r.training for r in journal if r.training is not None}
        return [r for tid, r in state.trainings.items() if tid not in have]
    keys = {r.key for r in journal}
    return [r for key, r in state.records.items() if key not in keys]


def read_run(run_dir: str | Path) -> RunSnapshot:
    """The tolerant reading of ``run_dir`` (:meth:`RunReader.snapshot`)."""
    return RunReader(run_dir).snapshot()


__all__ = ["EvalStatus", "ResumeState", "RunReader", "RunSnapshot", "missing_from_journal", "read_run", "typed_records"]
