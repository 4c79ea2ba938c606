"""The run lock: at most one ga-nas process writes a run directory.

The lock is an ``fcntl.flock`` on ``run.lock``, held on a file descriptor that stays open for the
life of the run. The kernel releases it when the process ends, however it ends (SIGKILL, the
out-of-memory killer), so a lock can never be left stale, and two processes can never both hold
it: ``flock`` is one atomic step, unlike "create the file, then write who holds it".

The file also says who holds the lock (``{"pid", "host", "started"}``), for messages only. One
case the kernel cannot decide: a lock file written on *another host* (a shared folder, a
container that was restarted under a new name) whose flock this host can take. That process may
be alive on a file system that does not share locks between hosts, so the lock is refused with
its host, pid and age, and ``break_lock=True`` takes it over.

Protocol: open (create) the file, ``flock(LOCK_EX | LOCK_NB)``, then check that the locked file
is still the one at the path (a releasing process unlinks it while it still holds the lock);
if not, try again. Release: unlink, then close.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import socket
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ga_nas.errors import CheckpointError, option

LOCK_KIND = "flock"


class RunLock:
    """An exclusive ``flock`` on ``path``; a context manager (see the module docstring)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """Whether this object holds the lock."""
        return self._fd is not None

    # -- reading ------------------------------------------------------------------------
    def holder(self) -> dict[str, Any] | None:
        """What the lock file says about its holder (``None`` if absent, empty or unreadable)."""
        try:
            info = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            return None
        return info if isinstance(info, dict) else None

    def is_locked(self) -> bool:
        """Whether some process (this one included, through another descriptor) holds the lock."""
        try:
            fd = os.open(self.path, os.O_RDONLY)
        except OSError:
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            return True
        except OSError:
            return False
        finally:
            os.close(fd)  # also drops the probe's shared lock
        return False

    def is_stale(self) -> bool:
        """Whether nobody holds the lock (a lock file may be left behind; it means nothing then)."""
        return not self.is_locked()

    # -- taking and giving back --------------------------------------------------------------
    def acquire(self, *, break_lock: bool = False, wait_s: float = 0.5, on_break: Any = None) -> None:
        """Take the lock or raise :class:`CheckpointError` naming the holder.

        ``wait_s``: how long to keep trying while another process holds the lock (a ``status``
        probing it holds it for a moment). ``break_lock``: take over a lock that names another
        host; ``on_break(text)`` is told what is being taken over.
        """
        if self._fd is not None:
            return
        deadline = time.monotonic() + wait_s
        while True:
            fd = _open_for_lock(self.path)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                if time.monotonic() < deadline:
                    time.sleep(0.05)
                    continue
                raise CheckpointError(
                    f"{self.path.parent}: another ga-nas process ({self._describe(self.holder())}) is running "
                    "in this run directory; wait for it to end or stop it first"
                ) from None
            except BaseException:
                os.close(fd)
                raise
            if not _same_file(fd, self.path):  # released (unlinked) between our open and flock
                os.close(fd)
                continue
            try:
                self._check_previous(self.holder(), break_lock=break_lock, on_break=on_break)
                _write_holder(fd)
            except BaseException:
                os.close(fd)
                raise
            self._fd = fd
            return

    def _check_previous(self, info: dict[str, Any] | None, *, break_lock: bool, on_break: Any) -> None:
        if not info:
            return
        host, pid = info.get("host"), info.get("pid")
        if host == socket.gethostname():
            # An flock-style holder on this host would hold the flock: it is gone. A lock file of
            # an older ga-nas (no flock) is respected while its process lives.
            if info.get("kind") != LOCK_KIND and isinstance(pid, int) and pid != os.getpid() and _pid_alive(pid):
                raise CheckpointError(
                    f"{self.path.parent}: another ga-nas process ({self._describe(info)}) is running in this run directory"
                )
            return
        text = (
            f"{self.path}: the run lock was taken by {self._describe(info)}; this host ({socket.gethostname()}) "
            "cannot tell whether that process still runs"
        )
        if not break_lock:
            raise CheckpointError(
                f"{text}. If it does not (for example a container that was restarted), take the lock over with "
                f"`ga-nas resume {self.path.parent} {option('break_lock')}`"
            )
        if on_break is not None:
            on_break(f"{text}; taking the lock over ({option('break_lock')}): make sure that process is not running")

    def _describe(self, info: dict[str, Any] | None) -> str:
        if not info:
            return "holder unknown"
        age = _age_s(info, self.path)
        age_text = "" if age is None else f", taken {_format_age(age)} ago"
        return f"pid {info.get('pid')} on host {info.get('host')}{age_text}"

    def release(self) -> None:
        if self._fd is None:
            return
        # A folder that became unwritable (chattr +i, a read-only remount) cannot drop the file:
        # left behind it means nothing (the flock goes with the descriptor), and the error that
        # matters is the one that ended the run, not this one.
        with contextlib.suppress(OSError):
            if _same_file(self._fd, self.path):
                self.path.unlink()  # while still holding the lock: see the module docstring
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> RunLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def __del__(self) -> None:  # pragma: no cover - a lock dropped without release
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.close(self._fd)


def _open_for_lock(path: Path) -> int:
    try:
        return os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        if exc.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
            raise CheckpointError(
                f"{path}: cannot take the run lock ({exc.strerror}); the run directory must be writable"
            ) from None
        raise


def _same_file(fd: int, path: Path) -> bool:
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return False
    mine = os.fstat(fd)
    return (st.st_dev, st.st_ino) == (mine.st_dev, mine.st_ino)


def _write_holder(fd: int) -> None:
    doc = {
        "kind": LOCK_KIND,
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    data = json.dumps(doc).encode()
    os.ftruncate(fd, 0)
    os.pwrite(fd, data, 0)
    os.fsync(fd)


def _age_s(info: dict[str, Any], path: Path) -> float | None:
    started = info.get("started")
    if isinstance(started, str):
        with contextlib.suppress(ValueError):
            return max(0.0, (datetime.now(UTC) - datetime.fromisoformat(started)).total_seconds())
    with contextlib.suppress(OSError):
        return max(0.0, time.time() - path.stat().st_mtime)
    return None


def _format_age(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 172800:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - exists, owned by someone else
        return True
    return True
