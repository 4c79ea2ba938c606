"""Worker processes live no longer than their run, and leave signals to it.

A worker of a run has no use once the run's main process is gone: it would keep its memory (the
training data, torch) and its CPU, reparented to PID 1, for as long as its task takes or forever.
So every worker, as it starts:

- asks the kernel for SIGKILL when its parent dies (Linux ``prctl(PR_SET_PDEATHSIG)``), then
  checks that the parent did not die before that request (the race the man page warns of);
- runs a watchdog thread that polls the parent's pid (for other systems, and as a second line);
- ignores SIGINT and SIGTERM. A Ctrl-C in a terminal, or ``timeout``/``kill -- -PGID``, signals
  the whole process group; the main process decides what happens to the workers (the run stops
  at a safe point, or kills them), rather than each worker dying half-started
  (``Fatal Python error: init_import_site``) or mid-task.

The workers are started with SIGINT and SIGTERM blocked (:func:`signals_blocked` around the
spawn; the mask is inherited across fork and exec), so that a signal that lands while Python
starts up in the worker waits until :func:`bind_worker_to_parent` has set it to be ignored.

A loky worker that its run closes ends without Python's finalisation (:func:`end_without_finalising`):
its worker loop and multiprocessing's clean-up have run by then, and tearing down torch's modules
took 0.6-0.7 s per worker (measured on a 2-core AMD EPYC), paid at the end of every run.

The binding is the first thing a worker does with what its parent sent: the initializer is a
:class:`BoundInitializer`, which the worker unpickles (binding itself) before the initializer's
arguments, the run's data and evaluator, whose unpickling imports torch (seconds and some
600 MB). A kill of the main process while its workers start thus takes them at once, not after
their start.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator

#: How often the watchdog looks for its parent [s].
WATCHDOG_S = 0.5

_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_PR_SET_PDEATHSIG = 1


@contextlib.contextmanager
def signals_blocked() -> Iterator[None]:
    """Block SIGINT and SIGTERM in this thread (and so in processes spawned meanwhile)."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - Windows
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class BoundInitializer:
    """A worker's initializer that binds the worker to ``parent_pid`` as soon as it is unpickled
    (:func:`bind_worker_to_parent`), then calls ``module.name(*args)`` (imported only then)."""

    def __init__(self, parent_pid: int, module: str, name: str) -> None:
        self.parent_pid, self.module, self.name = parent_pid, module, name

    def __reduce__(self) -> tuple[object, ...]:
        return _bound, (self.parent_pid, self.module, self.name)

    def __call__(self, *args: object) -> object:
        import importlib

        return getattr(importlib.import_module(self.module), self.name)(*args)


def _bound(parent_pid: int, module: str, name: str) -> BoundInitializer:
    """Unpickling a :class:`BoundInitializer`: in the worker, before anything heavy."""
    bind_worker_to_parent(parent_pid)
    return BoundInitializer(parent_pid, module, name)


_bound_to: int | None = None


def bind_worker_to_parent(parent_pid: int) -> None:
    """In a worker: die with ``parent_pid``, and leave SIGINT/SIGTERM to it (module docstring).
    A second call (the initializer after its unpickling) does nothing."""
    global _bound_to
    if _bound_to == parent_pid:
        return
    _bound_to = parent_pid
    for signum in _STOP_SIGNALS:
        signal.signal(signum, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)  # pending ones are dropped: ignored
    _set_parent_death_signal()
    if os.getppid() != parent_pid:  # the parent died before the request above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), name="ga-nas-parent-watchdog", daemon=True).start()


def end_without_finalising() -> None:
    """In a worker: when its interpreter finalises (``sys.exit`` after multiprocessing's
    ``_bootstrap``, which has run the worker loop, its finalizers and thread joins and flushed the
    standard streams), flush the streams and the log handlers and leave with ``os._exit(0)``,
    skipping the teardown of the imported modules and the exit handlers registered before this
    one. A worker that crashes or is killed never gets here, so its exit status is unchanged; one
    whose worker loop itself raised (a loky failure, reported to the pool before) ends with 0."""
    import atexit

    atexit.register(_exit_now)


def _exit_now() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):  # pragma: no cover - closed or broken
            pass
    logging = sys.modules.get("logging")
    if logging is not None:
        logging.shutdown()
    os._exit(0)


def signal_when_parent_dies(parent_pid: int, signum: int = signal.SIGTERM) -> None:
    """In a process that runs a whole run for a parent (a study's run): receive ``signum`` when
    ``parent_pid`` dies (the kernel's request, and the watchdog), so that the run stops at a
    safe point instead of going on alone or dying half-written. Signals stay as they are."""
    _set_parent_death_signal(signum)
    if os.getppid() != parent_pid:
        os.kill(os.getpid(), signum)
    threading.Thread(target=_watch_parent, args=(parent_pid, signum), name="ga-nas-parent-watchdog",
                     daemon=True).start()


def _set_parent_death_signal(signum: int = signal.SIGKILL) -> None:
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signum), 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - the watchdog still works
        pass


def _watch_parent(parent_pid: int, signum: int | None = None) -> None:
    import time

    while True:
        time.sleep(WATCHDOG_S)
        if os.getppid() != parent_pid:
            if signum is None:
                os._exit(1)
            os.kill(os.getpid(), signum)
            return
