"""The report's view of a run directory: the storage's tolerant reader (:mod:`ga_nas.storage.reader`).

Kept as the import path of ``RunSnapshot`` and ``read_run`` for the report and the export;
:func:`architecture_of` is the report's defensive decoding of a record's architecture.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ga_nas.encoding import Architecture
from ga_nas.errors import GaNasError
from ga_nas.storage.reader import RunSnapshot, read_run
from ga_nas.storage.records import TRAINED

#: Record statuses of a trained network (``failed``: the evaluation itself failed).
TRAINED_STATUSES = tuple(s.value for s in TRAINED)


def architecture_of(record: Mapping[str, Any]) -> Architecture | None:
    """The record's architecture, or ``None`` when it is missing or invalid."""
    try:
        return Architecture.from_dict(record["architecture"])
    except (GaNasError, KeyError, TypeError, ValueError, AttributeError):
        return None


__all__ = ["TRAINED_STATUSES", "RunSnapshot", "architecture_of", "read_run"]
