"""What a run directory says about its run: ``ga-nas status``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ga_nas.errors import CheckpointError
from ga_nas.storage.pareto import read_pareto
from ga_nas.storage.reader import RunReader, typed_records
from ga_nas.storage.records import EvalStatus, best_record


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
    best = best_record(typed_records(records, rd.journal_path, problems=untyped))
    n_failed = sum(1 for r in records if r.get("status") == EvalStatus.FAILED)
    config = dict(info.config or {})
    return {
        "run_dir": str(rd.path),
        "name": info.name,
        "state": status.state,
        "status": status.value,
        "stop_reason": info.stop_reason,
        "generations_done": checkpoint.generation if checkpoint else 0,
        "generations": config.get("ga", {}).get("generations"),
        "evaluations": len(records),
        "failures": n_failed,
        "best": None if best is None else {
            k: best.to_json()[k] for k in ("key", "genome", "fitness", "accuracy", "n_params", "generation")
        },
        "checkpoint": None if checkpoint is None else checkpoint.path.name,
        "damaged_checkpoints": [str(p) for p in problems],
        "damaged_records": [*(str(p) for p in journal_problems), *untyped],
        "objectives": config.get("ga", {}).get("objectives", ["accuracy", "n_params"]),
        "pareto": _front(rd.pareto_path),
    }


def _front(path: Path) -> list[dict[str, Any]] | None:
    """The rows of ``pareto.csv`` (``None`` before the first generation has finished)."""
    if not path.is_file():
        return None
    try:
        return [m.to_json() for m in read_pareto(path)]
    except CheckpointError:
        return None
