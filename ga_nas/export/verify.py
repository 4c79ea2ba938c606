"""The kept network of a member must reproduce the member's journal record before it is exported.

The SHA-256s of a model folder (:mod:`ga_nas.models.integrity`) find a file changed after it
was written; they cannot find a folder written with wrong content, or one written before the
digests existed. So the export evaluates the kept network again on the run's data (read or
generated again, checked against the run's fingerprint, as a resume does) with the trainers'
own evaluation (:func:`ga_nas.training.base.evaluate`) and compares the RMSE of every output on
every split with the journal's, within :data:`RECORD_TOLERANCE` (relative). The same code on
the same data gives the same bits; the tolerance leaves room for another machine's last bits.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ga_nas.errors import ModelFileError, option
from ga_nas.storage.records import EvaluationRecord

#: The largest relative difference allowed between a recorded RMSE and the kept network's.
RECORD_TOLERANCE = 1e-9


def record_differences(network: Any, record: EvaluationRecord, data: Any) -> list[str]:
    """Where ``network`` evaluated on ``data`` (a :class:`ga_nas.training.TrainingData` holding
    the run's candidate inputs) differs from ``record``'s errors: ``"errors.<split>.<output>:
    recorded R, the network gives G"`` per difference (empty: it reproduces the record)."""
    from ga_nas.training.base import evaluate

    errors = evaluate(network, data.select_inputs(network.architecture.inputs))
    out = []
    for split in ("train", "val", "test"):
        got = errors.get(split)
        for name in network.architecture.outputs:
            recorded = record.error(split, name)
            value = None if got is None else got.rmse[name]
            if not _close(recorded, value):
                out.append(f"errors.{split}.{name}: recorded {recorded!r}, the network gives {value!r}")
    return out


def check_reproduces_record(network: Any, record: EvaluationRecord, data: Any, folder: Path) -> None:
    """:class:`ModelFileError` naming ``folder`` (the kept network) when it does not reproduce
    ``record`` (see :func:`record_differences`)."""
    differences = record_differences(network, record, data)
    if differences:
        raise ModelFileError(
            f"{folder}: the network does not reproduce the errors evaluations.jsonl records for {record.key} "
            f"(relative tolerance {RECORD_TOLERANCE:g}): {'; '.join(differences)}; the weights or scaling changed "
            f"after the run kept them (remove that folder and add {option('retrain')} to train the member again "
            "from its record)"
        )


def _close(recorded: float | None, value: float | None) -> bool:
    if recorded is None or value is None:
        return recorded is None and value is None
    if not (math.isfinite(recorded) and math.isfinite(value)):
        return False
    return abs(recorded - value) <= RECORD_TOLERANCE * max(abs(recorded), abs(value))


__all__ = ["RECORD_TOLERANCE", "check_reproduces_record", "record_differences"]
