"""The error hierarchy of ga-nas.

Every error a user can cause derives from :class:`GaNasError`; the CLI turns these into a
one-line message and a non-zero exit status, without a traceback. Messages say what was
wrong, with the offending value and what is allowed, and name the file, key or column.
"""

from __future__ import annotations


class GaNasError(Exception):
    """Base class of all errors that ga-nas reports to its users."""

    exit_code: int = 2


class ConfigError(GaNasError):
    """A configuration (YAML file, spec, command-line option) is invalid."""


class DataError(GaNasError):
    """Input data (a dataset, a tyre property file, signals) is missing or invalid."""


class TyreFileError(DataError):
    """A tyre property (.tir) file cannot be read or lacks a coefficient."""


class CheckpointError(GaNasError):
    """A run directory, checkpoint or journal is missing, corrupt or inconsistent."""


class ModelFileError(GaNasError):
    """A saved or exported network (model.json + weights) is missing or inconsistent."""


class OutputExistsError(GaNasError):
    """An output path exists and overwriting was not allowed (use ``--force``)."""


class TrainingError(GaNasError):
    """Training cannot start (for example an empty split); divergence is *not* an error."""


__all__ = [
    "CheckpointError",
    "ConfigError",
    "DataError",
    "GaNasError",
    "ModelFileError",
    "OutputExistsError",
    "TrainingError",
    "TyreFileError",
]
