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


def os_error_message(exc: OSError) -> str:
    """One line for an :class:`OSError`: the path, what went wrong, and what to do."""
    import errno

    advice = {
        errno.EROFS: "the file system is read-only; choose a path on a writable one",
        errno.EACCES: "permission denied; choose a path you may write to, or change its permissions",
        errno.EPERM: "not permitted; choose a path you may write to, or change its permissions",
        errno.ENOSPC: "no space left on the device; free some space and run the command again "
                      "(a stopped run continues with `ga-nas resume RUN_DIR`)",
        errno.EDQUOT: "the disk quota is exhausted; free some space and run the command again",
        errno.ENOTDIR: "a part of this path is a file, not a folder; choose another path",
        errno.EISDIR: "this is a folder where a file was expected",
        errno.ENOENT: "no such file or folder",
        errno.EEXIST: "it exists already",
    }.get(exc.errno or -1, exc.strerror or type(exc).__name__)
    paths = [str(p) for p in (exc.filename, getattr(exc, "filename2", None)) if p]
    where = " -> ".join(paths) if paths else "an input or output file"
    reason = exc.strerror or str(exc)
    return f"{where}: {reason}; {advice}" if not advice.startswith(reason) else f"{where}: {advice}"


__all__ = [
    "CheckpointError",
    "ConfigError",
    "DataError",
    "GaNasError",
    "ModelFileError",
    "OutputExistsError",
    "TrainingError",
    "TyreFileError",
    "os_error_message",
]
