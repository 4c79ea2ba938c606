"""The scheduling loop every fault-isolating worker pool shares (:class:`SlotPool`), what a
task comes back as (:class:`TaskOutcome`) and what every worker process is given (one thread
each, the resource trackers kept quiet): the base of the loky and inline pools
(:mod:`ga_nas.runner.pool`) and of the Dask pool (:mod:`ga_nas.runner.dask_pool`), so that
neither of those imports the other.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

#: Environment of every worker process: one thread each for BLAS/OpenMP, so that results do
#: not depend on thread counts and two workers do not fight over the cores.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}

TaskFn = Callable[[Any, Any], Any]

#: Longest wait between checks of the time limits and of a stop request [s].
POLL_S = 0.25

#: The resource trackers (processes of their own, loky's and the standard library's) warn, as
#: they end after this process, about the semaphores of workers killed by an abort (a full disk,
#: a second Ctrl-C) and clean them up; their lines would follow the one ``ga-nas: error:`` line.
#: They are started with this process's ``-W`` options (``sys.warnoptions``): these keep them quiet.
TRACKER_WARNING_FILTERS = (
    "ignore::UserWarning:joblib.externals.loky.backend.resource_tracker",
    "ignore::UserWarning:multiprocessing.resource_tracker",
)


def quiet_resource_trackers() -> None:
    """Pass :data:`TRACKER_WARNING_FILTERS` to the resource trackers started from now on."""
    import sys

    for option in TRACKER_WARNING_FILTERS:
        if option not in sys.warnoptions:
            sys.warnoptions.append(option)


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
    lost: int = 0  # times its worker left the cluster while it ran (see SlotPool.lost_reruns)


@dataclass
class _Running:
    item: _Pending
    future: Any
    started: float


class SlotPool:
    """The scheduling loop shared by the pools: slots, deadlines, retries.

    A task whose worker leaves while the task runs (:meth:`_worker_lost`: a cluster worker
    killed or shut down from outside) runs again on another worker at once, without using up an
    attempt, up to ``lost_reruns`` times; after that each loss is a failed attempt.
    """

    timeout_s: float | None
    retries: int
    lost_reruns: int = 0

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

    def _worker_lost(self, slot: int, future: Any) -> bool:
        """Whether the worker running the slot's unfinished task has gone (the task will never end)."""
        return False

    def _forget(self, slot: int, future: Any) -> None:
        """Drop the task of a lost worker (:meth:`_worker_lost`)."""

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
                elif self._worker_lost(i, run.future):
                    slots[i] = None
                    self._forget(i, run.future)
                    run.item.lost += 1
                    if run.item.lost <= self.lost_reruns:  # not the task's fault: at once, elsewhere
                        queue.appendleft(run.item)
                        continue
                    reason = f"worker process died (its worker left the cluster, {run.item.lost} time(s))"
                elif self.timeout_s is not None and now - run.started > self.timeout_s:
                    slots[i] = None
                    self._stop(i, run.future)
                    reason = f"ran past the time limit of {self.timeout_s:g} s"
                else:
                    continue
                failures = [*run.item.failures, reason]
                if run.item.attempt <= self.retries:
                    queue.appendleft(_Pending(run.item.task_id, run.item.payload, run.item.attempt + 1, failures,
                                              run.item.lost))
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


def one_torch_thread() -> None:
    import sys

    torch = sys.modules.get("torch")
    if torch is not None and torch.get_num_threads() != 1:
        torch.set_num_threads(1)


def raised(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return f"raised {type(exc).__name__}" + (f": {text}" if text else "")


__all__ = ["POLL_S", "TRACKER_WARNING_FILTERS", "WORKER_ENV", "SlotPool", "TaskFn", "TaskOutcome", "one_torch_thread",
           "quiet_resource_trackers", "raised"]
