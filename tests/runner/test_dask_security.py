"""The run's Dask LocalCluster accepts only the run's own client: TLS with credentials made for
the run, no dashboard and no HTTP routes unless asked."""

from __future__ import annotations

import pytest

pytest.importorskip("distributed")
pytest.importorskip("cryptography")


def _double(payload, context):
    return payload * context


def _escape():
    return "ran inside a ga-nas worker"


def test_a_client_without_the_runs_credentials_cannot_submit_work():
    from distributed import Client
    from distributed.security import Security

    from ga_nas.runner.pool import DaskPool

    pool = DaskPool(3, n_workers=1, timeout_s=120)
    try:
        address = pool._cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        # the run's own client works
        assert sorted(o.value for o in pool.map(_double, [("a", 2), ("b", 5)])) == [6, 15]
        # without credentials, or with credentials of another run, no connection at all
        for security in (None, Security.temporary()):
            with pytest.raises((OSError, TypeError, TimeoutError)):
                client = Client(address, timeout=3, security=security, set_as_default=False)
                try:  # pragma: no cover - only if the connection was accepted
                    client.submit(_escape).result(timeout=10)
                finally:
                    client.close()
        with pytest.raises(OSError):  # nor over plain TCP
            Client(address.replace("tls://", "tcp://"), timeout=3, set_as_default=False)
        http = pool._cluster.scheduler.http_server
        assert http.port != 8787 and http.address == "127.0.0.1"
        assert pool._cluster.scheduler.http_application.applications == []  # no routes: no dashboard
    finally:
        pool.close()
