"""The files a run writes after each generation: ``history.csv``, ``generations.json``,
``pareto.csv`` and the checkpoint, in that order (the checkpoint last: a run killed before it
resumes from the previous one and writes the others again, to the same content)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from ga_nas.atomic import atomic_write_json
from ga_nas.runner.pareto import write_run_pareto
from ga_nas.storage import RunDirectory
from ga_nas.storage.history import GenerationRow, write_history
from ga_nas.storage.populations import Population
from ga_nas.storage.records import EvaluationRecord
from ga_nas.storage.run_info import RunState


class RunFiles:
    """Writes a run directory's per-generation files (the session decides their content)."""

    def __init__(self, rd: RunDirectory, *, objectives: Sequence[str], keep_checkpoints: int) -> None:
        self.rd = rd
        self.objectives = tuple(objectives)
        self.checkpoints = rd.checkpoints(keep=keep_checkpoints)

    def tables(self, history: Sequence[GenerationRow], populations: Sequence[Population],
               records: Iterable[EvaluationRecord]) -> list[Any]:
        """history.csv, generations.json and pareto.csv; returns the Pareto front's members."""
        write_history(self.rd.history_path, list(history))
        atomic_write_json(self.rd.generations_path, [p.to_json() for p in populations], indent=None)
        return write_run_pareto(self.rd.pareto_path, records, self.objectives)

    def checkpoint(self, generation: int, state: RunState) -> None:
        self.checkpoints.save(generation, state.to_json())


__all__ = ["RunFiles"]
