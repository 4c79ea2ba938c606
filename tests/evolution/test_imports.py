"""The import boundaries of the GA side: encoding is pure, fitness has no torch, only evolution has DEAP."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def modules_after_import(package: str) -> set[str]:
    code = f"import sys, {package}; print(' '.join(sorted(m.split('.')[0] for m in sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return set(out.stdout.split())


@pytest.mark.parametrize(
    "package, forbidden",
    [
        ("ga_nas.encoding", {"torch", "joblib", "deap", "numpy", "pydantic"}),
        ("ga_nas.fitness", {"torch", "joblib", "deap"}),
        ("ga_nas.evolution", {"torch", "joblib", "dask"}),
        ("ga_nas.config.ga", {"torch", "deap", "numpy"}),
    ],
)
def test_package_imports_stay_within_bounds(package, forbidden):
    assert not modules_after_import(package) & forbidden
