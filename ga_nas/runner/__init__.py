"""Running the GA: worker pools (joblib/loky, Dask), the run loop with checkpoints and resume.

The only package that imports joblib and dask.
"""

from ga_nas.runner.run import RunSummary, resume_run, start_run
from ga_nas.runner.status import run_status

__all__ = ["RunSummary", "resume_run", "run_status", "start_run"]
