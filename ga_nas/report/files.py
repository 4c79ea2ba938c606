"""Writing a set of files into a folder so that the set changes as one, as far as a file system allows.

Every file is first written in full to a temporary file in the destination folder (flushed and
fsynced); only when all of them are there is each renamed over its destination
(``os.replace``, atomic per file). A failure while writing (a full disk, an interrupt) removes
the temporary files and leaves the folder as it was; the renames that follow cannot fail for
lack of space. The files get the permissions of a file created normally (``0666`` less the
umask), not the ``0600`` of a temporary file: exports and reports are meant to be shared.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable, Mapping
from pathlib import Path

from ga_nas.atomic import write_all
from ga_nas.errors import OutputExistsError


def check_folder(folder: Path) -> None:
    """Refuse a destination that exists and is not a folder."""
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"{folder}: exists and is not a folder")


def write_files(folder: str | os.PathLike[str], files: Mapping[str, bytes], *, remove: Iterable[str] = ()) -> list[Path]:
    """Write ``files`` (file name -> content) into ``folder`` (created if needed), then delete the
    files named in ``remove`` that are not among them. Returns the written paths, in order."""
    folder = Path(folder)
    check_folder(folder)
    for name in files:
        if Path(name).name != name or name in ("", ".", ".."):
            raise ValueError(f"write_files: {name!r} is not a plain file name")
    written = write_all({folder / name: data for name, data in files.items()})
    for name in remove:
        if name not in files:
            with contextlib.suppress(FileNotFoundError):
                (folder / name).unlink()
    return written


