"""Reading a study folder: its runs' states (``ga-nas status STUDY``) and the aggregates of its finished runs.

Reads only, tolerantly: a study in progress (or stopped) is read as it is; the aggregates then
cover the runs that have finished, and say how many.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any

from ga_nas.errors import CheckpointError
from ga_nas.storage import RunDirectory
from ga_nas.study.aggregate import RunView, aggregate, read_view
from ga_nas.study.folder import StudyFolder, StudyInfo, StudyRun


def run_state(path: Path) -> str:
    """``finished``, ``resumable``, ``running``, ``not started`` or ``damaged`` (run.json unreadable)."""
    rd = RunDirectory(path)
    if not rd.exists():
        return "not started"
    try:
        return rd.read_info().run_status(live=rd.lock().is_locked()).state
    except CheckpointError:
        return "damaged"


def run_states(folder: StudyFolder, info: StudyInfo) -> list[StudyRun]:
    """Every run of the study with its state now."""
    return [StudyRun(r.seed, r.run_dir, r.baseline, run_state(folder.path / r.run_dir)) for r in info.runs]


def collect(folder: StudyFolder, info: StudyInfo, problems: list[str] | None = None) -> dict[str, Any]:
    """The aggregates of the study's finished runs (GA runs and baselines), in the order of ``study.json``."""
    runs: list[RunView] = []
    baselines: dict[str, list[RunView]] = {}
    for run in info.runs:
        path = folder.path / run.run_dir
        if run_state(path) != "finished":
            continue
        try:
            view = read_view(path, run.seed, run.run_dir)
        except CheckpointError as exc:
            if problems is not None:
                problems.append(str(exc))
            continue
        if view is None:
            continue
        if run.baseline is None:
            runs.append(view)
        else:
            baselines.setdefault(run.baseline, []).append(view)
    for baseline in info.baselines:  # every baseline is listed, with or without finished runs
        with contextlib.suppress(KeyError):
            baselines.setdefault(str(baseline["name"]), [])
    return aggregate(info.config, runs, baselines)


def study_status(path: str | Path) -> dict[str, Any]:
    """What a study folder says about its study: the state of every run and the headline figures.

    ``state``: ``finished`` (every run finished), ``running`` (a ga-nas study process holds the
    folder) or ``resumable``.
    """
    folder = StudyFolder(path)
    info = folder.read()
    runs = run_states(folder, info)
    live = folder.lock().is_locked()
    done = sum(r.state == "finished" for r in runs)
    state = "running" if live else ("finished" if runs and done == len(runs) else "resumable")
    agg = info.aggregates if state == "finished" and info.aggregates else None
    winners = (agg or {}).get("winners") or {}
    return {
        "study_dir": str(folder.path), "name": info.name, "state": state, "seeds": list(info.seeds),
        "seed_rule": info.seed_rule, "config_hash": info.config_hash, "config_path": info.config_path,
        "runs_finished": done, "runs": [r.to_json() for r in runs],
        "baselines": [b.get("name") for b in info.baselines],
        "best_fitness": winners.get("fitness"), "execution": info.execution,
    }
