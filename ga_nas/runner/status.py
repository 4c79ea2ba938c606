"""What a run directory says about its run: ``ga-nas status``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ga_nas.errors import CheckpointError
from ga_nas.storage.pareto import read_pareto
from ga_nas.storage.reader import RunReader, missing_from_journal, typed_records
from ga_nas.storage.records import EvalStatus, EvaluationRecord, best_record
from ga_nas.storage.run_info import RunState


def run_status(run_dir: str | Path) -> dict[str, Any]:
    """Generation, best so far, evaluations, and the state: ``running``, ``resumable`` or ``finished``.

    Reads only, tolerantly; works on a run in progress (another process may be writing).
    ``status`` is the run's :class:`ga_nas.storage.records.RunStatus` (a run killed while it ran
    reads as interrupted), ``state`` what can be done with it.
    """
    reader = RunReader(run_dir)
    rd = reader.rd
    info = reader.info()
    checkpoint, problems = rd.checkpoints().latest()
    records, journal_problems = rd.journal().read()
    status = info.run_status(live=rd.lock().is_locked())
    untyped: list[str] = []  # lines that pass the journal's checks but are not records of this version
    typed = typed_records(records, rd.journal_path, problems=untyped)
    lost, warnings = _lost_records(rd, checkpoint, typed)
    best = best_record([*typed, *lost])
    n_failed = sum(1 for r in records if r.get("status") == EvalStatus.FAILED) + sum(not r.trained for r in lost)
    config = dict(info.config or {})
    every = [*typed, *lost]
    return {
        "run_dir": str(rd.path),
        "name": info.name,
        "state": status.state,
        "status": status.value,
        "stop_reason": info.stop_reason,
        "generations_done": checkpoint.generation if checkpoint else 0,
        "generations": config.get("ga", {}).get("generations"),
        "evaluations": len(records) + len(lost),
        "failures": n_failed,
        # the compute of every training journaled (records written before issue 22 count none)
        "epochs": sum(r.epochs_spent or 0 for r in every),
        "cpu_time_s": round(sum(r.cpu_time_s or 0.0 for r in every), 3),
        "max_epochs": ((config.get("ga") or {}).get("stop") or {}).get("max_epochs"),
        "best": None if best is None else {
            k: best.to_json()[k] for k in ("key", "genome", "fitness", "accuracy", "n_params", "generation")
        },
        "checkpoint": None if checkpoint is None else checkpoint.path.name,
        "damaged_checkpoints": [str(p) for p in problems],
        "damaged_records": [*(str(p) for p in journal_problems), *untyped],
        "journal_warnings": warnings,
        "objectives": config.get("ga", {}).get("objectives", ["accuracy", "n_params"]),
        "pareto": _front(rd.pareto_path),
    }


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


def _front(path: Path) -> list[dict[str, Any]] | None:
    """The rows of ``pareto.csv`` (``None`` before the first generation has finished)."""
    if not path.is_file():
        return None
    try:
        return [m.to_json() for m in read_pareto(path)]
    except CheckpointError:
        return None
