"""Fault-isolating worker pools: joblib's process executor (loky) on one machine, Dask on many.

Both pools run ``fn(payload, context)`` for a stream of tasks and yield one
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
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

from ga_nas.runner.lifetime import bind_worker_to_parent, signals_blocked

#: Environment of every worker process: one thread each for BLAS/OpenMP, so that results do
#: not depend on thread counts and two workers do not fight over the cores.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}

TaskFn = Callable[[Any, Any], Any]

#: Longest wait between checks of the time limits and of a stop request [s].
POLL_S = 0.25


@dataclass(frozen=True)
class TaskOutcome:
    """What became of one task after all its attempts.

    ``ok`` with ``value`` set, or not ``ok`` with ``error`` (a one-line reason); ``failures``
    holds the reason of every failed attempt (also for a task that finally succeeded).
    """

    task_id: str
    ok: bool
    value: Any = None
    error: str | None = None
    attempts: int = 1
    failures: tuple[str, ...] = ()
    worker: str = ""
    time_s: float = 0.0


@dataclass
class _Pending:
    task_id: str
    payload: Any
    attempt: int = 1
    failures: list[str] = field(default_factory=list)


@dataclass
class _Running:
    item: _Pending
    future: Any
    started: float


class _SlotPool:
    """The scheduling loop shared by the pools: slots, deadlines, retries."""

    timeout_s: float | None
    retries: int

    def __init__(self, *, timeout_s: float | None, retries: int) -> None:
        if timeout_s is not None and timeout_s <= 0:
            raise ValueError("timeout_s must be > 0")
        if retries < 0:
            raise ValueError("retries must be >= 0")
        self.timeout_s = timeout_s
        self.retries = retries

    # backend hooks
    def _n_slots(self) -> int:
        raise NotImplementedError

    def _slot_ready(self, slot: int) -> bool:
        """Whether the slot's worker is up; a slot may start its worker here and say no."""
        return True

    def _starting(self) -> list[Any]:
        """Futures that complete when a starting worker is up (woken on, like task futures)."""
        return []

    def _submit(self, slot: int, fn: TaskFn, payload: Any) -> Any:
        raise NotImplementedError

    def _wait_any(self, futures: list[Any], timeout: float | None) -> None:
        raise NotImplementedError

    def _collect(self, slot: int, future: Any) -> tuple[bool, Any, str | None]:
        """``(True, (value, worker), "")`` or ``(False, None, reason)`` for a finished future.

        A reason of ``None`` means the task was lost through no fault of its own (its worker was
        restarted because of another task): it runs again without using up an attempt.
        """
        raise NotImplementedError

    def _stop(self, slot: int, future: Any) -> None:
        """Stop a task that ran past its time limit."""
        raise NotImplementedError

    def map(
        self, fn: TaskFn, tasks: Iterable[tuple[str, Any]], *, stop: Callable[[], bool] | None = None
    ) -> Iterator[TaskOutcome]:
        """Yield an outcome per task as each finishes.

        ``stop``: polled between events; once it returns true no further task is started, the
        running ones are awaited, and the tasks never started are not reported.
        """
        queue: deque[_Pending] = deque(_Pending(tid, payload) for tid, payload in tasks)
        slots: list[_Running | None] = [None] * self._n_slots()
        while (queue and not (stop and stop())) or any(slots):
            for i in range(len(slots)):
                if slots[i] is None and queue and not (stop and stop()) and self._slot_ready(i):
                    item = queue.popleft()
                    slots[i] = _Running(item, self._submit(i, fn, item.payload), time.monotonic())
            busy = [i for i, run in enumerate(slots) if run is not None]
            waiting = [slots[i].future for i in busy] + self._starting()
            self._wait_any(waiting, self._wait_time([slots[i] for i in busy]))
            now = time.monotonic()
            for i in busy:
                run = slots[i]
                assert run is not None
                if run.future.done():
                    slots[i] = None
                    ok, value, reason = self._collect(i, run.future)
                    if not ok and reason is None:  # lost through no fault of its own: run it again
                        queue.appendleft(run.item)
                        continue
                    if ok:
                        result, worker = value
                        yield TaskOutcome(
                            run.item.task_id, True, result, attempts=run.item.attempt,
                            failures=tuple(run.item.failures), worker=worker, time_s=now - run.started,
                        )
                        continue
                elif self.timeout_s is not None and now - run.started > self.timeout_s:
                    slots[i] = None
                    self._stop(i, run.future)
                    reason = f"ran past the time limit of {self.timeout_s:g} s"
                else:
                    continue
                failures = [*run.item.failures, reason]
                if run.item.attempt <= self.retries:
                    queue.appendleft(_Pending(run.item.task_id, run.item.payload, run.item.attempt + 1, failures))
                else:
                    yield TaskOutcome(
                        run.item.task_id, False, error=reason, attempts=run.item.attempt,
                        failures=tuple(failures), time_s=now - run.started,
                    )

    def _wait_time(self, running: list[_Running]) -> float | None:
        # Wake up at least every POLL_S, so that a stop request is seen while tasks run.
        if self.timeout_s is None or not running:
            return POLL_S
        now = time.monotonic()
        return max(0.01, min(POLL_S, *(self.timeout_s - (now - r.started) for r in running)))

    def close(self) -> None:
        raise NotImplementedError

    def abort(self) -> None:
        """Stop everything now (an interrupt): running tasks are killed, not awaited."""
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc: object) -> None:
        if exc_type is not None:
            self.abort()
        else:
            self.close()


# ---------------------------------------------------------------------------------------------
# loky (joblib)
# ---------------------------------------------------------------------------------------------
_CONTEXT: Any = None


def _install_context(context: Any, parent_pid: int | None = None) -> None:
    global _CONTEXT
    if parent_pid is not None:
        bind_worker_to_parent(parent_pid)
    _CONTEXT = context
    _one_torch_thread()


def _one_torch_thread() -> None:
    import sys

    torch = sys.modules.get("torch")
    if torch is not None and torch.get_num_threads() != 1:
        torch.set_num_threads(1)


def _ping() -> int:
    return os.getpid()


def _loky_call(fn: TaskFn, payload: Any) -> tuple[Any, str]:
    _one_torch_thread()
    return fn(payload, _CONTEXT), f"loky:pid{os.getpid()}"


class LokyPool(_SlotPool):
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
            self._executors[slot] = ProcessPoolExecutor(
                max_workers=1,
                initializer=_install_context,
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
            return False, None, _raised(exc)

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


class InlinePool(_SlotPool):
    """Runs tasks one by one in this process. Exceptions are retried; crashes and hangs are not caught."""

    def __init__(self, context: Any, *, retries: int = 0) -> None:
        super().__init__(timeout_s=None, retries=retries)
        self.context = context

    def _n_slots(self) -> int:
        return 1

    def _submit(self, slot: int, fn: TaskFn, payload: Any) -> Any:
        import torch

        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # the same arithmetic as in the worker processes
        try:
            return _Done(fn, payload, self.context)
        finally:
            torch.set_num_threads(threads)

    def _wait_any(self, futures: list[Any], timeout: float | None) -> None:
        return None

    def _collect(self, slot: int, future: Any) -> tuple[bool, Any, str]:
        if future._exc is not None:
            return False, None, _raised(future._exc)
        return True, future._result, ""

    def _stop(self, slot: int, future: Any) -> None:  # pragma: no cover - no time limit inline
        return None

    def close(self) -> None:
        return None


def _raised(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return f"raised {type(exc).__name__}" + (f": {text}" if text else "")


def _exit_detail(exc: BaseException) -> str:
    match = re.search(r"exit codes of the workers are \{([^}]*)\}", str(exc))
    return f"exit code {match.group(1)}" if match else type(exc).__name__


from ga_nas.runner.dask_pool import DaskPool  # noqa: E402  (it builds on _SlotPool above)

__all__ = ["DaskPool", "InlinePool", "LokyPool", "TaskOutcome"]
