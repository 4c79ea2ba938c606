"""The import contracts of docs/architecture.md hold ([tool.importlinter] in pyproject.toml)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_lint_imports_keeps_every_contract():
    pytest.importorskip("importlinter")
    exe = shutil.which("lint-imports")
    if exe is None:  # pragma: no cover - installed with the package
        pytest.skip("lint-imports is not on PATH")
    out = subprocess.run([exe, "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout[-4000:]
    import tomllib

    n = len(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"])
    assert n >= 6 and "0 broken" in out.stdout and f"{n} kept" in out.stdout
