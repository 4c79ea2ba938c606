"""Dask as the run's worker pool (:class:`DaskPool`): an existing scheduler or a local TLS cluster.

The slot logic (retries, time limits, stop requests) is the pools' common base,
:class:`ga_nas.runner.pool._SlotPool`; this module adds what is Dask's own.
"""

from __future__ import annotations

import os
import time
from typing import Any

from ga_nas.runner.pool import WORKER_ENV, TaskFn, _one_torch_thread, _raised, _SlotPool


def _dask_call(fn: TaskFn, payload: Any, context: Any) -> tuple[Any, str]:
    _one_torch_thread()
    try:
        from distributed import get_worker

        name = f"dask:{get_worker().address}"
    except Exception:  # pragma: no cover
        name = f"dask:pid{os.getpid()}"
    return fn(payload, context), name


def _run_security() -> Any:
    try:
        from distributed.security import Security

        return Security.temporary()
    except ImportError as exc:  # pragma: no cover - the dask extra without cryptography
        from ga_nas.errors import ConfigError

        raise ConfigError(
            "runner.backend: dask: the local cluster runs over TLS and needs the cryptography package: "
            "pip install 'ga-nas[dask]'"
        ) from exc


def _touch(context: Any) -> None:
    return None


def _identity(value: Any) -> Any:
    return value


def _quiet_large_graph_warning():
    import contextlib
    import warnings

    @contextlib.contextmanager
    def manager():
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*[Ll]arge object.*")
            yield

    return manager()


class DaskPool(_SlotPool):
    """Tasks on a Dask cluster: an existing scheduler (``address``) or a ``LocalCluster``.

    ``address="local"`` starts a ``LocalCluster`` of ``n_workers`` single-threaded worker
    processes on 127.0.0.1 (closed with the pool), over TLS with credentials generated for the
    run (``Security.temporary()``), without a dashboard unless ``dashboard_address`` is given.
    Any other value is the address of a scheduler that must be trusted: it runs pickled code
    (docs/operations.md says how to secure one).
    """

    def __init__(
        self,
        context: Any,
        *,
        address: str = "local",
        n_workers: int = 2,
        timeout_s: float | None = None,
        retries: int = 0,
        dashboard_address: str | None = None,
    ) -> None:
        super().__init__(timeout_s=timeout_s, retries=retries)
        try:
            import dask
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - the dask extra is missing
            from ga_nas.errors import ConfigError

            raise ConfigError(
                "runner.backend: dask needs the dask extra: pip install 'ga-nas[dask]'"
            ) from exc
        self._cluster = None
        if address == "local":
            # A worker that dies takes its task with it; our retry policy decides, instead of the
            # scheduler silently running the task on the next worker. Saturation 1.0: a worker
            # holds only the task it runs, so none waits behind a task that hangs.
            # TLS with a certificate made for this run: a process without it cannot connect, so
            # cannot run code in the workers (the scheduler executes whatever pickle it is sent).
            self.security = _run_security()
            # Dask always opens an HTTP listener on the scheduler (8787 by default) and on each
            # worker; without a dashboard asked for, it gets a random port on 127.0.0.1 and no routes.
            quiet_http = {} if dashboard_address else {
                "distributed.scheduler.http.routes": [], "distributed.worker.http.routes": [],
            }
            with dask.config.set({
                "distributed.scheduler.allowed-failures": 0,
                "distributed.scheduler.worker-saturation": 1.0,
                **quiet_http,
            }):
                self._cluster = LocalCluster(
                    n_workers=n_workers, threads_per_worker=1, processes=True,
                    host="127.0.0.1", env=WORKER_ENV, security=self.security, protocol="tls://",
                    dashboard_address=dashboard_address or "127.0.0.1:0",
                    scheduler_kwargs={"dashboard": dashboard_address is not None},
                )
            self._client = Client(self._cluster, set_as_default=False, security=self.security)
        else:
            try:
                self._client = Client(address, set_as_default=False, timeout=30)
            except OSError as exc:
                from ga_nas.errors import ConfigError

                raise ConfigError(f"runner.scheduler: cannot reach the Dask scheduler at {address!r} ({exc})") from None
        # The context becomes the result of a task rather than scattered data: if the workers
        # holding it die, the scheduler recomputes it from the task instead of losing it.
        with _quiet_large_graph_warning():
            self._context = self._client.submit(_identity, context, pure=False)
        self._n = max(1, sum(self._client.nthreads().values()))
        self._warm_up()
        self._collateral: set[str] = set()
        self._placed: dict[int, str] = {}

    def _n_slots(self) -> int:
        return self._n

    def _warm_up(self, patience_s: float = 300.0) -> None:
        """Bring the context to every worker before any task's time limit starts counting.

        As with loky's start-up ping: the first transfer of the context to a worker (a TLS
        connection between workers, the unpickling of the data) is not the member's time.
        """
        workers = sorted(self._client.scheduler_info(n_workers=-1)["workers"])
        futures = [
            self._client.submit(_touch, self._context, pure=False, workers=[w], allow_other_workers=False)
            for w in workers
        ]
        for future in futures:
            try:
                future.result(timeout=patience_s)
            except Exception:  # a worker that died meanwhile: the task slots handle it
                pass

    def _submit(self, slot: int, fn: TaskFn, payload: Any) -> Any:
        # Pin every task to a worker thread of its own: a worker that dies, or is restarted
        # because its task hangs, then takes exactly one task with it.
        address = self._free_worker()
        self._placed[slot] = address
        return self._client.submit(
            _dask_call, fn, payload, self._context, pure=False, retries=0,
            workers=[address], allow_other_workers=False,
        )

    def _free_worker(self, patience_s: float = 120.0) -> str:
        deadline = time.monotonic() + patience_s
        while True:
            workers = self._client.scheduler_info(n_workers=-1)["workers"]
            used: dict[str, int] = {}
            for address in self._placed.values():
                used[address] = used.get(address, 0) + 1
            for address, info in sorted(workers.items()):
                if used.get(address, 0) < info.get("nthreads", 1):
                    return address
            if time.monotonic() > deadline:
                from ga_nas.errors import GaNasError

                raise GaNasError(f"no Dask worker became available within {patience_s:g} s")
            time.sleep(0.2)  # a worker is being restarted

    def _wait_any(self, futures: list[Any], timeout: float | None) -> None:
        import threading

        # distributed.wait needs a default client; a done-callback does not.
        event = threading.Event()
        for future in futures:
            future.add_done_callback(lambda _f: event.set())
        if not any(f.done() for f in futures):
            event.wait(timeout)

    def _collect(self, slot: int, future: Any) -> tuple[bool, Any, str | None]:
        from distributed import KilledWorker

        self._placed.pop(slot, None)
        collateral = future.key in self._collateral
        self._collateral.discard(future.key)
        try:
            return True, future.result(), ""
        except KilledWorker:
            return False, None, None if collateral else "worker process died"
        except BaseException as exc:
            if collateral or type(exc).__name__ == "FutureCancelledError":
                return False, None, None
            return False, None, _raised(exc)

    def _stop(self, slot: int, future: Any) -> None:
        self._placed.pop(slot, None)
        processing = self._client.processing()
        workers = [w for w, keys in processing.items() if future.key in keys]
        for worker in workers:  # tasks that share the restarted worker are not to blame
            self._collateral.update(k for k in processing[worker] if k != future.key)
        future.cancel()
        if workers:
            self._client.restart_workers(workers)

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()
