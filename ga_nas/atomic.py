"""Atomic file writes: a reader sees the old file or the new one, never half of one.

The data is written to a temporary file in the destination folder, flushed and fsynced, then
moved over the destination with ``os.replace`` (atomic on POSIX and Windows within one file
system), and the folder is fsynced so that the rename itself survives a crash. Every package
that writes files uses these, and the one guard against overwriting an output
(:func:`refuse_existing`) (a base module, like :mod:`ga_nas.errors`: it imports nothing of
ga_nas).
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO, Any


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w", *, encoding: str | None = "utf-8") -> Iterator[IO[Any]]:
    """Open a temporary file that replaces ``path`` when the block ends without an exception."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    binary = "b" in mode
    fd, tmp = _mkstemp(path)
    try:
        with os.fdopen(fd, mode, encoding=None if binary else encoding) as fh:
            yield fh
            fh.flush()
            # mkstemp makes the file private (0600); give it the permissions of a normal file
            os.fchmod(fh.fileno(), 0o666 & ~_umask())
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if exc.filename is None:  # a write that failed (no space): name the file it was for
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        raise
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: str | Path, text: str) -> None:
    with atomic_open(path, "w") as fh:
        fh.write(text)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    with atomic_open(path, "wb", encoding=None) as fh:
        fh.write(data)


def csv_text(columns: Sequence[str], rows: Iterable[Mapping[str, Any]]) -> str:
    """The CSV text with the header ``columns`` and one line per row (``\n`` line ends)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def atomic_write_csv(path: str | Path, columns: Sequence[str], rows: Iterable[Mapping[str, Any]]) -> None:
    """A CSV file with the header ``columns`` and one line per row (``\n`` line ends), atomically."""
    atomic_write_text(path, csv_text(columns, rows))


def atomic_write_json(path: str | Path, obj: Any, *, indent: int | None = 2) -> None:
    atomic_write_text(path, json.dumps(obj, indent=indent, sort_keys=False, allow_nan=False) + "\n")


def _mkstemp(target: Path) -> tuple[int, str]:
    """A temporary file next to ``target``; an error names ``target``, not the temporary name."""
    try:
        return tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(target)) from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. Windows cannot open folders
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def write_all(files: Mapping[str | os.PathLike[str], bytes | Callable[[Path], None]]) -> list[Path]:
    """Write several files all-or-nothing, as far as the file system allows.

    ``files`` maps each target to its content, or to a writer that fills the temporary path it
    is given. Every file is staged next to its target first; only when all are complete are they
    moved into place (each move atomic). If anything fails, no target is touched.
    """
    staged: list[tuple[Path, Path]] = []
    mode = 0o666 & ~_umask()
    try:
        for target, content in files.items():
            target = Path(target)
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = _mkstemp(target)
            staged.append((Path(tmp), target))
            if callable(content):
                os.close(fd)
                content(Path(tmp))  # a writer that opens the path itself (pandas, pyarrow, ...)
                fd = os.open(tmp, os.O_RDWR)
            try:
                if not callable(content):
                    _write_all(fd, content)
                os.fchmod(fd, mode)
                os.fsync(fd)
            finally:
                os.close(fd)
        for tmp, target in staged:
            os.replace(tmp, target)
    finally:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
    for folder in {target.parent for _, target in staged}:
        _fsync_dir(folder)
    return [target for _, target in staged]


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def refuse_existing(paths: Iterable[str | os.PathLike[str]], *, force: bool, folder: str | os.PathLike[str] | None = None,
                    note: str = "", option_name: str = "force") -> None:
    """The one output guard of ga-nas: an :class:`~ga_nas.errors.OutputExistsError` when one of
    ``paths`` exists and ``force`` is not set (nothing is written before it is asked).

    With ``folder``, the message names the folder and the files in it that are in the way
    (``DIR: already holds model.json ...``), else the files themselves; ``note`` follows the names
    (why they are in the way), and ``option_name`` is the option that allows overwriting.
    """
    from ga_nas.errors import OutputExistsError, option

    if force:
        return
    present = [Path(p) for p in paths if Path(p).exists()]
    if not present:
        return
    hint = f"use {option(option_name)} to overwrite"
    if folder is not None:
        raise OutputExistsError(f"{folder}: already holds {', '.join(p.name for p in present)}{note} ({hint})")
    verb = "already exists" if len(present) == 1 else "already exist"
    raise OutputExistsError(f"{' and '.join(map(str, present))}{note} {verb}; {hint}")
