"""Paths of the test data: copies of ../shared/reference kept in the repository, so a clean
clone tests on its own. Import as ``from testpaths import TVD3_TIR`` (tests/ is on sys.path).
"""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
TYRE_DIR = REPO_ROOT / "ga_nas" / "data" / "tyres"
ORACLE_DIR = REPO_ROOT / "tests" / "data" / "oracles"
TVD3_TIR = TYRE_DIR / "pacejka2012_tvd3_reference_205_60R15_MF61.tir"
PAC2002_TIR = TYRE_DIR / "chrono_mf_185_80R14_PAC2002.tir"
