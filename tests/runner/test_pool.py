"""The worker pools keep the pool contract (ga_nas.testing.pool_contract); the inline pool retries."""

from __future__ import annotations

import pytest

from ga_nas.runner.dask_pool import DaskPool
from ga_nas.runner.pool import InlinePool, LokyPool
from ga_nas.testing.faults import task
from ga_nas.testing.pool_contract import PoolContract


@pytest.mark.multiprocess
class TestLokyPool(PoolContract):
    retries = 1

    @pytest.fixture
    def make_pool(self):
        return lambda context: LokyPool(2, context, timeout_s=2.0, retries=self.retries)


@pytest.mark.multiprocess
class TestDaskLocalCluster(PoolContract):
    retries = 0

    @pytest.fixture
    def make_pool(self):
        return lambda context: DaskPool(context, address="local", n_workers=2, timeout_s=2.0, retries=self.retries)


def test_inline_pool_retries_exceptions():
    tasks = [("a", ("ok", 1.0)), ("b", ("raise", 2.0))]
    with InlinePool({"scale": 2.0}, retries=2) as pool:
        out = {o.task_id: o for o in pool.map(task, tasks)}
    assert out["a"].value == 2.0 and out["b"].attempts == 3 and not out["b"].ok


def test_pool_arguments_are_checked():
    with pytest.raises(ValueError):
        LokyPool(0, {})
    with pytest.raises(ValueError):
        LokyPool(1, {}, timeout_s=0)


def _threads_seen(payload, context):
    import torch
    from threadpoolctl import threadpool_info

    return sorted({lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}), \
        torch.get_num_threads()


def test_the_inline_pool_trains_on_one_thread_of_torch_and_of_numpys_blas_as_a_worker_does():
    """The LM grams run as a BLAS syrk through numpy: one torch thread alone left OpenBLAS on one
    thread per core in the inline backend (the workers get one by WORKER_ENV)."""
    import torch
    from threadpoolctl import threadpool_limits

    before = torch.get_num_threads()
    with threadpool_limits(limits=2, user_api="blas"):
        torch.set_num_threads(2)
        try:
            with InlinePool({}) as pool:
                (outcome,) = pool.map(_threads_seen, [("a", None)])
            after = torch.get_num_threads()
        finally:
            torch.set_num_threads(before)
    assert outcome.ok and outcome.value == ([1], 1)
    assert after == 2  # restored


_WORKER_ENDS = """
import os, sys
from ga_nas.runner.pool import LokyPool

def work(payload, context):
    import atexit
    atexit.register(lambda: sys.stdout.write("the task's exit handler ran"))
    sys.stdout.write(f"the worker says {payload}")  # no newline, no flush
    return os.getpid()

with LokyPool(1, {}) as pool:
    (out,) = pool.map(work, [("a", "hello")])
try:
    os.kill(out.value, 0)
    print(" | still running")
except ProcessLookupError:
    print(" | gone")
"""


@pytest.mark.multiprocess
def test_a_closed_worker_ends_at_once_after_its_output_and_its_tasks_exit_handlers():
    """A closed loky worker leaves without Python's finalisation (lifetime.end_without_finalising):
    what its tasks wrote and the exit handlers they registered still come out, and it is gone."""
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-c", _WORKER_ENDS], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "the worker says hello" in proc.stdout and "the task's exit handler ran" in proc.stdout
    assert proc.stdout.rstrip().endswith("| gone"), proc.stdout
    assert "Traceback" not in proc.stderr and "leaked" not in proc.stderr, proc.stderr
