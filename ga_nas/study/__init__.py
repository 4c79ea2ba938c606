"""Findings that hold over seeds: one config over N seeds, and what its runs have in common.

- :func:`run_study` (``ga-nas study``): the runs, each an ordinary run directory
  (:func:`ga_nas.runner.start_run` / :func:`~ga_nas.runner.resume_run`), resumable as a whole,
  and fixed baselines (:class:`Baseline`) trained over the same seeds; :func:`continue_study`
  continues one from its folder alone.
- :func:`aggregate`: inputs, hidden nodes and activations of the winners and of the last
  populations with 95 % intervals; fitness and errors by median and quartiles.
- :func:`study_status`, :func:`build_study_report`: ``ga-nas status`` and ``ga-nas report`` of a
  study folder (:func:`is_study`).

The folder's layout and ``study.json``: :mod:`ga_nas.study.folder`; seeds, identity and
baselines: :mod:`ga_nas.study.plan`; docs/study.md.
"""

from importlib import import_module
from typing import Any

# The names load on first use: a study folder is recognised (is_study) without importing the
# runner and torch.
_WHERE = {
    "RunView": "aggregate", "aggregate": "aggregate", "read_view": "aggregate",
    "RunJob": "execute", "SilentStudy": "execute", "Spread": "execute", "StudyProgress": "execute",
    "StudyFolder": "folder", "StudyInfo": "folder", "StudyRun": "folder", "is_study": "folder",
    "SEED_RULE": "plan", "Baseline": "plan", "baseline_config": "plan", "study_hash": "plan", "study_seeds": "plan",
    "collect": "read", "study_status": "read",
    "StudyReport": "report", "build_study_report": "report",
    "StudyResult": "run", "continue_study": "run", "default_study_dir": "run", "run_study": "run",
}


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'ga_nas.study' has no attribute {name!r}")
    value = getattr(import_module(f"ga_nas.study.{module}"), name)
    globals()[name] = value
    return value


__all__ = [
    "SEED_RULE",
    "Baseline",
    "RunJob",
    "RunView",
    "SilentStudy",
    "Spread",
    "StudyFolder",
    "StudyInfo",
    "StudyProgress",
    "StudyReport",
    "StudyResult",
    "StudyRun",
    "aggregate",
    "baseline_config",
    "build_study_report",
    "collect",
    "continue_study",
    "default_study_dir",
    "is_study",
    "read_view",
    "run_study",
    "study_hash",
    "study_seeds",
    "study_status",
]
