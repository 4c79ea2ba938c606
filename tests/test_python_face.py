"""The public Python face (issue 23, point 6): ``ga_nas.<name>`` loads lazily, without torch, and
the README's Python example runs as written."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _readme_python_block() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## From Python", 1)[1]
    match = re.search(r"```python\n(.*?)```", section, flags=re.S)
    assert match, "README.md: the From Python section has no python block"
    return match.group(1)


def test_import_ga_nas_loads_no_torch_or_pandas_and_names_load_on_first_use():
    code = ("import sys, ga_nas\n"
            "heavy = lambda: sorted(m for m in ('torch', 'pandas', 'typer') if m in sys.modules)\n"
            "assert heavy() == [], heavy()\n"
            "names = [ga_nas.run, ga_nas.resume, ga_nas.open_run, ga_nas.load_config, ga_nas.RunConfig]\n"
            "assert 'torch' not in sys.modules, 'torch loaded by the names'\n"
            "print(sorted(ga_nas.__all__))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    import ga_nas
    from ga_nas import api

    assert set(api.PUBLIC) == set(ga_nas._PUBLIC) and set(ga_nas.__all__) == {"__version__", *api.PUBLIC}
    assert ga_nas.open_run is api.open_run and ga_nas.RunConfig is api.RunConfig
    with pytest.raises(AttributeError, match="no attribute 'start'"):
        ga_nas.start  # noqa: B018


def test_the_readme_python_example_runs_as_written(tmp_path):
    (tmp_path / "configs").mkdir()
    shutil.copy(ROOT / "configs" / "quickstart.yaml", tmp_path / "configs" / "quickstart.yaml")
    out = subprocess.run([sys.executable, "-c", _readme_python_block()], capture_output=True, text=True, cwd=tmp_path,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    status, arch, fitness, *_ = out.stdout.split()
    assert status == "finished" and re.fullmatch(r"\d+(-\d+\(\w+\))+", arch) and 0 < float(fitness) <= 1
    import ga_nas

    run = ga_nas.open_run(tmp_path / "runs" / "from-python")
    assert run.config.ga.generations == 2 and f"{run.snapshot.ranking()[0].fitness:.4f}" == fitness


def test_api_misuse_is_a_type_error_naming_the_argument(tmp_path):
    import ga_nas

    with pytest.raises(TypeError, match=r"load_config\(path=...\): expected a file path, got int"):
        ga_nas.load_config(3)
    with pytest.raises(TypeError, match="overrides: expected a mapping or a list"):
        ga_nas.load_config(ROOT / "configs" / "quickstart.yaml", overrides="ga.generations=2")
    config = ga_nas.load_config(ROOT / "configs" / "quickstart.yaml", overrides=["ga.generations=3"])
    assert config.ga.generations == 3
    with pytest.raises(TypeError, match=r"run\(overrides=...\)"):
        ga_nas.run(config, tmp_path / "r", overrides={"ga.generations": 2})
    assert not (tmp_path / "r").exists()
