"""Progress of ``ga-nas run`` / ``resume`` in a log: plain lines, flushed as they happen.

When standard output is not a terminal (``ga-nas run cfg.yaml > log``, ``| tee``), a
redrawn progress bar would be lost, so :class:`PlainProgress` writes one line per generation
(fitness, counts, time, the run's ETA), one when the data generation starts and ends, and one
per failed evaluation, each flushed at once. :func:`make_progress` picks the display.
"""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING, Any, TextIO

if TYPE_CHECKING:
    from ga_nas.storage.history import GenerationRow
    from ga_nas.storage.records import EvaluationRecord


class PlainProgress:
    """One plain line per event, flushed (for logs and pipes)."""

    def __init__(self, stream: TextIO | None = None) -> None:
        self.stream = stream if stream is not None else sys.stdout
        self._first: float | None = None
        self._done = 0
        self._total = 0

    def __enter__(self) -> PlainProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stream.flush()

    def _line(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def on_data_start(self, text: str) -> None:
        self._line(text)

    def on_data_end(self, text: str) -> None:
        self._line(text)

    def on_generation_start(self, generation: int, n_generations: int, n_evaluations: int) -> None:
        if self._first is None:
            self._first = time.perf_counter()
        self._total = n_generations

    def on_evaluation(self, record: EvaluationRecord) -> None:
        if not record.trained:
            self._line(f"member {record.key} failed: {record.reason}")

    def on_generation_end(self, row: GenerationRow) -> None:
        self._done += 1
        elapsed = time.perf_counter() - (self._first or time.perf_counter())
        generation = row.generation  # 0 is the random initial population
        remaining = max(self._total - (generation + 1), 0)
        eta = elapsed / self._done * remaining
        self._line(
            f"generation {generation} ({generation + 1} of {self._total}): max {row.max_fitness:.5f}  "
            f"mean {row.mean_fitness:.5f}  best so far {row.best_fitness_so_far:.5f}  new {row.n_new_keys}  "
            f"cached {row.cache_hits}  failed {row.failures}  {row.time_s:.1f} s  elapsed {elapsed:.0f} s  "
            f"ETA {eta:.0f} s  best {row.best_key}"
        )

    def message(self, text: str) -> None:
        from ga_nas.cli.app import flag_of
        from ga_nas.errors import render_options

        self._line(render_options(text, flag_of))


def make_progress(quiet: bool) -> Any:
    """Plain lines when standard output is not a terminal; else the live display on a terminal's
    standard error (nothing but messages with ``quiet``)."""
    from ga_nas.cli.run import RichProgress

    if not quiet and not sys.stdout.isatty():
        return PlainProgress(sys.stdout)
    return RichProgress(enabled=not quiet and sys.stderr.isatty())
