"""Command-line interface (typer).

``main`` is light to import: the console script imports it first, and a Ctrl-C or SIGTERM while
the command's modules load (typer, torch: about a second) must end as one line and a documented
status (130), not a traceback or a silent 143.
"""

from __future__ import annotations

import os
import signal
import sys


def _interrupted_early(signum, frame):  # pragma: no cover - timing
    # Before the command has started, nothing is written: end quietly, as documented (130).
    os.write(2, f"ga-nas: interrupted ({signal.Signals(signum).name}) before the command started; "
                "nothing was written\n".encode())
    os._exit(130)


def _is_the_command() -> bool:
    """Whether this process is the ``ga-nas`` command (the console script, ``python -m ga_nas.cli``),
    not a Python program that imports the CLI (whose signals are its own)."""
    first = sys.argv[0] if sys.argv else ""
    return first == "-m" or os.path.basename(first) in ("ga-nas", "ga-nas.exe")


if __name__ == "ga_nas.cli" and _is_the_command():
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupted_early)
    # until ga_nas.cli.app.main installs its own; not in a worker process that re-imports the
    # console script (multiprocessing's spawn), whose parent ends it with SIGTERM
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL and __import__("multiprocessing").parent_process() is None:
        signal.signal(signal.SIGTERM, _interrupted_early)

from collections.abc import Sequence  # noqa: E402 - after the guard
from typing import Any  # noqa: E402


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of the ``ga-nas`` console script (see :func:`ga_nas.cli.app.main`)."""
    if argv is None:  # the command itself (not a call from Python): compute with the pinned kernels
        from ga_nas.machine import reexec_pinned

        reexec_pinned()
    try:
        from ga_nas.cli.app import main as app_main
    except KeyboardInterrupt:
        print("ga-nas: interrupted", file=sys.stderr)
        sys.exit(130)
    if signal.getsignal(signal.SIGINT) is _interrupted_early:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # from here: KeyboardInterrupt, handled by app.main
    try:
        app_main(argv)
    finally:  # app.main restores what it found: the early guard, which is for the start only
        if signal.getsignal(signal.SIGTERM) is _interrupted_early:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)


def __getattr__(name: str) -> Any:
    if name == "app":
        from ga_nas.cli.app import app

        return app
    raise AttributeError(f"module 'ga_nas.cli' has no attribute {name!r}")


__all__ = ["app", "main"]
