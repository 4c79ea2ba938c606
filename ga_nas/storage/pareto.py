"""The run's Pareto front: ``pareto.csv``, its typed row, dominance and the hypervolume.

``pareto.csv`` lists every evaluated network (status ``ok``) that no other evaluated network
dominates in the run's objectives (``ga.objectives``: ``accuracy`` maximised, ``n_params`` and
``n_inputs`` minimised), smallest network first. The runner rewrites it (atomically) after every
generation, for single- and multi-objective runs alike, so a user can choose a network for a
parameter budget from any run. Columns::

    rank, key, genome, accuracy, n_params, n_inputs, fitness, generation

``rank`` counts from 1 in file order (fewest parameters first; then the more accurate, then the
key); ``fitness`` is Eq. 4.14, ``generation`` the one in which the network was first evaluated.

The hypervolume of a front in the accuracy-parameters plane is the area it dominates up to the
reference point (accuracy 0, ``max_params``), with the parameter axis divided by ``max_params``:
a number between 0 and the best accuracy, larger is better.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from ga_nas.atomic import atomic_write_csv
from ga_nas.errors import CheckpointError
from ga_nas.storage.records import EvalStatus, EvaluationRecord, at_top_fidelity

PARETO_FILE = "pareto.csv"

#: +1: maximised, -1: minimised.
OBJECTIVE_SENSES: dict[str, float] = {"accuracy": 1.0, "n_params": -1.0, "n_inputs": -1.0}


def dominates(a: Sequence[float], b: Sequence[float], senses: Sequence[float]) -> bool:
    """Whether ``a`` is at least as good as ``b`` in every objective and better in one."""
    better = False
    for x, y, s in zip(a, b, senses, strict=True):
        if s * x < s * y:
            return False
        if s * x > s * y:
            better = True
    return better


def non_dominated(objectives: Sequence[Sequence[float]], senses: Sequence[float]) -> list[int]:
    """Indices of the vectors that no other dominates (equal vectors all stay), in input order."""
    # Taken best first in lexicographic order (each objective oriented so that larger is better),
    # a vector can be dominated only by one taken before it, and if by any then by one of the
    # front found so far (domination is transitive): O(n * front size), not O(n^2).
    oriented = [tuple(s * float(v) for v, s in zip(vector, senses, strict=True)) for vector in objectives]
    order = sorted(range(len(oriented)), key=lambda i: oriented[i], reverse=True)
    ones = (1.0,) * len(senses)
    front: list[int] = []
    for i in order:
        if not any(dominates(oriented[j], oriented[i], ones) for j in front):
            front.append(i)
    return sorted(front)


@dataclass(frozen=True)
class ParetoMember:
    """One row of ``pareto.csv``."""

    rank: int
    key: str
    genome: str
    accuracy: float
    n_params: int
    n_inputs: int
    fitness: float
    generation: int

    def objectives(self, names: Sequence[str]) -> tuple[float, ...]:
        return tuple(float(getattr(self, name)) for name in names)

    def to_row(self) -> dict[str, str]:
        return {k: (repr(v) if isinstance(v, float) else str(v)) for k, v in asdict(self).items()}

    @classmethod
    def from_row(cls, row: Mapping[str, Any], where: str = PARETO_FILE) -> ParetoMember:
        try:
            return cls(
                rank=int(row["rank"]),
                key=str(row["key"]),
                genome=str(row["genome"]),
                accuracy=float(row["accuracy"]),
                n_params=int(row["n_params"]),
                n_inputs=int(row["n_inputs"]),
                fitness=float(row["fitness"]),
                generation=int(row["generation"]),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"{where}: malformed row {dict(row)!r} ({exc})") from None

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ParetoMember:
        return cls.from_row(data, "pareto member")


COLUMNS = tuple(f.name for f in fields(ParetoMember))


def pareto_front(records: Iterable[EvaluationRecord], objectives: Sequence[str]) -> list[ParetoMember]:
    """The non-dominated members of the records (status ``ok`` only; of a multi-fidelity run, the
    fully trained ones: :func:`~ga_nas.storage.records.at_top_fidelity`), smallest first."""
    records = at_top_fidelity(records)
    unknown = [n for n in objectives if n not in OBJECTIVE_SENSES]
    if unknown:
        raise ValueError(f"unknown objective(s) {unknown}; allowed: {', '.join(OBJECTIVE_SENSES)}")
    candidates = []
    for r in records:
        if r.status is not EvalStatus.OK or not math.isfinite(float(r.accuracy)):
            continue
        candidates.append(
            ParetoMember(
                rank=0, key=r.key, genome=r.genome, accuracy=float(r.accuracy), n_params=int(r.n_params),
                n_inputs=r.n_inputs, fitness=float(r.fitness), generation=int(r.generation),
            )
        )
    senses = [OBJECTIVE_SENSES[n] for n in objectives]
    keep = non_dominated([c.objectives(objectives) for c in candidates], senses)
    front = sorted((candidates[i] for i in keep), key=lambda m: (m.n_params, -m.accuracy, m.key))
    return [ParetoMember(**{**asdict(m), "rank": i}) for i, m in enumerate(front, start=1)]


def hypervolume(points: Iterable[tuple[float, float]], max_params: int) -> float:
    """Area dominated by ``(accuracy, n_params)`` points up to (0, ``max_params``), parameters / ``max_params``."""
    if max_params <= 0:
        raise ValueError(f"max_params must be > 0, got {max_params}")
    best_by_size: dict[float, float] = {}
    for accuracy, n_params in points:
        if accuracy > 0 and n_params < max_params:
            best_by_size[n_params] = max(accuracy, best_by_size.get(n_params, 0.0))
    area, level = 0.0, 0.0
    for n_params in sorted(best_by_size):
        accuracy = best_by_size[n_params]
        if accuracy > level:
            area += (accuracy - level) * (max_params - n_params) / max_params
            level = accuracy
    return area


def write_pareto(path: str | Path, front: Sequence[ParetoMember]) -> None:
    """Write ``pareto.csv`` atomically."""
    atomic_write_csv(path, COLUMNS, (member.to_row() for member in front))


def read_pareto(path: str | Path) -> list[ParetoMember]:
    """Read ``pareto.csv``; :class:`CheckpointError` naming the file if it is missing or malformed."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: missing (the run has not completed a generation yet)")
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise CheckpointError(f"{path}: columns {reader.fieldnames}, expected {list(COLUMNS)}")
        return [ParetoMember.from_row(row, str(path)) for row in reader]


def hypervolume_by_generation(records: Iterable[EvaluationRecord], max_params: int) -> list[tuple[int, float]]:
    """``(generation, hypervolume)`` of the accuracy-parameters front of every network evaluated
    up to and including each generation (records with status ``ok``; of a multi-fidelity run, the
    fully trained ones), generations in order."""
    by_generation: dict[int, list[tuple[float, float]]] = {}
    for r in at_top_fidelity(records):
        if r.status is not EvalStatus.OK:
            continue
        accuracy = float(r.accuracy)
        if math.isfinite(accuracy):
            by_generation.setdefault(int(r.generation), []).append((accuracy, float(r.n_params)))
    out, seen = [], []
    for generation in sorted(by_generation):
        seen.extend(by_generation[generation])
        out.append((generation, hypervolume(seen, max_params)))
    return out
