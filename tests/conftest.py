"""Shared fixtures."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# Tests must not depend on how many threads the machine offers.
os.environ.setdefault("OMP_NUM_THREADS", "1")

REPO_ROOT = Path(__file__).resolve().parents[1]
# Copies of ../shared/reference kept in the repository, so a clean clone tests on its own.
TYRE_DIR = REPO_ROOT / "ga_nas" / "data" / "tyres"
ORACLE_DIR = REPO_ROOT / "tests" / "data" / "oracles"
TVD3_TIR = TYRE_DIR / "pacejka2012_tvd3_reference_205_60R15_MF61.tir"
PAC2002_TIR = TYRE_DIR / "chrono_mf_185_80R14_PAC2002.tir"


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
