"""Ctrl-C and SIGTERM during a run: a request to stop at the next safe point."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from ga_nas.runner.progress import Progress


@dataclass
class StopFlag:
    """Set when the run was asked to stop (read by the loop between evaluations)."""

    requested: bool = False


@contextlib.contextmanager
def stop_on_signals(stop: StopFlag, progress: Progress) -> Iterator[None]:
    """SIGINT/SIGTERM -> stop at the next safe point; a second SIGINT aborts at once.

    Installed before the data is loaded, so that a signal at any moment of a run is a stop
    request (a run asked to stop before its directory exists writes nothing: KeyboardInterrupt).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        if stop.requested and signum == signal.SIGINT:
            raise KeyboardInterrupt
        stop.requested = True
        progress.message(
            f"{signal.Signals(signum).name}: stopping after the running evaluations "
            "(press Ctrl-C again to abort them)"
        )

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def maybe_stop_on_signals(stop: StopFlag, progress: Progress, handle: bool) -> contextlib.AbstractContextManager[None]:
    return stop_on_signals(stop, progress) if handle else contextlib.nullcontext()
