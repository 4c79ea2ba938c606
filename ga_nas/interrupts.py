"""Signal handlers that raise, and the one place where Python drops what they raise.

The command's early Ctrl-C/SIGTERM handler (:mod:`ga_nas.cli.app`) and a run's abort
(:mod:`ga_nas.runner.signals`) raise an exception from the signal handler, at whatever bytecode
the main thread is running. When that is inside a finalizer (``__del__``, a weakref callback, a
garbage-collector callback: many run while torch and its libraries import), Python cannot
propagate the exception: it prints "Exception ignored in ..." with a traceback and goes on, and
the signal is lost (the command carried on to the end, exit 0, the user's Ctrl-C ignored).

:func:`redeliver_swallowed_interrupts` installs a ``sys.unraisablehook`` that, for such an
interrupt, prints nothing and has the same signal sent again a tenth of a second later, from a
timer thread: its handler runs once more, at the main thread's next bytecode, by then outside the
finalizer, where the exception propagates as it should. (Not from the hook itself: Python runs a
handler as soon as a signal is raised or sent from the main thread, which would raise inside the
hook and be dropped again; and not sooner: with a delay of 1 ms, a loaded machine delivered the
signal while the hook was still starting the timer, inside the hook.) Other unraisable
exceptions go to the hook found.

C code can drop it too, without a word: seen under load, a SIGTERM 0.3 s after ``ga-nas run``
started whose handler ran while ``compile()`` compiled a module for an import (the last Python
frame of its stack); the exception it raised never arrived, and the run went on to its end, exit 0
(2 of 15 runs of the test beside a test run; 1 of 8 and 1 of 16 tries of a reproduction under
load). A raising handler therefore notes its signal first (:func:`note_raised`); the command's top level takes it (:func:`note_taken`) when the exception
arrives, and a run, before it loads anything, aborts on an interrupt that was raised and never
arrived (:func:`dropped_interrupt`, :func:`ga_nas.runner.signals.stop_on_signals`).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator
from typing import Any

#: Redeliveries before an interrupt is left to the previous hook (a main thread that is in a
#: finalizer every time its handler runs; not seen, but no loop without an end).
MAX_REDELIVERIES = 100
#: Seconds after the hook starts the timer that the signal is sent again (long enough for the
#: hook to have returned on a loaded machine, short against a person's wait).
REDELIVERY_DELAY_S = 0.1


_raised: list[int] = []  # the signal of an interrupt raised by a handler and not taken since


def note_raised(signum: int) -> None:
    """A signal handler is about to raise an interrupt for ``signum``."""
    _raised[:] = [int(signum)]


def note_taken() -> None:
    """The interrupt arrived where it is handled (the command's top level)."""
    _raised.clear()


def dropped_interrupt() -> int | None:
    """The signal of an interrupt that a handler raised and that never arrived (dropped by the
    code it was raised in), taking it; ``None`` when there is none."""
    signum = _raised[0] if _raised else None
    _raised.clear()
    return signum


def signal_number(exc: BaseException) -> int:
    """The signal an interrupt exception carries as its first argument (SIGINT when none)."""
    first = exc.args[0] if exc.args else None
    return first if isinstance(first, int) and not isinstance(first, bool) else int(signal.SIGINT)


@contextlib.contextmanager
def redeliver_swallowed_interrupts(*kinds: type[BaseException]) -> Iterator[None]:
    """While the block runs, an exception of ``kinds`` (default: KeyboardInterrupt) that Python
    would drop in a finalizer raises its signal again (:func:`signal_number`) instead."""
    kinds = kinds or (KeyboardInterrupt,)
    previous = sys.unraisablehook
    redelivered = 0

    def send_later(signum: int) -> None:
        timer = threading.Timer(REDELIVERY_DELAY_S, os.kill, (os.getpid(), signum))
        timer.daemon = True
        timer.start()

    def hook(unraisable: Any) -> None:
        nonlocal redelivered
        exc = unraisable.exc_value
        if isinstance(exc, kinds):
            signum = signal_number(exc)
            while redelivered < MAX_REDELIVERIES:
                redelivered += 1
                try:
                    send_later(signum)
                    return
                except kinds:  # the signal sent before came back while this hook ran: again
                    continue
        previous(unraisable)

    sys.unraisablehook = hook
    try:
        yield
    finally:
        sys.unraisablehook = previous
