"""Ctrl-C and SIGTERM during a run: a request to stop at the next safe point."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from ga_nas.interrupts import dropped_interrupt, redeliver_swallowed_interrupts
from ga_nas.runner.progress import Progress


class Aborted(KeyboardInterrupt):
    """A signal that ends the command at once (caught as a KeyboardInterrupt); its argument, where
    a handler raised it, is the signal's number.

    A subclass, not KeyboardInterrupt itself: CPython remembers a bare KeyboardInterrupt that
    passes through the ``exec``/``eval`` of a string (an import making a dataclass or a
    namedtuple) and, however the program handled it, ends the process by SIGINT at exit
    (status -2 instead of the documented 130).
    """


@dataclass
class StopFlag:
    """Set when the run was asked to stop (read by the loop between evaluations).

    ``abort_at_once``: true while nothing has been written yet (the data is read or generated,
    the preflight runs): a signal then ends the command at once (KeyboardInterrupt) instead of
    waiting for a safe point that is tens of seconds of data generation away.
    """

    requested: bool = False
    abort_at_once: bool = False


@contextlib.contextmanager
def stop_on_signals(stop: StopFlag, progress: Progress) -> Iterator[None]:
    """SIGINT/SIGTERM -> stop at the next safe point; a second SIGINT aborts at once.

    Installed before the data is loaded, so that a signal at any moment of a run is handled;
    before anything is written (``stop.abort_at_once``) it aborts at once (KeyboardInterrupt:
    nothing written), after that it is a stop request. An interrupt that the command's own
    handler raised earlier and that never arrived (dropped by C code,
    :func:`ga_nas.interrupts.dropped_interrupt`) aborts it on entry.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    dropped = dropped_interrupt()
    if dropped is not None:  # the command's interrupt, raised before and dropped on its way
        stop.requested = True
        raise Aborted(dropped)

    def handler(signum: int, frame: Any) -> None:
        if stop.abort_at_once or (stop.requested and signum == signal.SIGINT):
            stop.requested = True
            raise Aborted(signum)
        stop.requested = True
        progress.message(
            f"{signal.Signals(signum).name}: stopping after the running evaluations "
            "(press Ctrl-C again to abort them)"
        )

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with redeliver_swallowed_interrupts(Aborted):  # raised inside a finalizer: sent again
            yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def maybe_stop_on_signals(stop: StopFlag, progress: Progress, handle: bool) -> contextlib.AbstractContextManager[None]:
    return stop_on_signals(stop, progress) if handle else contextlib.nullcontext()
