"""The networks a run keeps in ``weights/``: the ``storage.keep_best`` best members (and, in a
multi-objective run, the members of its Pareto front), saved as they appear.

A network is saved before its journal line, so a journaled best member always has its weights;
a run killed between the two trains it again on resume, to the same weights (overwritten).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterable, Mapping
from typing import Any

from ga_nas.runner.pareto import on_front
from ga_nas.storage import RunDirectory
from ga_nas.storage.records import EvaluationRecord, rank_key


class WeightStore:
    """Which members' networks are kept (best first) and saving or dropping them."""

    def __init__(self, rd: RunDirectory, *, keep: int, objectives: tuple[str, ...] | None, data_fingerprint: str) -> None:
        self.rd = rd
        self.keep = keep
        self.objectives = objectives  # set for multi-objective runs, which keep their front
        self.data_fingerprint = data_fingerprint
        self.best_keys: list[str] = []

    def enters_best(self, record: EvaluationRecord, records: Mapping[str, EvaluationRecord]) -> bool:
        if not record.trained:
            return False
        if len(self.best_keys) < self.keep:
            return True
        return rank_key(record) < rank_key(records[self.best_keys[-1]])

    def keeps_front(self, record: EvaluationRecord, records: Mapping[str, EvaluationRecord]) -> bool:
        """Multi-objective runs also keep the networks of their Pareto front (for ``pareto:K``)."""
        return self.objectives is not None and on_front(record, records.values(), self.objectives)

    def wanted(self, record: EvaluationRecord, records: Mapping[str, EvaluationRecord]) -> bool:
        return self.enters_best(record, records) or self.keeps_front(record, records)

    def save(self, record: EvaluationRecord, network: Any, records: Mapping[str, EvaluationRecord]) -> None:
        from ga_nas.models import save_network

        extra = {
            "genome": record.genome, "fitness": record.fitness, "errors": record.to_json()["errors"],
            "seed": record.seed, "key": record.key, "data_fingerprint": self.data_fingerprint,
        }
        # overwrite: a run killed between saving these weights and journaling the member
        # trains it again on resume, to the same weights
        save_network(network, self.rd.weights_of(record.key), extra=extra, overwrite=True)

        def of(key: str) -> EvaluationRecord:
            return record if key == record.key else records[key]

        keys = sorted({*self.best_keys, record.key}, key=lambda k: rank_key(of(k)))
        self.best_keys = keys[: self.keep]
        for dropped in keys[self.keep:]:
            if not self.keeps_front(of(dropped), records):
                shutil.rmtree(self.rd.weights_of(dropped), ignore_errors=True)

    def rank_from(self, records: Mapping[str, EvaluationRecord]) -> None:
        """The kept keys from the records whose networks are on disk (after a resume's journal)."""
        have = [k for k, r in records.items() if r.trained and self.rd.weights_of(k).is_dir()]
        have.sort(key=lambda k: rank_key(records[k]))
        self.best_keys = have[: self.keep]

    def keep_only(self, keys: Iterable[str]) -> None:
        """Remove the kept networks of every key not in ``keys``."""
        wanted = {self.rd.weights_of(k).name for k in keys}
        if self.rd.weights_dir.is_dir():
            for folder in self.rd.weights_dir.iterdir():
                if folder.is_dir() and folder.name not in wanted:
                    shutil.rmtree(folder, ignore_errors=True)
