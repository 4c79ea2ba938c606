"""The run's Pareto front, kept up to date: ``pareto.csv`` after every generation.

The front is taken over every network the run has evaluated (not only the last generation), in
the objectives of ``ga.objectives``, for single- and multi-objective runs alike (see
:mod:`ga_nas.storage.pareto` for the file). Multi-objective runs keep the networks of their front
in ``weights/`` besides the ``storage.keep_best`` best, so any front member exports without
retraining; after every generation the kept networks are exactly those.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ga_nas.encoding import Architecture, GenomeLayout
from ga_nas.storage.pareto import (
    OBJECTIVE_SENSES,
    ParetoMember,
    dominates,
    pareto_front,
    write_pareto,
)
from ga_nas.storage.records import EvalStatus, EvaluationRecord, at_top_fidelity


def write_run_pareto(path: str | Path, records: Iterable[Mapping[str, Any]], objectives: Sequence[str]) -> list[ParetoMember]:
    """Write the run's ``pareto.csv`` (``path``) from the journal records; returns the front."""
    front = pareto_front(records, objectives)
    write_pareto(Path(path), front)
    return front


def largest_network_params(layout: GenomeLayout) -> int:
    """Parameters of the largest network of the search space (the hypervolume's reference)."""
    hidden = [h for h in layout.hidden_max if h > 0]
    return Architecture(layout.inputs, layout.outputs, hidden, [layout.hidden_activations[0]] * len(hidden)).n_params


def on_front(record: EvaluationRecord, records: Iterable[EvaluationRecord], objectives: Sequence[str]) -> bool:
    """Whether ``record`` (status ``ok``) is dominated by none of ``records`` (of a multi-fidelity
    run: a fully trained record, among the fully trained ones)."""
    records = at_top_fidelity([*records, record])
    if record.status is not EvalStatus.OK or record not in records:
        return False
    mine = _objectives(record, objectives)
    senses = [OBJECTIVE_SENSES[n] for n in objectives]
    return not any(
        dominates(_objectives(r, objectives), mine, senses) for r in records if r.status is EvalStatus.OK
    )


def _objectives(record: EvaluationRecord, names: Sequence[str]) -> tuple[float, ...]:
    values = {"accuracy": float(record.accuracy), "n_params": float(record.n_params), "n_inputs": float(record.n_inputs)}
    return tuple(values[n] for n in names)
