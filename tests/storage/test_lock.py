"""The run lock (flock): never two holders, never stale, another host's lock named and breakable."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import time

import pytest

from ga_nas.cli.app import flag_of
from ga_nas.errors import CheckpointError
from ga_nas.storage import RunDirectory
from ga_nas.storage.lock import RunLock


def _racer(path, index, rounds, stale, barrier, guard, holders, max_holders, wins):
    for _ in range(rounds):
        barrier.wait()
        if stale and index == 0:
            # a lock file left by a process that is gone (the old failure: empty or dead pid)
            with open(path, "w") as fh:
                fh.write(json.dumps({"pid": 2**22 + 99, "host": socket.gethostname()}))
        barrier.wait()
        lock = RunLock(path)
        try:
            lock.acquire(wait_s=0.0)
        except CheckpointError:
            pass
        else:
            with guard:
                holders.value += 1
                max_holders.value = max(max_holders.value, holders.value)
                wins.value += 1
            time.sleep(0.002)
            with guard:
                holders.value -= 1
            lock.release()
        barrier.wait()
    os._exit(0)


@pytest.mark.parametrize("stale", [False, True], ids=["fresh", "stale-lock-file"])
@pytest.mark.multiprocess
def test_a_hundred_three_way_races_never_give_two_holders(tmp_path, stale):
    ctx = multiprocessing.get_context("fork")
    rounds = 100
    barrier = ctx.Barrier(3)
    guard = ctx.Lock()
    holders, max_holders, wins = ctx.Value("i", 0), ctx.Value("i", 0), ctx.Value("i", 0)
    path = tmp_path / "run.lock"
    procs = [
        ctx.Process(target=_racer, args=(path, i, rounds, stale, barrier, guard, holders, max_holders, wins))
        for i in range(3)
    ]
    for p in procs:
        p.start()
    try:
        for p in procs:
            p.join(timeout=120)
    finally:
        for p in procs:
            if p.is_alive():
                p.kill()
                p.join()
    assert [p.exitcode for p in procs] == [0, 0, 0]
    assert max_holders.value == 1
    assert rounds <= wins.value <= 3 * rounds  # every round someone held it, one at a time


def test_a_live_holder_is_refused_with_its_pid_and_a_stale_file_is_taken_over(tmp_path):
    rd = RunDirectory(tmp_path)
    with rd.lock():
        assert rd.lock().is_locked()
        with pytest.raises(CheckpointError, match=rf"another ga-nas process \(pid {os.getpid()} on host "):
            rd.lock().acquire(wait_s=0.0)
    assert not rd.lock_path.exists() and not rd.lock().is_locked()
    rd.lock_path.write_text(json.dumps({"pid": 2**22 + 12345, "host": socket.gethostname()}))
    assert rd.lock().is_stale()
    lock = rd.lock()
    lock.acquire()
    assert json.loads(rd.lock_path.read_text())["pid"] == os.getpid()
    lock.release()


@pytest.mark.multiprocess
def test_the_kernel_releases_the_lock_of_a_killed_process(tmp_path):
    path = tmp_path / "run.lock"
    code = (
        "import sys, time\nfrom ga_nas.storage.lock import RunLock\n"
        f"lock = RunLock({str(path)!r})\nlock.acquire()\nprint('held', flush=True)\ntime.sleep(60)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        with pytest.raises(CheckpointError, match=f"pid {proc.pid}"):
            RunLock(path).acquire(wait_s=0.0)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert path.exists()  # left behind, but not held
    lock = RunLock(path)
    lock.acquire(wait_s=0.0)
    lock.release()


def test_a_lock_of_another_host_is_named_and_taken_over_only_when_asked(tmp_path):
    rd = RunDirectory(tmp_path)
    rd.lock_path.write_text(json.dumps({"kind": "flock", "pid": 4242, "host": "old-container",
                                        "started": "2026-01-01T00:00:00+00:00"}))
    with pytest.raises(CheckpointError) as err:
        rd.lock().acquire()
    text = str(err.value)
    assert "pid 4242 on host old-container, taken " in text and "days ago" in text
    assert f"ga-nas resume {tmp_path} --break-lock" in err.value.render(flag_of)  # as the CLI shows it
    told = []
    lock = rd.lock()
    lock.acquire(break_lock=True, on_break=told.append)
    assert len(told) == 1 and "taking the lock over" in told[0] and "old-container" in told[0]
    assert json.loads(rd.lock_path.read_text())["host"] == socket.gethostname()
    lock.release()


def test_release_in_a_folder_that_became_unwritable_gives_the_lock_back_without_an_error(tmp_path, monkeypatch):
    """Before issue 24 the unlink's PermissionError replaced the error that ended the run, so the
    message named run.lock."""
    from pathlib import Path

    from ga_nas.storage.lock import RunLock

    lock = RunLock(tmp_path / "run.lock")
    lock.acquire()
    real_unlink = Path.unlink

    def refuse(self, *a, **k):
        if self.name == "run.lock":
            raise PermissionError(1, "Operation not permitted", str(self))
        return real_unlink(self, *a, **k)

    monkeypatch.setattr(Path, "unlink", refuse)
    lock.release()  # no exception
    assert not lock.held and not RunLock(tmp_path / "run.lock").is_locked()  # the flock went with the descriptor
