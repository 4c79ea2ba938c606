"""An external Dask scheduler whose worker is SIGKILLed while it runs a task: the task runs again
on another worker at once (not after the time limit), without using up an attempt, and the run
journals what a run without the loss journals."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from ga_nas.runner.dask_pool import DaskPool  # noqa: E402
from ga_nas.runner.slots import WORKER_ENV  # noqa: E402
from ga_nas.storage.records import HOW_FIELDS
from ga_nas.testing.faults import FaultyTrainer, slow_marked_task  # noqa: E402  (importable by the cluster)

#: Fields of a journal record that say where and how long it ran, not what it is.
HOW = (*HOW_FIELDS, "sha256")


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _wait_for_workers(address: str, n: int, timeout_s: float = 60.0) -> None:
    from distributed import Client

    client = Client(address, set_as_default=False, timeout=30)
    try:
        client.wait_for_workers(n, timeout=timeout_s)
    finally:
        client.close()


@pytest.fixture
def external_cluster(tmp_path):
    """A scheduler and two single-threaded workers without nannies (a killed worker stays gone),
    started as a user would start them; yields the scheduler's address."""
    dask = str(Path(sys.executable).with_name("dask"))
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, **WORKER_ENV}
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen(
                [dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=tmp_path,
            ))
        _wait_for_workers(address, 2)
        yield address
    finally:
        for proc in procs:
            proc.kill()
            proc.wait()


def _kill_when_started(path: Path, timeout_s: float = 60.0) -> threading.Thread:
    """SIGKILL the process whose pid appears in ``path`` (once), from a thread."""
    def kill() -> None:
        deadline = time.monotonic() + timeout_s
        while not (path.exists() and path.read_text()) and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(0.3)  # well inside the task's (or training's) second or two
        if path.exists():
            os.kill(int(path.read_text()), signal.SIGKILL)

    thread = threading.Thread(target=kill, daemon=True)
    thread.start()
    return thread


@pytest.mark.multiprocess
def test_the_task_of_a_killed_worker_runs_again_at_once_without_using_an_attempt(external_cluster, tmp_path):
    markers = tmp_path / "markers"
    markers.mkdir()
    tasks = [(name, (name, str(markers), 2.0)) for name in ("a", "b", "c")]
    with DaskPool(2, address=external_cluster, timeout_s=60, retries=0) as pool:
        killer = _kill_when_started(markers / "a.pid")
        started = time.monotonic()
        outcomes = {o.task_id: o for o in pool.map(slow_marked_task, tasks)}
        took = time.monotonic() - started
        killer.join()
    assert sorted(outcomes) == ["a", "b", "c"]
    for name, outcome in outcomes.items():  # retries=0: a loss counted as an attempt would fail "a"
        assert outcome.ok and outcome.value == name * 2, outcome
        assert outcome.attempts == 1 and outcome.failures == (), outcome
    assert took < 30, f"{took:.1f} s: the lost task waited for its time limit (60 s)"


def _what(run_dir: Path) -> list[str]:
    lines = (run_dir / "evaluations.jsonl").read_text().splitlines()
    return sorted(json.dumps({k: v for k, v in json.loads(line).items() if k not in HOW}, sort_keys=True)
                  for line in lines)


@pytest.mark.multiprocess
def test_a_run_that_loses_a_worker_journals_what_a_run_without_the_loss_does(external_cluster, tmp_path, make_config):
    from ga_nas.runner import start_run

    reference = make_config(**{"runner.workers": 2, "ga.generations": 2})
    start_run(reference, tmp_path / "loky", handle_signals=False)

    config = make_config(**{"runner.backend": "dask", "runner.scheduler": external_cluster,
                            "runner.eval_timeout_s": 60, "runner.retries": 0, "ga.generations": 2})
    pid_file = tmp_path / "first.pid"  # written by the first training, in the worker that runs it
    trainer = FaultyTrainer(config.trainer_config().model_dump(mode="json"), delay_s=1.0, pid_file=str(pid_file),
                            delay_only_first=True)
    killer = _kill_when_started(pid_file, timeout_s=120)
    started = time.monotonic()
    summary = start_run(config, tmp_path / "dask", trainer=trainer, handle_signals=False)
    took = time.monotonic() - started
    killer.join()
    assert summary.status == "finished"
    assert took < 60, f"{took:.1f} s: a task waited for its time limit"
    assert _what(tmp_path / "dask") == _what(tmp_path / "loky")  # attempts 1, no failures, same errors


class _NotOnTheCluster:
    """A context the cluster cannot unpickle: the scheduler cannot import this test module."""


@pytest.mark.multiprocess
def test_a_cluster_that_cannot_load_the_context_is_named_at_once(external_cluster):
    from ga_nas.errors import ConfigError

    started = time.monotonic()
    with pytest.raises(ConfigError) as refused:
        DaskPool(_NotOnTheCluster(), address=external_cluster, timeout_s=60)
    assert str(refused.value).startswith("runner.scheduler: the Dask cluster cannot load the run's data and evaluator (")
    assert "need ga-nas and the packages of this environment installed" in str(refused.value)
    assert time.monotonic() - started < 30  # before: every task cancelled and run again, for ever


def test_the_kernel_warnings_name_unpinned_workers_and_mixed_cpus():
    from ga_nas.runner.dask_pool import kernel_warnings

    pinned = {"pinned": True, "missing": [], "cpu": "AMD EPYC"}
    bare = {"pinned": False, "missing": ["MKL_CBWR"], "cpu": "AMD EPYC"}
    assert kernel_warnings({"tcp://a": pinned, "tcp://b": pinned}) == []
    (text,) = kernel_warnings({"tcp://a": pinned, "tcp://b": bare})
    assert text.startswith("runner.scheduler: 1 of 2 Dask worker(s) started without the kernel pins (tcp://b)")
    assert "MKL_CBWR=AVX2" in text
    (mixed,) = kernel_warnings({"tcp://a": pinned, "tcp://b": {**pinned, "cpu": "Intel Xeon"}})
    assert "2 CPU models (AMD EPYC; Intel Xeon)" in mixed


@pytest.mark.multiprocess
def test_an_external_worker_started_without_the_pins_is_named(tmp_path):
    from ga_nas.machine import PINS, SET_BY_GA_NAS, wanted_pins

    if not wanted_pins():
        pytest.skip("no kernel pins on this CPU")
    dask = str(Path(sys.executable).with_name("dask"))
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bare = {k: v for k, v in os.environ.items() if k not in (*PINS, SET_BY_GA_NAS)}
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env={**os.environ, **WORKER_ENV})]
    try:
        for env in ({**os.environ, **WORKER_ENV}, {**bare, **WORKER_ENV}):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard"],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=tmp_path))
        _wait_for_workers(address, 2)
        with DaskPool(2, address=address, timeout_s=60) as pool:
            warnings = pool.kernel_warnings()
    finally:
        for proc in procs:
            proc.kill()
            proc.wait()
    assert len(warnings) == 1 and "1 of 2 Dask worker(s) started without the kernel pins" in warnings[0], warnings
