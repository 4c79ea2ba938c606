"""What a run directory says about its run: ``ga-nas status``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ga_nas.config.ga import DEFAULT_OBJECTIVES
from ga_nas.errors import CheckpointError
from ga_nas.storage.opened import open_run
from ga_nas.storage.pareto import ParetoMember, read_pareto
from ga_nas.storage.reader import asked_ga, missing_from_journal, typed_records
from ga_nas.storage.records import EvalStatus, EvaluationRecord, RunStatus, best_record
from ga_nas.storage.run_info import RunState


@dataclass(frozen=True)
class RunStatusReport:
    """What ``ga-nas status`` says of a run (:func:`run_status`); :meth:`to_json` is its JSON form.

    Attributes:
        run_dir, name: the folder and the run's name.
        state: what can be done with it: ``running``, ``resumable`` or ``finished``.
        status: the run's :class:`RunStatus` (a run killed while it ran reads as interrupted).
        stop_reason: why it stopped (``generations``, ``target`` ...), if it did.
        generations_done, generations: checkpointed generations, and those the config asks for
            (``None`` where the configuration cannot be read).
        evaluations, failures: journaled evaluations (trainings; with those only the checkpoint
            holds), failed ones; networks: the distinct networks among them (fewer where a network is
            trained more than once: ``fitness.cache: false``, the rungs of ``fitness.fidelity``).
        epochs, cpu_time_s: the compute of every journaled training (records of older versions count
            none); max_epochs: the run's epoch budget (``ga.stop.max_epochs``), if any.
        best: the best record so far.
        checkpoint: the newest checkpoint's file name.
        damaged_checkpoints, damaged_records, journal_warnings: what a resume moves aside or writes back.
        objectives: the GA's objectives.
        pareto: the rows of ``pareto.csv`` (``None`` before the first generation ends).
    """

    run_dir: Path
    name: str
    state: str
    status: RunStatus
    stop_reason: str | None
    generations_done: int
    generations: int | None
    evaluations: int
    failures: int
    epochs: int
    cpu_time_s: float
    max_epochs: int | None
    best: EvaluationRecord | None
    checkpoint: str | None
    damaged_checkpoints: tuple[str, ...] = ()
    damaged_records: tuple[str, ...] = ()
    journal_warnings: tuple[str, ...] = ()
    objectives: tuple[str, ...] = DEFAULT_OBJECTIVES
    pareto: tuple[ParetoMember, ...] | None = None
    networks: int | None = None

    def to_json(self) -> dict[str, Any]:
        """The JSON document of the JSON form of ``ga-nas status`` (keys as before the type; ``best`` the
        record's key, genome, fitness, accuracy, parameters and generation)."""
        best = self.best.to_json() if self.best is not None else None
        return {
            "run_dir": str(self.run_dir), "name": self.name, "state": self.state, "status": self.status.value,
            "stop_reason": self.stop_reason, "generations_done": self.generations_done,
            "generations": self.generations, "evaluations": self.evaluations, "failures": self.failures,
            "networks": self.networks,
            "epochs": self.epochs, "cpu_time_s": self.cpu_time_s, "max_epochs": self.max_epochs,
            "best": None if best is None else {
                k: best[k] for k in ("key", "genome", "fitness", "accuracy", "n_params", "generation")},
            "checkpoint": self.checkpoint, "damaged_checkpoints": list(self.damaged_checkpoints),
            "damaged_records": list(self.damaged_records), "journal_warnings": list(self.journal_warnings),
            "objectives": list(self.objectives),
            "pareto": None if self.pareto is None else [m.to_json() for m in self.pareto],
        }


def run_status(run_dir: str | Path) -> RunStatusReport:
    """Generation, best so far, evaluations, and the state: ``running``, ``resumable`` or ``finished``.

    Reads only, tolerantly (the run opened once, :func:`ga_nas.storage.opened.open_run`); works
    on a run in progress (another process may be writing).
    """
    run = open_run(run_dir, strict=False)
    rd, info = run.directory, run.info
    checkpoint, problems = rd.checkpoints().latest()
    records, journal_problems = rd.journal().read()
    status = info.run_status(live=rd.lock().is_locked())
    untyped: list[str] = []  # lines that pass the journal's checks but are not records of this version
    typed = typed_records(records, rd.journal_path, problems=untyped)
    lost, warnings = _lost_records(rd, checkpoint, typed)
    n_failed = sum(1 for r in records if r.get("status") == EvalStatus.FAILED) + sum(not r.trained for r in lost)
    asked = asked_ga(run.config, run.info.config)
    every = [*typed, *lost]
    return RunStatusReport(
        run_dir=rd.path, name=info.name, state=status.state, status=status, stop_reason=info.stop_reason,
        generations_done=checkpoint.generation if checkpoint else 0, generations=asked.generations,
        evaluations=len(records) + len(lost), networks=len({r.key for r in every}), failures=n_failed,
        best=best_record(every),
        # the compute of every training journaled (records written before issue 22 count none)
        epochs=sum(r.epochs_spent or 0 for r in every), cpu_time_s=round(sum(r.cpu_time_s or 0.0 for r in every), 3),
        max_epochs=asked.max_epochs,
        checkpoint=None if checkpoint is None else checkpoint.path.name,
        damaged_checkpoints=tuple(str(p) for p in problems),
        damaged_records=(*(str(p) for p in journal_problems), *untyped), journal_warnings=tuple(warnings),
        objectives=asked.objectives, pareto=_front(rd.pareto_path),
    )


def _lost_records(rd: Any, checkpoint: Any, journal: list[EvaluationRecord]) -> tuple[list[EvaluationRecord], list[str]]:
    """The records the newest checkpoint holds and the journal lacks (an emptied or shortened
    journal), and the warning that says so (none when nothing is lacking)."""
    if checkpoint is None:
        return [], []
    try:
        state = RunState.from_json(checkpoint.payload, where=str(checkpoint.path))
    except CheckpointError:
        return [], []  # reported with the damaged checkpoints
    lost = missing_from_journal(state, journal)
    if not lost:
        return [], []
    held = len(state.trainings) if state.trainings is not None else len(state.records)
    how = "is empty" if not journal else "was shortened or lost lines"
    return lost, [
        f"{rd.journal_path}: {how}: it lacks {len(lost)} of the {held} record(s) that {checkpoint.path.name} holds; "
        "they are counted from the checkpoint, and `ga-nas resume` writes them back"
    ]


def _front(path: Path) -> tuple[ParetoMember, ...] | None:
    """The rows of ``pareto.csv`` (``None`` before the first generation has finished)."""
    if not path.is_file():
        return None
    try:
        return tuple(read_pareto(path))
    except CheckpointError:
        return None
