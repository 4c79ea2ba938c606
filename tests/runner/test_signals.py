"""SIGINT/SIGTERM stop a run at a safe point, at any moment (also while the workers start, and
when the whole process group is signalled, as a terminal's Ctrl-C and `timeout` do); the run
ends within seconds with exit status 3 and a resume hint, and the resumed run equals an
uninterrupted one. A SIGKILL of the main process takes its workers with it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from run_helpers import SMALL_RUN, history_rows_without_timing

from ga_nas.runner import resume_run, start_run

EXIT_STOPPED = 3


def _group(pgid: int) -> list[int]:
    """Live (not zombie) processes of a process group."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            stat = open(f"/proc/{name}/stat").read()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:
            found.append(int(name))
    return found


def _wait_until(condition, proc, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return
        if proc.poll() is not None:
            pytest.fail(f"the run ended before {what} (exit {proc.returncode})")
        time.sleep(0.01)
    pytest.fail(f"timed out waiting for {what}")


def _journal_lines(run_dir):
    path = run_dir / "evaluations.jsonl"
    return path.read_text().count("\n") if path.exists() else 0


def _start(path, run_dir):
    # a session of its own: the test signals the whole group, as a terminal or `timeout` does
    return subprocess.Popen(
        [sys.executable, "-m", "ga_nas.cli", "run", str(path), "--run-dir", str(run_dir), "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )


def _cleanup(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    deadline = time.monotonic() + 10
    while _group(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    for pid in _group(proc.pid):  # pragma: no cover - only after a failure
        os.kill(pid, signal.SIGKILL)


@pytest.fixture(scope="module")
def config_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("signals") / "small.yaml"
    path.write_text(yaml.safe_dump(SMALL_RUN))
    return path


@pytest.fixture(scope="module")
def straight(config_path, tmp_path_factory):
    from ga_nas.config import load_config
    from ga_nas.config.run import RunConfig

    run_dir = tmp_path_factory.mktemp("straight") / "run"
    start_run(load_config(config_path, RunConfig), run_dir, handle_signals=False)
    return run_dir


def _same_run(a, b):
    for name in ("history.csv", "generations.json"):
        x, y = ((d / name).read_text() for d in (a, b))
        if name == "history.csv":  # the timing columns differ, nothing else
            x, y = (history_rows_without_timing(t) for t in (x, y))
        assert x == y, name


@pytest.mark.parametrize(
    ("signum", "moment"),
    [(signal.SIGINT, "workers-starting"), (signal.SIGTERM, "mid-generation")],
)
@pytest.mark.multiprocess
def test_a_signal_to_the_process_group_stops_the_run_within_seconds_and_resume_finishes_it(
    tmp_path, config_path, straight, signum, moment
):
    run_dir = tmp_path / "run"
    proc = _start(config_path, run_dir)
    try:
        if moment == "workers-starting":  # the run directory is written: the workers are being started
            _wait_until(lambda: (run_dir / "run.json").exists(), proc, 120, "the run started")
        else:
            _wait_until(lambda: _journal_lines(run_dir) >= 1, proc, 120, "the first evaluation")
        os.killpg(proc.pid, signum)
        signalled = time.monotonic()
        out, err = proc.communicate(timeout=60)
        took = time.monotonic() - signalled
        assert took < 15, f"the run took {took:.1f} s to stop"
        deadline = time.monotonic() + 10
        while _group(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _group(proc.pid) == []
    finally:
        _cleanup(proc)
    assert proc.returncode == EXIT_STOPPED, err
    assert "Traceback" not in err and "Fatal Python error" not in err, err
    assert "stopped" in out and f"ga-nas resume {run_dir}" in out, out
    info = json.loads((run_dir / "run.json").read_text())
    assert info["status"] == "stopped" and info["generations"] < SMALL_RUN["ga"]["generations"]
    records = [json.loads(line) for line in (run_dir / "evaluations.jsonl").read_text().splitlines()] \
        if (run_dir / "evaluations.jsonl").exists() else []
    assert all(r["status"] == "ok" for r in records)  # an interrupted member is not journaled as failed
    resume_run(run_dir, backend="inline", handle_signals=False)  # any backend gives the same run
    _same_run(run_dir, straight)


def test_a_signal_in_the_first_second_ends_the_run_cleanly(tmp_path, config_path):
    run_dir = tmp_path / "run"
    proc = _start(config_path, run_dir)
    try:
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        _cleanup(proc)
    assert "Traceback" not in err, err
    if (run_dir / "run.json").exists():  # the machine was quick: the run had started
        assert proc.returncode == EXIT_STOPPED and f"ga-nas resume {run_dir}" in out
    else:  # stopped before anything was written
        assert proc.returncode == 130 and not run_dir.exists(), (proc.returncode, err)
        assert err.strip().splitlines()[-1].startswith("ga-nas: interrupted"), err


@pytest.mark.multiprocess
def test_sigkill_of_the_main_process_leaves_no_process_of_the_run(tmp_path, config_path):
    run_dir = tmp_path / "run"
    proc = _start(config_path, run_dir)
    try:
        _wait_until(lambda: _journal_lines(run_dir) >= 1, proc, 120, "the first evaluation")
        assert len(_group(proc.pid)) >= 3  # the main process, its workers, loky's resource tracker
        os.kill(proc.pid, signal.SIGKILL)  # the main process only, as the out-of-memory killer does
        proc.wait(timeout=30)
        killed = time.monotonic()
        while _group(proc.pid) and time.monotonic() - killed < 10:
            time.sleep(0.05)
        left = _group(proc.pid)
    finally:
        _cleanup(proc)
    assert left == [], f"processes left 10 s after the kill: {left}"
    summary = resume_run(run_dir, backend="inline", handle_signals=False)  # and the run resumes
    assert summary.status == "finished"


def _last_line(text):
    lines = text.strip().splitlines()
    return lines[-1] if lines else ""


@pytest.mark.parametrize("delay_s", [0.3, 0.8])
def test_sigterm_in_the_first_second_of_run_ends_with_a_message_and_status_130(tmp_path, config_path, delay_s):
    """Before issue 24: status 143 and no word (the default action of SIGTERM while torch loaded)."""
    run_dir = tmp_path / "run"
    proc = _start(config_path, run_dir)
    try:
        time.sleep(delay_s)
        os.killpg(proc.pid, signal.SIGTERM)
        out, err = proc.communicate(timeout=30)
    finally:
        _cleanup(proc)
    assert "Traceback" not in err, err
    if (run_dir / "run.json").exists():  # pragma: no cover - a machine quick enough to have started
        assert proc.returncode == EXIT_STOPPED and f"ga-nas resume {run_dir}" in out
        return
    assert proc.returncode == 130, (proc.returncode, err)
    assert _last_line(err).startswith("ga-nas: interrupted"), err
    assert not run_dir.exists()


def test_sigterm_in_the_first_second_of_resume_ends_with_a_message_and_changes_nothing(tmp_path, make_config):
    run_dir = tmp_path / "run"
    start_run(make_config(**{"runner.backend": "inline", "ga.generations": 1}), run_dir, handle_signals=False)
    before = {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}
    proc = subprocess.Popen(
        [sys.executable, "-m", "ga_nas.cli", "resume", str(run_dir), "--generations", "2", "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    try:
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGTERM)
        out, err = proc.communicate(timeout=30)
    finally:
        _cleanup(proc)
    assert proc.returncode == 130, (proc.returncode, err)
    assert "Traceback" not in err and _last_line(err).startswith("ga-nas: "), err
    assert "interrupted" in _last_line(err) or "aborted" in _last_line(err), err
    assert {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()} == before


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_data_generation_ends_the_run_within_two_seconds(tmp_path, signum):
    """configs/thesis_run1.yaml generates vehicle manoeuvres for tens of seconds; before issue 24
    a Ctrl-C there waited for the generation to end (about 40 s), then exited 130."""
    from testpaths import REPO_ROOT

    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ga_nas.cli", "run", str(REPO_ROOT / "configs" / "thesis_run1.yaml"),
         "--run-dir", str(run_dir)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
    )
    try:
        seen = []
        for line in proc.stdout:  # plain lines: stdout is not a terminal
            seen.append(line)
            if line.startswith("generating data"):
                break
        else:  # pragma: no cover - only after a failure
            pytest.fail(f"no 'generating data' line: {seen}")
        time.sleep(1.0)
        os.killpg(proc.pid, signum)
        signalled = time.monotonic()
        rest, _ = proc.communicate(timeout=60)
        took = time.monotonic() - signalled
    finally:
        _cleanup(proc)
    assert took < 2.0, f"{took:.1f} s after the signal"
    assert proc.returncode == 130, rest
    assert _last_line(rest) == "ga-nas: interrupted before the run started; nothing was written", rest
    assert "stopping after the running evaluations" not in rest
    assert not run_dir.exists()


def _rss_mib(pid):
    try:
        return int(open(f"/proc/{pid}/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:
        return 0.0


@pytest.mark.multiprocess
def test_sigkill_while_the_workers_start_takes_them_before_they_load_the_run(tmp_path, config_path):
    """Before issue 24 a worker bound itself to the main process only after unpickling the run's
    data and torch: orphans lived on for seconds and grew to 650 MB. Now the binding is the first
    thing unpickled: a worker killed while it starts never loads torch."""
    run_dir = tmp_path / "run"
    proc = _start(config_path, run_dir)
    try:
        def workers():
            found = []
            for pid in _group(proc.pid):
                try:
                    if "popen_loky_posix" in open(f"/proc/{pid}/cmdline").read():
                        found.append(pid)
                except OSError:
                    pass
            return found

        _wait_until(lambda: len(workers()) >= 1, proc, 120, "a worker process started")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        killed = time.monotonic()
        peak = 0.0
        while _group(proc.pid) and time.monotonic() - killed < 10:
            peak = max(peak, sum(_rss_mib(pid) for pid in _group(proc.pid)))
            time.sleep(0.02)
        left = _group(proc.pid)
    finally:
        _cleanup(proc)
    assert left == [], f"processes left 10 s after the kill: {left}"
    assert peak < 200, f"the orphans grew to {peak:.0f} MiB (they loaded torch and the data)"


# A signal whose handler raises while the main thread is inside a finalizer (a gc callback here;
# __del__ and weakref callbacks alike, many while torch imports) used to be dropped by Python
# ("Exception ignored in ..."): the command ran on to the end with exit 0 (seen under load, a
# SIGINT 0.5 s after the start). ga_nas.interrupts sends it again outside the finalizer.
_BOMB = """
import gc, os, signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)  # not the SIG_IGN a background job inherits
from ga_nas.cli import main
fired = []
def bomb(phase, info):
    handler = signal.getsignal(signal.SIGINT)
    if fired or phase != "start" or not callable(handler) or handler is signal.default_int_handler:
        return  # armed once the command's own handler is in place
    fired.append(1)
    os.kill(os.getpid(), signal.SIGINT)  # the handler runs inside this gc callback
    t = time.monotonic()
    while time.monotonic() - t < 0.02:
        pass
gc.callbacks.append(bomb)
main(sys.argv[1:])
"""


def _run_script(script, config_path, run_dir):
    """``ga-nas run`` of ``config_path`` by a Python script that wraps the CLI."""
    return subprocess.run([sys.executable, "-c", script, "run", str(config_path), "--run-dir", str(run_dir), "-q"],
                          capture_output=True, text=True, timeout=120)


def test_a_signal_that_lands_in_a_finalizer_still_interrupts_the_command(tmp_path, config_path):
    run_dir = tmp_path / "run"
    proc = _run_script(_BOMB, config_path, run_dir)
    assert proc.returncode == 130, (proc.returncode, proc.stderr)
    assert proc.stderr.strip().splitlines() == ["ga-nas: interrupted (SIGINT)"], proc.stderr
    assert not run_dir.exists()


# A handler whose exception never arrives (seen under load: SIGTERM 0.3 s after the start, the
# handler ran while compile() compiled a module for an import, and the run went on to the end
# with exit 0 and no word). Here the dropping is done in Python, deterministically.
_DROP = """
import os, signal, sys, time
import ga_nas.config
from ga_nas.cli import main
real = ga_nas.config.load_config
def dropping(*args, **kwargs):
    try:
        os.kill(os.getpid(), signal.SIGTERM)  # the command's handler raises in here
        time.sleep(0.05)
    except BaseException:
        pass  # as C code that clears the error does
    return real(*args, **kwargs)
ga_nas.config.load_config = dropping
main(sys.argv[1:])
"""


def test_an_interrupt_dropped_before_the_run_started_still_ends_it(tmp_path, config_path):
    run_dir = tmp_path / "run"
    proc = _run_script(_DROP, config_path, run_dir)
    assert proc.returncode == 130, (proc.returncode, proc.stderr)
    assert proc.stderr.strip().splitlines() == ["ga-nas: interrupted before the run started; nothing was written"]
    assert not run_dir.exists()


def test_redelivery_raises_the_dropped_interrupt_after_the_finalizer_and_leaves_other_errors_alone(tmp_path):
    script = tmp_path / "finalizer.py"
    script.write_text("""
import os, signal, sys, time
from ga_nas.interrupts import redeliver_swallowed_interrupts

class Stop(BaseException):
    pass

def handler(signum, frame):
    raise Stop(signum)

signal.signal(signal.SIGTERM, handler)

class Raises:
    def __init__(self, exc):
        self.exc = exc
    def __del__(self):
        if self.exc is None:
            os.kill(os.getpid(), signal.SIGTERM)  # the handler raises Stop inside __del__
            t = time.monotonic()
            while time.monotonic() - t < 0.02:
                pass
        else:
            raise self.exc

before = sys.unraisablehook
with redeliver_swallowed_interrupts(Stop):
    Raises(ValueError("not an interrupt"))  # reported by the previous hook, as without the block
    try:
        Raises(None)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            pass
        print("lost")
    except Stop as exc:
        print("raised", exc.args[0] == signal.SIGTERM)
print("restored", sys.unraisablehook is before)
""")
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split("\n")[:2] == ["raised True", "restored True"], proc.stdout
    assert "ValueError: not an interrupt" in proc.stderr and "Stop" not in proc.stderr, proc.stderr


def test_a_redelivered_interrupt_that_comes_back_inside_the_hook_is_sent_again(tmp_path):
    """On a loaded machine the timer's signal can arrive before the hook has returned (seen in CI
    with a 1 ms delay): raised inside the hook, it would be dropped again. Forced here: the first
    timer fires at once and the hook is held until its signal has been handled inside it."""
    script = tmp_path / "inside_hook.py"
    script.write_text("""
import os, signal, sys, threading, time
import ga_nas.interrupts as gi

class Stop(BaseException):
    pass

handled = []
def handler(signum, frame):
    handled.append(signum)
    raise Stop(signum)

signal.signal(signal.SIGTERM, handler)
timers = []
class Timer(threading.Timer):
    def __init__(self, interval, function, args):
        timers.append(self)
        super().__init__(0.0 if len(timers) == 1 else interval, function, args)
    def start(self):
        super().start()
        if len(timers) == 1:
            self.join()
            time.sleep(0.5)  # the signal is handled in this sleep, inside the hook
gi.threading.Timer = Timer

class Raises:
    def __del__(self):
        os.kill(os.getpid(), signal.SIGTERM)
        t = time.monotonic()
        while time.monotonic() - t < 0.02:
            pass

with gi.redeliver_swallowed_interrupts(Stop):
    try:
        Raises()
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            pass
        print("lost", len(timers), len(handled))
    except Stop:
        print("raised", len(timers), len(handled))
""")
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    # the first delivery in __del__, the second inside the hook (caught there), the third outside
    assert proc.stdout.split() == ["raised", "2", "3"], (proc.stdout, proc.stderr)
    assert proc.stderr == "", proc.stderr
