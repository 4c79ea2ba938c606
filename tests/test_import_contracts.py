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


def test_the_runner_contracts_cover_every_runner_module_but_the_pools():
    """Issue 23, point 7: a new runner module is inside the contract "joblib and Dask only in the pool
    modules" from the start (a module left out of both lists fails here)."""
    import tomllib

    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]
    covered = {m for c in contracts if c["type"] == "forbidden" and "joblib" in c["forbidden_modules"]
               for m in c["source_modules"] if m.startswith("ga_nas.runner")}
    runner = ROOT / "ga_nas" / "runner"
    modules = {"ga_nas.runner", *(f"ga_nas.runner.{p.stem}" for p in runner.glob("*.py") if p.stem != "__init__")}
    assert modules - covered == {"ga_nas.runner.pool", "ga_nas.runner.dask_pool"}


def test_the_layers_drawn_in_docs_architecture_md_are_the_contract_s():
    """docs/architecture.md's diagram names the layers of the contract, top to bottom, and nothing else."""
    import re
    import tomllib

    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]
    (layers,) = [c["layers"] for c in contracts if c["type"] == "layers"]
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    block = text.split("## Packages and the direction of imports", 1)[1].split("```", 2)[1]
    drawn = []
    for line in block.strip("\n").splitlines():
        if line[:1].strip():  # a layer's line (continuations are indented)
            names = re.match(r"^([a-z_]+(?: \| [a-z_]+)*)", line).group(1).split(" | ")
            drawn.append({f"ga_nas.{n}" for n in names})
    assert drawn == [{m.strip() for m in layer.split("|")} for layer in layers]
