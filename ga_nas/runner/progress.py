"""What a run reports while it goes (:class:`Progress`) and when it ends (:class:`RunSummary`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from ga_nas.storage.history import GenerationRow
from ga_nas.storage.records import EvaluationRecord, RunStatus


class Progress(Protocol):
    """What a run reports while it goes (the CLI draws a progress display from it).

    ``message`` texts may name options with :func:`ga_nas.errors.option` markers; a display
    renders them (:func:`ga_nas.errors.render_options`).
    """

    def on_generation_start(self, generation: int, n_generations: int, n_evaluations: int) -> None: ...

    def on_evaluation(self, record: EvaluationRecord) -> None: ...

    def on_generation_end(self, row: GenerationRow) -> None: ...

    def message(self, text: str) -> None: ...


class Silent:
    """A :class:`Progress` that shows nothing."""

    def on_generation_start(self, generation: int, n_generations: int, n_evaluations: int) -> None:
        pass

    def on_evaluation(self, record: EvaluationRecord) -> None:
        pass

    def on_generation_end(self, row: GenerationRow) -> None:
        pass

    def message(self, text: str) -> None:
        pass


@dataclass(frozen=True)
class RunSummary:
    """How a run (or the part of it that one command ran) ended.

    ``status``: finished or stopped; ``best``: the best record (``None`` before any); ``history``:
    every finished generation's row (empty for a finished run that a resume left as it was).
    """

    run_dir: Path
    status: RunStatus
    stop_reason: str | None
    generations: int
    evaluations: int
    best: EvaluationRecord | None
    history: list[GenerationRow] = field(default_factory=list)
