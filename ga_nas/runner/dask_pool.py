"""Dask as the run's worker pool (:class:`DaskPool`): an existing scheduler or a local TLS cluster.

The slot logic (retries, time limits, stop requests) is the pools' common base,
:class:`ga_nas.runner.slots.SlotPool`; this module adds what is Dask's own.
"""

from __future__ import annotations

import os
import time
from typing import Any

from ga_nas.runner.slots import (
    WORKER_ENV,
    SlotPool,
    TaskFn,
    one_torch_thread,
    quiet_resource_trackers,
    raised,
)


def _dask_call(fn: TaskFn, payload: Any, context: Any) -> tuple[Any, str]:
    one_torch_thread()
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


#: The Dask config keys of a client's TLS credentials (``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``, ...).
_CLIENT_TLS_KEYS = ("distributed.comm.tls.ca-file", "distributed.comm.tls.client.cert", "distributed.comm.tls.client.key")


def _client_security(address: str) -> Any:
    """The client side of ``address``'s security, from the Dask config; :class:`ConfigError` when
    a TLS address lacks the client's credentials or they cannot be loaded (distributed would
    fail with ``TypeError: TLS expects a ssl_context``, and only once the run has started)."""
    from distributed.comm.addressing import parse_address
    from distributed.security import Security

    from ga_nas.errors import ConfigError

    try:
        scheme = parse_address(address)[0]
        security = _loaded_security(address) or Security()
        args = security.get_connection_args("client")
    except (OSError, ValueError, TypeError, ImportError) as exc:  # unreadable certificates, a bad address
        raise ConfigError(f"runner.scheduler: {address!r}: {_first_line(exc)}") from None
    if scheme in ("tls", "wss") and args["ssl_context"] is None:
        raise ConfigError(
            f"runner.scheduler: {address!r} is a TLS address, but this process has no client TLS credentials: "
            f"set {', '.join(_CLIENT_TLS_KEYS)} in the Dask config (or the environment variables "
            "DASK_DISTRIBUTED__COMM__TLS__CA_FILE, DASK_DISTRIBUTED__COMM__TLS__CLIENT__CERT and "
            "DASK_DISTRIBUTED__COMM__TLS__CLIENT__KEY); see docs/operations.md"
        )
    return security


def _loaded_security(address: str) -> Any:
    """What ``distributed.client.security-loader`` gives for ``address`` (``None``: no loader),
    as a Client would ask it."""
    import dask
    from distributed.security import Security
    from distributed.utils import import_term

    term = dask.config.get("distributed.client.security-loader", None)
    if not term:
        return None
    security = import_term(term)({"address": address})
    return Security(**security) if isinstance(security, dict) else security


def probe_scheduler(address: str, timeout_s: float) -> None:
    """Connect to the Dask scheduler at ``address`` with this process's credentials (the
    handshake included, so TLS credentials the scheduler refuses are found too), then hang up.

    Raises :class:`ga_nas.errors.ConfigError` naming the address and what failed.
    """
    import asyncio
    import concurrent.futures

    from distributed.comm import connect

    from ga_nas.errors import ConfigError

    security = _client_security(address)

    async def attempt() -> None:
        comm = await connect(address, timeout=timeout_s, **security.get_connection_args("client"))
        await comm.close()

    try:
        try:
            asyncio.get_running_loop()
        except RuntimeError:  # no event loop in this thread: the usual case
            asyncio.run(attempt())
        else:  # called from inside an event loop (a notebook): connect from a thread of its own
            with concurrent.futures.ThreadPoolExecutor(1) as executor:
                executor.submit(asyncio.run, attempt()).result()
    except (TimeoutError, OSError, RuntimeError, TypeError, ValueError) as exc:
        raise ConfigError(
            f"runner.scheduler: cannot reach the Dask scheduler at {address!r} within {timeout_s:g} s "
            f"({_first_line(exc)}); start it, or check the address and the TLS credentials"
        ) from None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _one_line(exc: BaseException, limit: int = 200) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _worker_kernels() -> dict[str, Any]:
    """In a worker: what decides its kernels (:func:`ga_nas.machine.kernel_record`) and its CPU."""
    from ga_nas.machine import cpu_info, kernel_record

    return {**kernel_record(), "cpu": cpu_info().get("model")}


def kernel_warnings(records: dict[str, dict[str, Any]]) -> list[str]:
    """Warnings for the workers of an external cluster (address -> :func:`_worker_kernels`):
    those started without the kernel pins, and a cluster of different CPU models."""
    from ga_nas.machine import PINS

    out = []
    unpinned = sorted(a for a, r in records.items() if not r.get("pinned", True))
    if unpinned:
        missing = sorted({v for a in unpinned for v in records[a].get("missing", [])})
        shown = ", ".join(unpinned[:3]) + (f" and {len(unpinned) - 3} more" if len(unpinned) > 3 else "")
        out.append(
            f"runner.scheduler: {len(unpinned)} of {len(records)} Dask worker(s) started without the kernel pins "
            f"({shown}): on some CPUs a restart trained there in a batch differs in its last bits from the same "
            f"restart alone; start the workers with {' '.join(f'{v}={PINS[v]}' for v in missing)} in their "
            "environment (docs/operations.md, Machines)"
        )
    cpus = sorted({str(r.get("cpu")) for r in records.values()})
    if len(cpus) > 1:
        out.append(
            f"runner.scheduler: the Dask workers have {len(cpus)} CPU models ({'; '.join(cpus)}): results agree "
            "within the stated cross-machine tolerance, not necessarily bit for bit (docs/operations.md, Machines)"
        )
    return out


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


class DaskPool(SlotPool):
    """Tasks on a Dask cluster: an existing scheduler (``address``) or a ``LocalCluster``.

    ``address="local"`` starts a ``LocalCluster`` of ``n_workers`` single-threaded worker
    processes on 127.0.0.1 (closed with the pool), over TLS with credentials generated for the
    run (``Security.temporary()``), without a dashboard unless ``dashboard_address`` is given.
    Any other value is the address of a scheduler that must be trusted: it runs pickled code
    (docs/operations.md says how to secure one).

    Under an external scheduler, workers may come and go (killed, scaled down, restarted by
    their nanny): a task whose worker leaves while it runs is run again on another worker at
    once, without using up an attempt, up to ``distributed.scheduler.allowed-failures`` times
    (Dask's own rule, 3 by default); further losses count as failed attempts. On the local
    cluster a worker that dies fails the task it runs at once (a failed attempt: our retry
    policy decides); a task placed on a worker as it left runs again elsewhere (3 times).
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
            import distributed  # noqa: F401
        except ImportError as exc:  # pragma: no cover - the dask extra is missing
            from ga_nas.errors import ConfigError

            raise ConfigError(
                "runner.backend: dask needs the dask extra: pip install 'ga-nas[dask]'"
            ) from exc
        self._cluster = None
        self.lost_reruns = int(dask.config.get("distributed.scheduler.allowed-failures", 3) or 0)
        if address != "local":
            self._client = _connect(address)
        else:
            self._cluster, self._client = self._local_cluster(n_workers, dashboard_address)
            self.lost_reruns = 3  # its scheduler's allowed-failures is 0: our retry policy decides
        try:
            # The context becomes the result of a task rather than scattered data: if the workers
            # holding it die, the scheduler recomputes it from the task instead of losing it.
            with _quiet_large_graph_warning():
                self._context = self._client.submit(_identity, context, pure=False)
            self._context_value, self._context_resubmits = context, 0
            self._n = max(1, sum(self._client.nthreads().values()))
            self._warm_up()
        except BaseException:
            self.close()
            raise
        self._collateral: set[str] = set()
        self._placed: dict[int, str] = {}
        self._ready: dict[int, str] = {}  # slot -> the free worker _slot_ready found for it
        self._workers_seen: tuple[float, dict[str, int]] = (float("-inf"), {})
        self._no_worker_since: float | None = None

    def _local_cluster(self, n_workers: int, dashboard_address: str | None) -> tuple[Any, Any]:
        import dask
        from distributed import Client, LocalCluster

        # A worker that dies takes its task with it; our retry policy decides, instead of the
        # scheduler silently running the task on the next worker. Saturation 1.0: a worker
        # holds only the task it runs, so none waits behind a task that hangs.
        # TLS with a certificate made for this run: a process without it cannot connect, so
        # cannot run code in the workers (the scheduler executes whatever pickle it is sent).
        self.security = _run_security()
        quiet_resource_trackers()  # the nannies' processes: see ga_nas.runner.pool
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
            cluster = LocalCluster(
                n_workers=n_workers, threads_per_worker=1, processes=True,
                host="127.0.0.1", env=WORKER_ENV, security=self.security, protocol="tls://",
                dashboard_address=dashboard_address or "127.0.0.1:0",
                scheduler_kwargs={"dashboard": dashboard_address is not None},
            )
        return cluster, Client(cluster, set_as_default=False, security=self.security)

    def _n_slots(self) -> int:
        return self._n

    def kernel_warnings(self) -> list[str]:
        """For an external cluster, :func:`kernel_warnings` of its workers (a cluster this pool
        started has this process's pins: :data:`~ga_nas.runner.slots.WORKER_ENV`)."""
        if self._cluster is not None:
            return []
        try:
            records = self._client.run(_worker_kernels)
        except Exception as exc:  # a worker without ga-nas: the context check has said so already
            return [f"runner.scheduler: the Dask workers' kernel pins could not be read ({_one_line(exc)})"]
        return kernel_warnings(records)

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
        self._check_context()

    def _check_context(self) -> bool:
        """Whether the shared context had to be submitted again (a worker died while computing
        it, again after its holder died: tasks that needed it are not to blame); a
        :class:`ConfigError` if the cluster cannot load it (a scheduler or workers without ga-nas
        or a package the data needs): every task would be cancelled and run again, for ever."""
        from distributed import KilledWorker

        from ga_nas.errors import ConfigError

        if self._context.status != "error":
            return False
        exc = self._context.exception()
        if isinstance(exc, KilledWorker) and self._context_resubmits < 3:
            self._context_resubmits += 1
            with _quiet_large_graph_warning():
                self._context = self._client.submit(_identity, self._context_value, pure=False)
            return True
        raise ConfigError(
            f"runner.scheduler: the Dask cluster cannot load the run's data and evaluator "
            f"({_one_line(exc)}); its scheduler and workers need ga-nas and the packages of this "
            "environment installed"
        )

    def _workers(self, max_age_s: float = 0.5) -> dict[str, int]:
        """Address -> threads of the scheduler's workers, asked at most every ``max_age_s``."""
        seen, workers = self._workers_seen
        if time.monotonic() - seen > max_age_s:
            workers = dict(self._client.nthreads())
            self._workers_seen = (time.monotonic(), workers)
        return workers

    def _slot_ready(self, slot: int, patience_s: float = 120.0) -> bool:
        # A worker thread without a task of ours; none while a worker is being restarted, or
        # after one left the cluster: the loop goes on collecting the running tasks meanwhile.
        if self._free_worker() is not None:  # by the list of up to 0.5 s ago: confirm it now,
            self._workers(max_age_s=0.0)  # not to pin a task to a worker that left since
        address = self._free_worker()
        if address is not None:
            self._no_worker_since = None
            self._ready[slot] = address
            return True
        if self._placed:
            return False
        now = time.monotonic()
        if self._no_worker_since is None:
            self._no_worker_since = now
        elif now - self._no_worker_since > patience_s:
            from ga_nas.errors import GaNasError

            raise GaNasError(f"no Dask worker became available within {patience_s:g} s")
        return False

    def _free_worker(self) -> str | None:
        used: dict[str, int] = {}
        for address in self._placed.values():
            used[address] = used.get(address, 0) + 1
        for address, nthreads in sorted(self._workers().items()):
            if used.get(address, 0) < nthreads:
                return address
        return None

    def _submit(self, slot: int, fn: TaskFn, payload: Any) -> Any:
        # Pin every task to a worker thread of its own: a worker that dies, or is restarted
        # because its task hangs, then takes exactly one task with it.
        address = self._ready.pop(slot, None) or self._free_worker()  # found by _slot_ready just before
        assert address is not None
        self._placed[slot] = address
        return self._client.submit(
            _dask_call, fn, payload, self._context, pure=False, retries=0,
            workers=[address], allow_other_workers=False,
        )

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
        except BaseException as exc:
            if self._check_context():  # the task failed with its context, not by itself
                return False, None, None
            if isinstance(exc, KilledWorker):
                return False, None, None if collateral else "worker process died"
            if collateral or type(exc).__name__ == "FutureCancelledError":
                return False, None, None
            return False, None, raised(exc)

    def _worker_lost(self, slot: int, future: Any) -> bool:
        # The scheduler keeps a task pinned to a worker that is gone waiting for it (state
        # no-worker) until its time limit: an external one after any loss (it reschedules a lost
        # task, allowed-failures), the local cluster for a task placed on a worker as it left
        # (a task running when its worker dies fails at once there: KilledWorker).
        address = self._placed.get(slot)
        return address is not None and not future.done() and address not in self._workers()

    def _forget(self, slot: int, future: Any) -> None:
        self._placed.pop(slot, None)
        self._collateral.discard(future.key)
        future.cancel()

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


def _connect(address: str) -> Any:
    """A client of the external scheduler at ``address`` (:class:`ConfigError` if it cannot be had)."""
    from distributed import Client

    from ga_nas.errors import ConfigError

    security = _client_security(address)  # before a Client that would fail on them
    try:
        return Client(address, set_as_default=False, timeout=30, security=security)
    except (OSError, TypeError, RuntimeError) as exc:
        raise ConfigError(f"runner.scheduler: cannot reach the Dask scheduler at {address!r} ({_first_line(exc)})") from None
