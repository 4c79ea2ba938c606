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
