"""What a run tells its progress display besides generations: the data phase and warnings.

A display (:class:`ga_nas.runner.progress.Progress`) may have ``on_data_start(text)`` and
``on_data_end(text)`` (a terminal shows a status while the data is generated); one without
them gets the same text through ``message``. Generating the data of a thesis run takes 10-20 s,
which is otherwise a blank screen or a silent log.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from ga_nas.config.run import DataConfig


def _call(progress: Any, method: str, text: str) -> None:
    hook = getattr(progress, method, None)
    if callable(hook):
        hook(text)
    else:
        progress.message(text)


def load_data_reported(progress: Any, data: DataConfig, load: Callable[[], Any]) -> Any:
    """``load()`` (the run's data), announced before and after when it is generated."""
    if data.generate is None:
        return load()
    name = getattr(data.generate, "name", "dataset")
    _call(progress, "on_data_start", f"generating data ({name}) ...")
    started = time.perf_counter()
    run_data = load()
    rows = ", ".join(f"{split} {n:,}" for split, n in run_data.n_rows.items())
    _call(progress, "on_data_end", f"generated data ({name}) in {time.perf_counter() - started:.1f} s: {rows} rows")
    return run_data


def report_warnings(progress: Any, warnings: list[str]) -> None:
    for text in warnings:
        progress.message(f"warning: {text}")
