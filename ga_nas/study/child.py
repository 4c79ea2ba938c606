"""One run of a study in a process of its own: ``python -m ga_nas.study.child`` (reads its job on stdin).

The job (JSON): ``action`` (``start`` or ``resume``), ``run_dir``, ``config`` (the run's config
document, for a start), ``workers``, ``backend``, ``data_cache`` (the study's folder of generated
data), ``parent`` (the study's pid) and ``result``
(where to write how it ended: ``{"status": finished | stopped | error | aborted, "type",
"message"}``). The run stops at a safe point on SIGTERM, which the study sends it, and which the
kernel sends it when the study's process dies (Linux), so a killed study leaves resumable runs.
Its output (one line per generation) goes to the study's log of the run.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_json
from ga_nas.errors import GaNasError, render_options


class _Lines:
    """A run's progress as plain lines (the log of the run)."""

    def on_generation_start(self, generation: int, n_generations: int, n_evaluations: int) -> None:
        self._total = n_generations

    def on_evaluation(self, record: Any) -> None:
        if not record.trained:
            self.message(f"member {record.key} failed: {record.reason}")

    def on_generation_end(self, row: Any) -> None:
        self.message(f"generation {row.generation} of {getattr(self, '_total', '?')}: max {row.max_fitness:.5f}  "
                     f"mean {row.mean_fitness:.5f}  best {row.best_key}")

    def message(self, text: str) -> None:
        print(f"{time.strftime('%H:%M:%S')} {render_options(text)}", flush=True)


def _run(job: dict[str, Any]) -> str:
    from ga_nas.config import validate
    from ga_nas.config.run import RunConfig
    from ga_nas.runner import resume_run, start_run

    cache = job.get("data_cache")
    if job["action"] == "start":
        summary = start_run(validate(RunConfig, job["config"], "study"), job["run_dir"], progress=_Lines(),
                            data_cache=cache)
    else:
        summary = resume_run(job["run_dir"], workers=job.get("workers"), backend=job.get("backend"), progress=_Lines(),
                             data_cache=cache)
    return summary.status.value


def main() -> int:
    job = json.loads(sys.stdin.read())
    from ga_nas.runner.lifetime import signal_when_parent_dies

    signal_when_parent_dies(int(job["parent"]), signal.SIGTERM)
    result: dict[str, Any]
    try:
        status = _run(job)
        result = {"status": status}
    except GaNasError as exc:
        print(f"ga-nas: error: {render_options(str(exc))}", file=sys.stderr, flush=True)
        result = {"status": "error", "type": type(exc).__name__, "message": str(exc)}
    except OSError as exc:
        from ga_nas.errors import os_error_message

        print(f"ga-nas: error: {os_error_message(exc)}", file=sys.stderr, flush=True)
        result = {"status": "error", "type": "GaNasError", "message": os_error_message(exc)}
    except KeyboardInterrupt:
        result = {"status": "aborted"}
    atomic_write_json(Path(job["result"]), result)
    return {"finished": 0, "stopped": 3, "aborted": 130}.get(result["status"], 2)


if __name__ == "__main__":
    sys.exit(main())
