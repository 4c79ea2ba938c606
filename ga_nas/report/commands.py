"""The commands that the report page and the last lines of a run name, as shell lines.

Each is a line that works as written in a POSIX shell (paths quoted with :func:`shlex.quote`),
with its options named by :func:`ga_nas.errors.option` markers: the CLI renders them as its
flags (``ga_nas.cli.app.flag_of``), so no flag is spelled outside ``ga_nas.cli``.
"""

from __future__ import annotations

import os
import shlex

from ga_nas.errors import option
from ga_nas.storage.run_dir import RunDirectory


def report_command(run_dir: str | os.PathLike[str]) -> str:
    """``ga-nas report RUN_DIR``: the HTML report and its PNGs, into ``RUN_DIR/report``."""
    return f"ga-nas report {shlex.quote(str(run_dir))}"


def export_command(run_dir: str | os.PathLike[str], *, retrain: bool = False) -> str:
    """``ga-nas export RUN_DIR`` into ``RUN_DIR/export`` (the best member), with the retrain option
    when the best member's weights were not kept (the export refuses such a member without it)."""
    folder = RunDirectory(run_dir).export_dir
    line = f"ga-nas export {shlex.quote(str(run_dir))} {option('out')} {shlex.quote(str(folder))}"
    return line + (f" {option('retrain')}" if retrain else "")


def resume_command(run_dir: str | os.PathLike[str]) -> str:
    """``ga-nas resume RUN_DIR``."""
    return f"ga-nas resume {shlex.quote(str(run_dir))}"


__all__ = ["export_command", "report_command", "resume_command"]
