"""Progress of ``ga-nas run`` / ``resume``: the live display on a terminal (:class:`RichProgress`)
and plain lines in a log, flushed as they happen.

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
            f"cached {row.cache_hits}  failed {row.failures}  epochs {row.epochs or 0}  {row.time_s:.1f} s  "
            f"elapsed {elapsed:.0f} s  "
            f"ETA {eta:.0f} s  best {row.best_key}"
        )

    def message(self, text: str) -> None:
        from ga_nas.cli.app import flag_of
        from ga_nas.errors import render_options

        self._line(render_options(text, flag_of))


class RichProgress:
    """The progress display of a run: generations done (with the run's ETA), evaluations done of
    the current generation's, the best fitness so far."""

    def __init__(self, enabled: bool = True) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.console = Console(stderr=True)
        self.enabled = enabled
        self.best = float("-inf")
        self._progress = Progress(
            TextColumn("{task.description:<12}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[info]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=self.console,
            disable=not enabled,
        )
        self._run: Any = None
        self._generation: Any = None

    def __enter__(self) -> RichProgress:
        self._progress.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self._progress.__exit__(*exc)

    def _best_text(self) -> str:
        return "best -" if self.best == float("-inf") else f"best {self.best:.5f}"

    def on_generation_start(self, generation: int, n_generations: int, n_evaluations: int) -> None:
        if self._run is None:
            self._run = self._progress.add_task("generations", total=n_generations, completed=generation,
                                                info=self._best_text())
        if self._generation is not None:
            self._progress.remove_task(self._generation)
        self._generation = self._progress.add_task(
            f"generation {generation}", total=max(n_evaluations, 1), completed=0 if n_evaluations else 1,
            info="evaluations",
        )

    def on_evaluation(self, record: EvaluationRecord) -> None:
        if not record.trained:
            self.console.print(f"[yellow]member {record.key} failed: {record.reason}[/]")
        self.best = max(self.best, record.fitness)
        self._progress.update(self._generation, advance=1)
        self._progress.update(self._run, info=self._best_text())

    def on_generation_end(self, row: GenerationRow) -> None:
        self.best = max(self.best, row.best_fitness_so_far)
        self._progress.update(self._run, advance=1, info=self._best_text())
        if self.enabled:
            self.console.print(
                f"generation {row.generation}: max {row.max_fitness:.5f}  mean {row.mean_fitness:.5f}  "
                f"new {row.n_new_keys}  cached {row.cache_hits}  trained {row.trainings}  failed {row.failures}  "
                f"epochs {row.epochs or 0}  {row.time_s:.1f} s  best {row.best_key}"
            )

    def message(self, text: str) -> None:
        from ga_nas.cli.app import flag_of
        from ga_nas.errors import render_options

        self.console.print(render_options(text, flag_of))

    def on_data_start(self, text: str) -> None:
        if self.enabled:
            self._data = self._progress.add_task(text, total=None, info="")

    def on_data_end(self, text: str) -> None:
        if self.enabled:
            self._progress.remove_task(self._data)
            self.console.print(text)


def make_progress(quiet: bool) -> Any:
    """Plain lines when standard output is not a terminal; else the live display on a terminal's
    standard error (nothing but messages with ``quiet``)."""
    if not quiet and not sys.stdout.isatty():
        return PlainProgress(sys.stdout)
    return RichProgress(enabled=not quiet and sys.stderr.isatty())
