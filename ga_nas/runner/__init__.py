"""Running the GA: worker pools (joblib/loky, Dask), the run loop with checkpoints and resume.

The only package that imports joblib and dask. Its public names load on first use: a worker
process imports :mod:`ga_nas.runner.lifetime` (standard library only) as its first step, to bind
itself to the run's main process before it loads torch and the data (seconds, hundreds of MB).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from ga_nas.runner.run import RunSummary, resume_run, start_run
    from ga_nas.runner.status import run_status

_PUBLIC = {"RunSummary": "ga_nas.runner.run", "resume_run": "ga_nas.runner.run", "start_run": "ga_nas.runner.run",
           "run_status": "ga_nas.runner.status"}


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        import importlib

        value = getattr(importlib.import_module(_PUBLIC[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'ga_nas.runner' has no attribute {name!r}")


__all__ = ["RunSummary", "resume_run", "run_status", "start_run"]
