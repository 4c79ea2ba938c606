"""An external Dask scheduler is checked before anything is written: a TLS address without the
client's credentials, a scheduler that is down, and credentials the scheduler refuses each end
in one line and exit status 2 within seconds, with no run directory."""

from __future__ import annotations

import socket
import time

import pytest
import yaml
from run_helpers import SMALL_RUN

pytest.importorskip("distributed")

from ga_nas.errors import ConfigError  # noqa: E402
from ga_nas.runner.preflight import SCHEDULER_PROBE_S  # noqa: E402


def _closed_port() -> int:
    """A port on 127.0.0.1 that nothing listens on (bound, then let go)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture
def config_path(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(SMALL_RUN))
    return path


def _run(cli, config_path, run_dir, scheduler):
    started = time.monotonic()
    code, out, err = cli("run", config_path, "--run-dir", run_dir, "-q",
                         "--set", "runner.backend=dask", "--set", f"runner.scheduler={scheduler}")
    return code, out, err, time.monotonic() - started


def test_a_tls_scheduler_without_client_credentials_is_refused_at_once(tmp_path, config_path, cli, monkeypatch):
    for name in ("CA_FILE", "CLIENT__CERT", "CLIENT__KEY"):
        monkeypatch.delenv(f"DASK_DISTRIBUTED__COMM__TLS__{name}", raising=False)
    run_dir = tmp_path / "run"
    code, out, err, took = _run(cli, config_path, run_dir, f"tls://127.0.0.1:{_closed_port()}")
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("ga-nas: error: runner.scheduler: "), err
    assert "is a TLS address, but this process has no client TLS credentials" in err
    assert "distributed.comm.tls.client.cert" in err and "DASK_DISTRIBUTED__COMM__TLS__CA_FILE" in err
    assert not run_dir.exists()
    assert took < 10, f"{took:.1f} s"  # no data generated, no scheduler waited for


def test_a_scheduler_that_is_down_is_refused_before_the_data_is_made(tmp_path, config_path, cli):
    run_dir = tmp_path / "run"
    address = f"tcp://127.0.0.1:{_closed_port()}"
    code, out, err, took = _run(cli, config_path, run_dir, address)
    assert code == 2, err
    assert err.count("\n") == 1, err
    assert err.startswith(f"ga-nas: error: runner.scheduler: cannot reach the Dask scheduler at '{address}' "
                          f"within {SCHEDULER_PROBE_S:g} s"), err
    assert "generating data" not in out + err  # refused before the data phase
    assert not run_dir.exists()
    assert took < SCHEDULER_PROBE_S + 10, f"{took:.1f} s"


def test_a_resume_onto_a_scheduler_that_is_down_changes_nothing(tmp_path, cli, make_config):
    from ga_nas.runner import start_run

    run_dir = tmp_path / "run"
    start_run(make_config(**{"runner.backend": "inline", "ga.generations": 1}), run_dir, handle_signals=False)
    before = {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}
    address = f"tcp://127.0.0.1:{_closed_port()}"
    code, out, err = cli("resume", run_dir, "--generations", "2", "--backend", "dask", "--scheduler", address, "-q")
    assert code == 2, err
    assert err.count("\n") == 1 and "cannot reach the Dask scheduler at" in err, err
    assert {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()} == before


@pytest.mark.multiprocess
def test_the_probe_passes_with_the_schedulers_credentials_and_refuses_others():
    """Against a live TLS scheduler (in this process): its own credentials connect; none, or
    another cluster's, are refused, each with the key and the reason."""
    import dask
    from distributed import LocalCluster
    from distributed.security import Security

    from ga_nas.runner.dask_pool import probe_scheduler

    security = Security.temporary()
    with LocalCluster(n_workers=0, processes=False, protocol="tls://", host="127.0.0.1", security=security,
                      dashboard_address="127.0.0.1:0", scheduler_kwargs={"dashboard": False}) as cluster:
        address = cluster.scheduler_address

        def credentials(sec):
            return {"distributed.comm.tls.ca-file": sec.tls_ca_file,
                    "distributed.comm.tls.client.cert": sec.tls_client_cert,
                    "distributed.comm.tls.client.key": sec.tls_client_key}

        with dask.config.set(credentials(security)):
            probe_scheduler(address, 5.0)  # no exception: connected and hung up
        with dask.config.set(credentials(Security.temporary())), pytest.raises(ConfigError) as refused:
            probe_scheduler(address, 2.0)
        assert str(refused.value).startswith(f"runner.scheduler: cannot reach the Dask scheduler at '{address}'")
        with pytest.raises(ConfigError, match="no client TLS credentials"):
            probe_scheduler(address, 2.0)
