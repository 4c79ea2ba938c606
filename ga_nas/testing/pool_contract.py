"""The contract every fault-isolating worker pool keeps, as a pytest suite a new pool joins by a
fixture (as Optuna's sampler tests)::

    from ga_nas.testing.pool_contract import PoolContract

    class TestMyPool(PoolContract):
        retries = 1

        @pytest.fixture
        def make_pool(self):
            return lambda context: MyPool(context, timeout_s=2.0, retries=self.retries)

``make_pool(context)`` returns a pool (a context manager with ``map(fn, tasks)`` yielding one
:class:`~ga_nas.runner.slots.TaskOutcome` per ``(task_id, payload)``) whose time limit is about
two seconds. The suite runs five tasks of :func:`ga_nas.testing.faults.task`: two that succeed, one
that raises, one that kills its worker process and one that hangs; the good ones must succeed with
the shared context applied (the last at its first attempt), each bad one must fail with its own reason
after ``retries + 1`` attempts, and no task may be lost or reported twice.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, ClassVar

import pytest

from ga_nas.testing.faults import kernels, task

TASKS = [("a", ("ok", 1.0)), ("b", ("raise", 2.0)), ("c", ("exit", 3.0)), ("d", ("hang", 4.0)), ("e", ("ok", 5.0))]
FAILURES = {"b": "raised RuntimeError: injected failure", "c": "worker process died", "d": "ran past the time limit"}


class PoolContract:
    """Subclasses provide the ``make_pool`` fixture and may set ``retries``."""

    retries: ClassVar[int] = 0

    @pytest.fixture
    def make_pool(self) -> Callable[[Any], Any]:  # pragma: no cover - a subclass provides it
        raise NotImplementedError("a PoolContract subclass must define the make_pool fixture")

    def test_isolates_raise_crash_and_hang(self, make_pool: Callable[[Any], Any]) -> None:
        with make_pool({"scale": 10.0}) as pool:
            outcomes = list(pool.map(task, TASKS))
        ids = [o.task_id for o in outcomes]
        assert sorted(ids) == ["a", "b", "c", "d", "e"]  # every task once
        by_id = {o.task_id: o for o in outcomes}
        assert by_id["a"].ok and by_id["a"].value == 10.0, by_id["a"]
        assert by_id["e"].ok and by_id["e"].value == 50.0 and by_id["e"].attempts == 1
        for tid, reason in FAILURES.items():
            out = by_id[tid]
            assert not out.ok and out.value is None
            assert out.error is not None and out.error.startswith(reason), out.error
            assert out.attempts == self.retries + 1 and len(out.failures) == self.retries + 1

    def test_workers_compute_with_the_pinned_kernels(self, make_pool: Callable[[Any], Any]) -> None:
        from ga_nas.machine import wanted_pins

        with make_pool({"scale": 1.0}) as pool:
            (outcome,) = list(pool.map(kernels, [("k", None)]))
        assert outcome.ok, outcome.error
        record = outcome.value
        assert record["pinned"] and not record["missing"], record  # in the worker's starting environment
        for var, value in wanted_pins().items():
            assert record["variables"][var] == os.environ.get(var, value)
        if "mkl_cnr_branch" in record:  # MKL reports its CNR mode: on (AVX2 on Intel, AUTO elsewhere)
            assert record["mkl_cnr_branch"] != "OFF"


__all__ = ["FAILURES", "TASKS", "PoolContract"]
