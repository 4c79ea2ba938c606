from __future__ import annotations

import pytest

from ga_nas.runner.pool import DaskPool, InlinePool, LokyPool
from ga_nas.testing.faults import task

TASKS = [("a", ("ok", 1.0)), ("b", ("raise", 2.0)), ("c", ("exit", 3.0)), ("d", ("hang", 4.0)), ("e", ("ok", 5.0))]


def _run(pool):
    with pool:
        return {o.task_id: o for o in pool.map(task, TASKS)}


def _check(outcomes, retries):
    assert set(outcomes) == {"a", "b", "c", "d", "e"}
    assert outcomes["a"].ok and outcomes["a"].value == 10.0
    assert outcomes["e"].ok and outcomes["e"].value == 50.0 and outcomes["e"].attempts == 1
    for tid, reason in [("b", "raised RuntimeError: injected failure"), ("c", "worker process died"),
                        ("d", "ran past the time limit")]:
        out = outcomes[tid]
        assert not out.ok and out.value is None
        assert out.error.startswith(reason), out.error
        assert out.attempts == retries + 1 and len(out.failures) == retries + 1


def test_loky_pool_isolates_raise_crash_and_hang():
    _check(_run(LokyPool(2, {"scale": 10.0}, timeout_s=2.0, retries=1)), retries=1)


def test_dask_local_cluster_isolates_raise_crash_and_hang():
    _check(_run(DaskPool({"scale": 10.0}, address="local", n_workers=2, timeout_s=2.0, retries=0)), retries=0)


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
