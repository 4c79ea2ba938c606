"""The error hierarchy of ga-nas.

Every error a user can cause derives from :class:`GaNasError`; the CLI turns these into a
one-line message and a non-zero exit status, without a traceback. Messages say what was
wrong, with the offending value and what is allowed, and name the file, key or column.
"""

from __future__ import annotations

import re
from collections.abc import Callable

#: The marker of an option's name inside a message: ``{option:name}`` (see :func:`option`).
_OPTION = re.compile(r"\{option:([a-z][a-z0-9_]*)\}")


def option(name: str) -> str:
    """A marker for the option (the Python parameter) ``name`` inside an error message.

    Library code names its options by their parameter names and never by a command-line flag:
    ``ConfigError(f"{option('member')} 3: ranks start at 1")``. Read from Python, the marker is
    the quoted name (``'member' 3: ranks start at 1``); the CLI renders it as the option's
    command-line flag (``ga_nas.cli.app.flag_of``), so flag names live only in ``ga_nas.cli``.
    """
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
        raise ValueError(f"option name {name!r}: expected lower-case letters, digits and underscores")
    return f"{{option:{name}}}"


def python_option(name: str) -> str:
    """How an option marker reads outside the CLI: the parameter's name, quoted."""
    return f"'{name}'"


def render_options(text: str, name_option: Callable[[str], str] = python_option) -> str:
    """``text`` with every :func:`option` marker written by ``name_option`` (also for progress
    messages, which carry markers as errors do)."""
    return _OPTION.sub(lambda m: name_option(m.group(1)), text)


class GaNasError(Exception):
    """Base class of all errors that ga-nas reports to its users."""

    exit_code: int = 2

    def render(self, name_option: Callable[[str], str] = python_option) -> str:
        """The message with every :func:`option` marker written by ``name_option``."""
        return render_options(self.raw_message, name_option)

    @property
    def raw_message(self) -> str:
        """The message with its :func:`option` markers, for the message of an error that wraps
        this one (``f"{path}: {exc.raw_message}"``; ``f"{exc}"`` would write the Python names)."""
        return super().__str__()

    def __str__(self) -> str:
        return self.render()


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
    """An output path exists and overwriting was not allowed (the ``force`` option)."""


class TrainingError(GaNasError):
    """Training cannot start (for example an empty split); divergence is *not* an error."""


class GaNasWarning(UserWarning):
    """Base class of the warnings ga-nas gives its users; the CLI prints each as one line,
    ``ga-nas: warning: ...``, on stderr. Messages name the file or column, as errors do."""


def os_error_message(exc: OSError) -> str:
    """One line for an :class:`OSError`: the path, what went wrong, and what to do."""
    import errno

    advice = {
        errno.EROFS: "choose a path on a writable file system",
        errno.EACCES: "choose a path you may write to, or change its permissions",
        errno.EPERM: "choose a path you may write to, or change its permissions",
        errno.ENOSPC: "free some space and run the command again (a stopped run continues with `ga-nas resume RUN_DIR`)",
        errno.EDQUOT: "free some space and run the command again (a stopped run continues with `ga-nas resume RUN_DIR`)",
        errno.ENOTDIR: "a part of this path is a file, not a folder; choose another path",
        errno.EISDIR: "a file was expected here; choose another path",
        errno.ENOENT: "check the path",
    }.get(exc.errno or -1, "check the path and try again")
    paths = [str(p) for p in (exc.filename, getattr(exc, "filename2", None)) if p]
    where = " -> ".join(paths) if paths else "an input or output file"
    return f"{where}: {exc.strerror or exc}; {advice}"


__all__ = [
    "CheckpointError",
    "ConfigError",
    "DataError",
    "GaNasError",
    "GaNasWarning",
    "ModelFileError",
    "OutputExistsError",
    "TrainingError",
    "TyreFileError",
    "option",
    "os_error_message",
    "python_option",
    "render_options",
]
