"""The run's Dask LocalCluster accepts only the run's own client: TLS with credentials made for
the run, no dashboard and no HTTP routes unless asked."""

from __future__ import annotations

import gc

import pytest

pytest.importorskip("distributed")
pytest.importorskip("cryptography")


def _double(payload, context):
    return payload * context


def _escape():
    return "ran inside a ga-nas worker"


def _attempt(Client, address, security):
    """What a foreign client's attempt to run code ends in: the exception, or its result.

    The garbage collector is off while a client starts: a client whose start failed is collected
    later, and distributed's ``Client.__del__`` closes it by joining the loop runner, which
    deadlocks when the collection happens inside the next client's start (which holds the loop
    runner's lock). Seen on CI as a hang in ``Client.__init__`` -> ``LoopRunner.start`` -> ``gc`` ->
    ``Client.__del__`` -> ``LoopRunner.stop``. So the failed client is collected at once, here.
    """
    for _ in range(3):
        gc.disable()
        try:
            client = Client(address, timeout=5, security=security, set_as_default=False)
        except (OSError, TypeError, TimeoutError) as exc:
            return exc.with_traceback(None)  # no frame of the failed client stays referenced
        except AssertionError:  # distributed's IO loop did not start within 10 s (a loaded machine)
            continue
        finally:
            gc.enable()
            gc.collect()
        try:  # pragma: no cover - only if the connection was accepted
            return client.submit(_escape).result(timeout=30)
        finally:
            client.close()
    pytest.fail("a Dask client could not even start its IO loop, three times")


@pytest.mark.multiprocess
def test_a_client_without_the_runs_credentials_cannot_submit_work():
    from distributed import Client
    from distributed.security import Security

    from ga_nas.runner.dask_pool import DaskPool

    pool = DaskPool(3, n_workers=1, timeout_s=120)
    try:
        address = pool._cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        # the run's own client works
        assert sorted(o.value for o in pool.map(_double, [("a", 2), ("b", 5)])) == [6, 15]
        # without credentials, or with credentials of another run, no connection at all
        for target, security in ((address, None), (address, Security.temporary()),
                                 (address.replace("tls://", "tcp://"), None)):
            refusal = _attempt(Client, target, security)
            assert isinstance(refusal, (OSError, TypeError, TimeoutError)), (target, security, refusal)
        http = pool._cluster.scheduler.http_server
        assert http.port != 8787 and http.address == "127.0.0.1"
        assert pool._cluster.scheduler.http_application.applications == []  # no routes: no dashboard
    finally:
        pool.close()
