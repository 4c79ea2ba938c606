"""Export of the chosen network of a run: ``model.json`` + ``model.safetensors`` (the estimator's
format), TorchScript and ONNX, the fitness history and the report's plots; retraining a member
from its record to check (or recover) its weights.

- :func:`run_export`: what ``ga-nas export`` runs: a member of a run, or the C of a model folder.
- :func:`export_member`: export a member of a run.
- :mod:`ga_nas.export.c`: the friction estimator as portable C (``export_c``).
- :func:`resolve_member`: ``best``, a rank or a key -> the member's record and kept weights.
- :func:`retrain_member`: train a member again and compare with its record.
"""

from ga_nas.export.command import ExportOutcome, run_export
from ga_nas.export.exporter import (
    EXPORT_FILES,
    FORMATS,
    ExportResult,
    export_member,
    parse_formats,
    probe_inputs,
)
from ga_nas.export.member import ChosenMember, resolve_member
from ga_nas.export.retrain import Comparison, RetrainMismatchError, RetrainReport, retrain_member

__all__ = [
    "EXPORT_FILES",
    "FORMATS",
    "ChosenMember",
    "Comparison",
    "ExportOutcome",
    "ExportResult",
    "RetrainMismatchError",
    "RetrainReport",
    "export_member",
    "parse_formats",
    "probe_inputs",
    "resolve_member",
    "retrain_member",
    "run_export",
]
