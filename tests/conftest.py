"""Shared fixtures."""

from __future__ import annotations

import os

import pytest

# Tests must not depend on how many threads the machine offers.
os.environ.setdefault("OMP_NUM_THREADS", "1")

from testpaths import ORACLE_DIR, PAC2002_TIR, REPO_ROOT, TVD3_TIR, TYRE_DIR  # noqa: F401  (re-exported)


@pytest.fixture
def cli(capsys):
    """Run the ``ga-nas`` CLI in-process: ``code, out, err = cli("dataset", "info", path)``."""
    from ga_nas.cli import main

    def _run(*args: str) -> tuple[int, str, str]:
        try:
            main([str(a) for a in args])
            code = 0
        except SystemExit as exc:  # typer/click and our error handler exit this way
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        captured = capsys.readouterr()
        return code, captured.out, captured.err

    return _run


@pytest.fixture
def make_config():
    """``make_config(**{"runner.workers": 1})``: the small run config of ``run_helpers``, with dotted-key changes."""
    from run_helpers import small_config

    return small_config


#: The determinism and fingerprint tests: alone = batched = grouped trainings, the same bits in
#: another process, data fingerprints against old files, old run directories resumed and exported,
#: a resume equal to a straight run, the data check. tests/test_isa_matrix.py runs them again under
#: another instruction-set setting, so a machine-dependent bit fails here, not first on a user's.
ISA_MODULES = (
    "training/test_kernels.py", "training/test_lm.py", "training/test_trainer_contract.py",
    "datasets/test_sidecar.py", "datasets/test_dataset_make.py", "datasets/test_digest.py",
    "datasets/test_vehicle_data.py", "storage/test_old_run_dirs.py", "runner/test_data_check.py",
    "runner/test_resume.py", "export/test_export.py",
)


def pytest_collection_modifyitems(config, items):
    tests_dir = os.path.dirname(os.path.abspath(__file__))
    for item in items:
        relative = os.path.relpath(str(item.fspath), tests_dir).replace(os.sep, "/")
        if relative in ISA_MODULES:
            item.add_marker(pytest.mark.isa)


@pytest.fixture(autouse=True)
def _stop_signals_left_as_they_were():
    """A test that leaves SIGINT or SIGTERM changed in the test process fails (the processes the
    later tests start would inherit an ignored SIGTERM and run on when told to stop)."""
    import signal

    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    after = {s: signal.getsignal(s) for s in before}
    for s, handler in before.items():
        signal.signal(s, handler)
    changed = [signal.Signals(s).name for s in before if after[s] is not before[s]]
    assert not changed, f"the test left {', '.join(changed)} changed: {after}"
