"""Running the runs of a study: which to start, resume or reuse, and how to spread them over the workers.

Each run is an ordinary run directory, made by :func:`ga_nas.runner.start_run` and continued by
:func:`ga_nas.runner.resume_run`. A run that finished is reused as it is; one that stopped or was
killed is resumed; one not begun is started. A folder that is not a run, a run made with another
config, and a run another process is running are refused, before anything is run.

**Workers.** ``workers`` processes for the study: ``runs_at_once = min(workers, runs to do)``
runs at a time, each with ``workers // runs_at_once`` workers of its own. With one run at a time
the run goes in this process; with more, each run goes in a process of its own (``python -m
ga_nas.study.child``, its output in ``logs/``), which stops at a safe point when the study is
asked to stop or its process dies (SIGTERM on the parent's death), so a killed study resumes.
One run per core with one worker each keeps both cores of a two-core machine busy through the
GA's cache hits and a run's serial start (data, preflight), where one run with two workers waits
(docs/study.md has the measurement).
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from ga_nas import errors as error_types
from ga_nas.config.run import RunConfig
from ga_nas.errors import CheckpointError, GaNasError
from ga_nas.runner import resume_run, run_status, start_run
from ga_nas.runner.progress import Silent
from ga_nas.runner.status import RunStatusReport
from ga_nas.storage import RunDirectory
from ga_nas.storage.history import GenerationRow
from ga_nas.storage.identity import config_document
from ga_nas.study.plan import changed_keys, with_changes


class StudyProgress(Protocol):
    """What a study reports while it goes (texts may carry :func:`ga_nas.errors.option` markers)."""

    def on_run_start(self, label: str, action: str, run_dir: Path, number: int, total: int) -> None: ...

    def on_run_end(self, label: str, state: RunStatusReport) -> None: ...

    def on_generation(self, label: str, row: GenerationRow) -> None: ...

    def message(self, text: str) -> None: ...


class SilentStudy:
    """A :class:`StudyProgress` that shows nothing."""

    def on_run_start(self, label: str, action: str, run_dir: Path, number: int, total: int) -> None:
        pass

    def on_run_end(self, label: str, state: RunStatusReport) -> None:
        pass

    def on_generation(self, label: str, row: GenerationRow) -> None:
        pass

    def message(self, text: str) -> None:
        pass


@dataclass(frozen=True)
class RunJob:
    """One run of a study: its seed, folder, config, and baseline (``None``: the GA's run)."""

    seed: int
    run_dir: Path
    config: RunConfig
    baseline: str | None = None

    @property
    def label(self) -> str:
        return f"seed {self.seed}" if self.baseline is None else f"baseline {self.baseline}, seed {self.seed}"


def job_action(job: RunJob) -> str:
    """``start``, ``resume`` or ``reuse`` (finished); :class:`CheckpointError` for a folder the
    study cannot use (not a run, another config's run, a run another process is running)."""
    path = job.run_dir
    if not path.exists() or (path.is_dir() and not any(path.iterdir())):
        return "start"
    rd = RunDirectory(path)
    if not rd.exists():
        raise CheckpointError(f"{path}: not a run directory (no run.json); remove it to run {job.label} again")
    info = rd.read_info()
    changed = changed_keys(dict(info.config or {}), config_document(job.config))
    if changed:
        raise CheckpointError(f"{path}: made with another config (changed: {', '.join(changed)}); "
                              f"remove it to run {job.label} with this one")
    status = info.run_status(live=rd.lock().is_locked())
    if status.state == "running":
        raise CheckpointError(f"{path}: another process is running it (pid {info.pid}); wait for it or stop it first")
    return "reuse" if status.state == "finished" else "resume"


@dataclass(frozen=True)
class Spread:
    """How a study's runs share its workers."""

    runs_at_once: int
    workers_per_run: int
    backend: str | None = None

    @classmethod
    def of(cls, workers: int, n_runs: int, runs_at_once: int | None = None) -> Spread:
        """``runs_at_once`` (default ``min(workers, n_runs)``) runs, ``workers // runs_at_once`` workers each."""
        at_once = max(1, min(workers if runs_at_once is None else runs_at_once, n_runs, workers))
        return cls(at_once, max(1, workers // at_once))


@dataclass
class Outcome:
    """What running the jobs came to: stopped by a signal, or the first error of a run."""

    stopped: bool = False
    error: GaNasError | None = None


def run_jobs(jobs: Sequence[tuple[RunJob, str]], spread: Spread, *, logs: Callable[[Path], Path],
             progress: StudyProgress, data_cache: Path | None = None) -> Outcome:
    """Start or resume ``jobs`` (each with its action), ``spread.runs_at_once`` at a time; data
    generated from a spec is kept in ``data_cache`` and read back by the other runs."""
    todo = [(job, action) for job, action in jobs if action != "reuse"]
    if spread.runs_at_once == 1:
        return _run_here(todo, spread, progress, data_cache)
    return _Children(todo, spread, logs, progress, data_cache).run()


def _config_for(job: RunJob, spread: Spread) -> RunConfig:
    changes: dict[str, Any] = {"runner.workers": spread.workers_per_run}
    if spread.backend is not None:
        changes["runner.backend"] = spread.backend
    return with_changes(job.config, changes, job.label)


# ---------------------------------------------------------------------------------------------
# in this process, one after the other
# ---------------------------------------------------------------------------------------------
class _RunProgress(Silent):
    """A run's progress, told to the study's with the run's label."""

    def __init__(self, label: str, study: StudyProgress) -> None:
        self.label, self.study = label, study

    def on_generation_end(self, row: GenerationRow) -> None:
        self.study.on_generation(self.label, row)

    def message(self, text: str) -> None:
        self.study.message(f"{self.label}: {text}")


def _run_here(todo: Sequence[tuple[RunJob, str]], spread: Spread, progress: StudyProgress,
              data_cache: Path | None) -> Outcome:
    for number, (job, action) in enumerate(todo, start=1):
        progress.on_run_start(job.label, action, job.run_dir, number, len(todo))
        shown = _RunProgress(job.label, progress)
        if action == "start":
            summary = start_run(_config_for(job, spread), job.run_dir, progress=shown, data_cache=data_cache)
        else:
            summary = resume_run(job.run_dir, workers=spread.workers_per_run, backend=spread.backend, progress=shown,
                                 data_cache=data_cache)
        progress.on_run_end(job.label, run_status(job.run_dir))
        if summary.status.value != "finished":
            return Outcome(stopped=True)
    return Outcome()


# ---------------------------------------------------------------------------------------------
# in processes of their own, several at a time
# ---------------------------------------------------------------------------------------------
@dataclass
class _Child:
    job: RunJob
    process: subprocess.Popen[bytes]
    result_path: Path
    log: Any


class _Children:
    """Runs the jobs in child processes (``python -m ga_nas.study.child``), ``runs_at_once`` at a time."""

    POLL_S = 0.2

    def __init__(self, todo: Sequence[tuple[RunJob, str]], spread: Spread, logs: Callable[[Path], Path],
                 progress: StudyProgress, data_cache: Path | None = None) -> None:
        self.data_cache = data_cache
        self.queue = list(todo)
        self.total = len(todo)
        self.spread, self.logs, self.progress = spread, logs, progress
        self.running: list[_Child] = []
        self.outcome = Outcome()
        self.signals = 0

    def run(self) -> Outcome:
        with self._forward_signals():
            started = 0
            while self.queue or self.running:
                while self.queue and len(self.running) < self.spread.runs_at_once and not self._halting:
                    job, action = self.queue.pop(0)
                    started += 1
                    self.progress.on_run_start(job.label, action, job.run_dir, started, self.total)
                    self.running.append(self._launch(job, action))
                if self._halting and not self.running:
                    break
                time.sleep(self.POLL_S)
                for child in [c for c in self.running if c.process.poll() is not None]:
                    self.running.remove(child)
                    self._finished(child)
        return self.outcome

    @property
    def _halting(self) -> bool:
        return self.outcome.stopped or self.outcome.error is not None

    def _launch(self, job: RunJob, action: str) -> _Child:
        log_path = self.logs(job.run_dir)
        log_path.parent.mkdir(parents=True, exist_ok=True)
        result_path = log_path.with_suffix(".result.json")
        with contextlib.suppress(FileNotFoundError):
            result_path.unlink()
        request = {
            "action": action, "run_dir": str(job.run_dir), "result": str(result_path), "parent": os.getpid(),
            "config": config_document(_config_for(job, self.spread)) if action == "start" else None,
            "workers": self.spread.workers_per_run, "backend": self.spread.backend,
            "data_cache": None if self.data_cache is None else str(self.data_cache),
        }
        log = open(log_path, "ab")  # noqa: SIM115 - closed when the child ends
        # a session of its own: a Ctrl-C in the terminal reaches the study, which tells each run once
        process = subprocess.Popen([sys.executable, "-m", "ga_nas.study.child"], stdin=subprocess.PIPE, stdout=log,
                                   stderr=subprocess.STDOUT, start_new_session=True)
        assert process.stdin is not None
        process.stdin.write(json.dumps(request).encode())
        process.stdin.close()
        return _Child(job, process, result_path, log)

    def _finished(self, child: _Child) -> None:
        child.log.close()
        try:
            result = json.loads(child.result_path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            result = {"status": "crashed", "exit": child.process.returncode}
        with contextlib.suppress(CheckpointError, OSError):
            self.progress.on_run_end(child.job.label, run_status(child.job.run_dir))
        status = result.get("status")
        if status == "stopped":
            self.outcome.stopped = True
        elif status == "error" and self.outcome.error is None:
            kind = getattr(error_types, str(result.get("type")), GaNasError)
            kind = kind if isinstance(kind, type) and issubclass(kind, GaNasError) else GaNasError
            self.outcome.error = kind(f"{child.job.label}: {result.get('message')}")
        elif status != "finished" and self.outcome.error is None:
            self.outcome.error = GaNasError(
                f"{child.job.label}: its process ended with status {child.process.returncode} "
                f"without finishing; see {self.logs(child.job.run_dir)}")

    @contextlib.contextmanager
    def _forward_signals(self) -> Iterator[None]:
        if threading.current_thread() is not threading.main_thread():
            yield
            return

        def handler(signum: int, frame: Any) -> None:
            self.signals += 1
            self.outcome.stopped = True
            if self.signals == 1:
                self.progress.message(f"{signal.Signals(signum).name}: the running runs stop after their "
                                      "running evaluations (press Ctrl-C again to abort them)")
            for child in self.running:  # the first: stop at a safe point; a second SIGINT: abort
                with contextlib.suppress(ProcessLookupError):
                    child.process.send_signal(signal.SIGTERM if self.signals == 1 else signal.SIGINT)

        old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for s, h in old.items():
                signal.signal(s, h)
            for child in self.running:  # an exception in the study itself: the runs stop too
                with contextlib.suppress(ProcessLookupError):
                    child.process.send_signal(signal.SIGTERM)
