"""Fault-isolating worker pools: joblib's process executor (loky) on one machine, Dask on many.

Both pools (and the Dask pool, :mod:`ga_nas.runner.dask_pool`) run ``fn(payload, context)`` for a stream of tasks and yield one
:class:`TaskOutcome` per task as it finishes. A task that raises, kills its worker, or runs past
``timeout_s`` is tried again up to ``retries`` times and then reported as failed; the other tasks
are not disturbed. The heavy shared ``context`` (the training data and the evaluator) is shipped
to each worker once, not with every task.

Why not one ``joblib.Parallel`` call per generation: when a worker dies (a segfault, an
``os._exit``, the out-of-memory killer) loky marks the whole executor broken and fails *every*
pending task, so the culprit cannot be told from the innocent, and ``Parallel``'s timeout aborts
the whole batch. A GA run must retry exactly the member that failed and go on. So each loky
worker slot is its own single-process executor: a failure is attributable to its task, a task
past its time limit is stopped by killing just that slot's process, and the slot starts afresh.
With Dask, at most one task per worker thread is in flight, so a task's time is counted from
(about) when it starts; a task past its limit is cancelled and its worker restarted.
"""

from __future__ import annotations

import os
import re
from typing import Any

from ga_nas.runner.lifetime import (
    BoundInitializer,
    bind_worker_to_parent,
    end_without_finalising,
    signals_blocked,
)
from ga_nas.runner.slots import (
    WORKER_ENV,
    SlotPool,
    TaskFn,
    TaskOutcome,
    one_torch_thread,
    quiet_resource_trackers,
    raised,
)

# ---------------------------------------------------------------------------------------------
# loky (joblib)
# ---------------------------------------------------------------------------------------------
_CONTEXT: Any = None


def _install_context(context: Any, parent_pid: int | None = None) -> None:
    global _CONTEXT
    if parent_pid is not None:
        bind_worker_to_parent(parent_pid)
    _CONTEXT = context
    one_torch_thread()
    end_without_finalising()  # after the context's unpickling imported torch: see lifetime


def _ping() -> int:
    return os.getpid()


def _loky_call(fn: TaskFn, payload: Any) -> tuple[Any, str]:
    one_torch_thread()
    return fn(payload, _CONTEXT), f"loky:pid{os.getpid()}"


class LokyPool(SlotPool):
    """``n_workers`` single-process loky executors (see the module docstring for why)."""

    def __init__(self, n_workers: int, context: Any, *, timeout_s: float | None = None, retries: int = 0) -> None:
        super().__init__(timeout_s=timeout_s, retries=retries)
        if n_workers < 1:
            raise ValueError("n_workers must be >= 1")
        self.n_workers = n_workers
        self.context = context
        self._executors: list[Any] = [None] * n_workers
        self._pings: dict[int, Any] = {}

    def _n_slots(self) -> int:
        return self.n_workers

    def _slot_ready(self, slot: int) -> bool:
        # A task's time limit must not include the start of its worker process (spawning
        # Python and importing torch takes seconds on a busy machine), so a new worker first
        # runs an empty task; real tasks go to it once that has come back.
        ping = self._pings.get(slot)
        if ping is None:
            with signals_blocked():  # the worker starts with them blocked: see ga_nas.runner.lifetime
                self._pings[slot] = ping = self._executor(slot).submit(_ping)
        if not ping.done():
            return False
        try:
            ping.result()
        except Exception:  # the worker failed to start: try a fresh one
            self._discard(slot)
            return False
        return True

    def _starting(self) -> list[Any]:
        return [f for f in self._pings.values() if not f.done()]

    def _executor(self, slot: int):
        from joblib.externals.loky import ProcessPoolExecutor

        if self._executors[slot] is None:
            quiet_resource_trackers()  # before loky starts its tracker with the first executor
            self._executors[slot] = ProcessPoolExecutor(
                max_workers=1,
                # bound to this process as soon as it is unpickled, before the context: see lifetime
                initializer=BoundInitializer(os.getpid(), __name__, "_install_context"),
                initargs=(self.context, os.getpid()),
                env=WORKER_ENV,
                timeout=None,  # keep the worker alive between tasks
            )
        return self._executors[slot]

    def _discard(self, slot: int) -> None:
        executor = self._executors[slot]
        self._executors[slot] = None
        self._pings.pop(slot, None)
        if executor is not None:
            try:
                executor.shutdown(wait=False, kill_workers=True)
            except Exception:  # pragma: no cover - already broken
                pass

    def _submit(self, slot: int, fn: TaskFn, payload: Any) -> Any:
        from joblib.externals.loky.process_executor import BrokenProcessPool

        try:
            with signals_blocked():
                return self._executor(slot).submit(_loky_call, fn, payload)
        except BrokenProcessPool:
            self._discard(slot)
            with signals_blocked():
                return self._executor(slot).submit(_loky_call, fn, payload)

    def _wait_any(self, futures: list[Any], timeout: float | None) -> None:
        from concurrent.futures import FIRST_COMPLETED, wait

        wait(futures, timeout=timeout, return_when=FIRST_COMPLETED)

    def _collect(self, slot: int, future: Any) -> tuple[bool, Any, str]:
        from joblib.externals.loky.process_executor import BrokenProcessPool

        try:
            return True, future.result(), ""
        except BrokenProcessPool as exc:
            self._discard(slot)
            return False, None, f"worker process died ({_exit_detail(exc)})"
        except BaseException as exc:  # raised inside the task
            return False, None, raised(exc)

    def _stop(self, slot: int, future: Any) -> None:
        self._discard(slot)  # killing the process is the only way to stop a running task

    def close(self) -> None:
        for slot, executor in enumerate(self._executors):
            if executor is None:
                continue
            ping = self._pings.get(slot)
            if ping is not None and not ping.done():
                self._discard(slot)  # still starting (a stop request): do not wait for its start
                continue
            executor.shutdown(wait=True)
            self._executors[slot] = None

    def abort(self) -> None:
        for slot in range(self.n_workers):
            self._discard(slot)


# ---------------------------------------------------------------------------------------------
# in-process (debugging; no fault isolation, no time limit)
# ---------------------------------------------------------------------------------------------
class _Done:
    def __init__(self, fn: TaskFn, payload: Any, context: Any) -> None:
        try:
            self._result = (fn(payload, context), f"inline:pid{os.getpid()}")
            self._exc = None
        except Exception as exc:
            self._result, self._exc = None, exc

    def done(self) -> bool:
        return True


class InlinePool(SlotPool):
    """Runs tasks one by one in this process. Exceptions are retried; crashes and hangs are not caught."""

    def __init__(self, context: Any, *, retries: int = 0) -> None:
        super().__init__(timeout_s=None, retries=retries)
        self.context = context

    def _n_slots(self) -> int:
        return 1

    def _submit(self, slot: int, fn: TaskFn, payload: Any) -> Any:
        from ga_nas.training.threads import compute_threads

        with compute_threads(1):  # as in the worker processes (torch and numpy's BLAS)
            return _Done(fn, payload, self.context)

    def _wait_any(self, futures: list[Any], timeout: float | None) -> None:
        return None

    def _collect(self, slot: int, future: Any) -> tuple[bool, Any, str]:
        if future._exc is not None:
            return False, None, raised(future._exc)
        return True, future._result, ""

    def _stop(self, slot: int, future: Any) -> None:  # pragma: no cover - no time limit inline
        return None

    def close(self) -> None:
        return None


def _exit_detail(exc: BaseException) -> str:
    match = re.search(r"exit codes of the workers are \{([^}]*)\}", str(exc))
    return f"exit code {match.group(1)}" if match else type(exc).__name__




__all__ = ["InlinePool", "LokyPool", "TaskOutcome"]
