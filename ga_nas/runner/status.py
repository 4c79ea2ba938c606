"""What a run directory says about its run: ``ga-nas status``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ga_nas.errors import CheckpointError
from ga_nas.storage import RunDirectory
from ga_nas.storage.pareto import PARETO_FILE, read_pareto


def run_status(run_dir: str | Path) -> dict[str, Any]:
    """Generation, best so far, evaluations, and the state: ``running``, ``resumable`` or ``finished``.

    Reads only; works on a run in progress (another process may be writing).
    """
    rd = RunDirectory(run_dir)
    info = rd.read_info()
    checkpoint, problems = rd.checkpoints().latest()
    records, journal_problems = rd.journal().read()
    done = checkpoint.generation if checkpoint else 0
    lock = rd.lock()
    alive = lock.is_locked()
    if alive:
        state = "running"
    elif info.get("status") == "finished":
        state = "finished"
    else:
        state = "resumable"
    ok = [r for r in records if r.get("status") != "failed"]
    best = min(ok, key=lambda r: (-float(r["fitness"]), r["key"])) if ok else None
    config = info.get("config", {})
    return {
        "run_dir": str(rd.path),
        "name": info.get("name"),
        "state": state,
        # run.json says "running" while a run writes it; a run killed (or out of disk space)
        # cannot correct it, so without the lock held that run was interrupted
        "status": "interrupted" if info.get("status") == "running" and not alive else info.get("status"),
        "stop_reason": info.get("stop_reason"),
        "generations_done": done,
        "generations": config.get("ga", {}).get("generations"),
        "evaluations": len(records),
        "failures": len(records) - len(ok),
        "best": None if best is None else {k: best.get(k) for k in ("key", "genome", "fitness", "accuracy", "n_params", "generation")},
        "checkpoint": None if checkpoint is None else checkpoint.path.name,
        "damaged_checkpoints": [str(p) for p in problems],
        "damaged_records": [str(p) for p in journal_problems],
        "objectives": config.get("ga", {}).get("objectives", ["accuracy", "n_params"]),
        "pareto": _front(rd.path / PARETO_FILE),
    }


def _front(path: Path) -> list[dict[str, Any]] | None:
    """The rows of ``pareto.csv`` (``None`` before the first generation has finished)."""
    if not path.is_file():
        return None
    try:
        return [m.to_json() for m in read_pareto(path)]
    except CheckpointError:
        return None
