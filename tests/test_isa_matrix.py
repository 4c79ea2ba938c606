"""The instruction-set matrix: the determinism and fingerprint tests under a second setting, and a
run moved between the two settings.

The second setting makes every library take another code path than the project's pins
(ga_nas/machine.py) give on this CPU, as another machine would: MKL's SSE2 branch
(``MKL_CBWR=COMPATIBLE``), torch's unvectorised kernels (``ATEN_CPU_CAPABILITY=default``),
OpenBLAS's SSE3 kernels (``OPENBLAS_CORETYPE=Prescott``) and numpy without the SIMD loops this CPU
has (``NPY_DISABLE_CPU_FEATURES``). A test that asserts equal bits which depend on the machine
fails here, on the developers' own machine, instead of first on a user's.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from run_helpers import SMALL_RUN
from testpaths import REPO_ROOT

from ga_nas.machine import CROSS_MACHINE_RTOL, PINS
from ga_nas.storage.journal import Journal
from ga_nas.storage.records import HOW_FIELDS
from ga_nas.testing.documents import differences

pytestmark = [
    pytest.mark.multiprocess,
    pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64"), reason="x86 code paths"),
]


def _numpy_simd_here() -> str:
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return " ".join(f for f in __cpu_dispatch__ if __cpu_features__.get(f))


def alternative_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in (*PINS, "GA_NAS_PINNED", "GA_NAS_REEXEC")}
    env.update(MKL_CBWR="COMPATIBLE", ATEN_CPU_CAPABILITY="default", OPENBLAS_CORETYPE="Prescott",
               NPY_DISABLE_CPU_FEATURES=_numpy_simd_here())
    return env


def default_env() -> dict[str, str]:
    return dict(os.environ)  # this process's: the project's pins


def _ga_nas(*args: str, env: dict[str, str], cwd: Path) -> subprocess.CompletedProcess:
    out = subprocess.run([sys.executable, "-m", "ga_nas", *args], env=env, cwd=cwd, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    return out


def test_the_second_setting_takes_other_code_paths(tmp_path):
    here = json.loads(_ga_nas("machine", "--json", env=default_env(), cwd=tmp_path).stdout)["kernels"]
    there = json.loads(_ga_nas("machine", "--json", env=alternative_env(), cwd=tmp_path).stdout)["kernels"]
    assert there["variables"]["MKL_CBWR"] == "COMPATIBLE" and there["set_by_ga_nas"] == []
    if "torch_cpu_capability" in here:
        assert there["torch_cpu_capability"] == "DEFAULT" != here["torch_cpu_capability"]
    if "mkl_cnr_branch" in here:
        assert there["mkl_cnr_branch"] == "COMPATIBLE" != here["mkl_cnr_branch"]


# slow: two CPU minutes, kept out of the ten-minute default suite; .ci/run runs the matrix as a step of its own
@pytest.mark.slow
def test_the_determinism_and_fingerprint_tests_pass_under_the_second_setting():
    out = subprocess.run(
        # (the tests of worker counts, marked multiprocess, are about processes, not code paths)
        [sys.executable, "-m", "pytest", "-m", "isa and not slow and not multiprocess", "-p", "no:cacheprovider", "tests"],
        env=alternative_env(), cwd=REPO_ROOT, capture_output=True, text=True, timeout=900,
    )
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
    assert " passed" in out.stdout and " failed" not in out.stdout


def _config(tmp_path: Path) -> Path:
    doc = json.loads(json.dumps(SMALL_RUN))
    doc["runner"] = {"backend": "loky", "workers": 1, "eval_timeout_s": 120, "retries": 0}
    doc["ga"]["generations"] = 3
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def _records(run_dir: Path) -> list[dict]:
    how = (*HOW_FIELDS, "sha256")
    what = [{k: v for k, v in r.items() if k not in how} for r in Journal(run_dir / "evaluations.jsonl").records()]
    return sorted(what, key=lambda r: (r["generation"], r["key"]))


@pytest.mark.slow  # with the test above, in .ci/run's matrix step
def test_a_run_started_under_one_setting_resumes_and_exports_under_the_other(tmp_path):
    config = _config(tmp_path)
    straight, moved = tmp_path / "straight", tmp_path / "moved"
    _ga_nas("run", str(config), "--run-dir", str(straight), env=default_env(), cwd=tmp_path)
    _ga_nas("run", str(config), "--run-dir", str(moved), "--set", "ga.generations=2", env=default_env(), cwd=tmp_path)
    resumed = _ga_nas("resume", str(moved), "--generations", "3", env=alternative_env(), cwd=tmp_path)
    assert "note: this run started on" in resumed.stderr + resumed.stdout
    a, b = _records(straight), _records(moved)
    assert [(r["generation"], r["key"], r["genome"]) for r in a] == [(r["generation"], r["key"], r["genome"]) for r in b]
    assert differences(a, b, rtol=CROSS_MACHINE_RTOL) == []
    info = json.loads((moved / "run.json").read_text())
    assert info["status"] == "finished" and len(info["resumed_on"]) == 1
    assert info["resumed_on"][0]["kernels"]["variables"]["MKL_CBWR"] == "COMPATIBLE"
    # its best member retrained under either setting: within the tolerance, and said so
    for env in (default_env(), alternative_env()):
        out = tmp_path / f"export-{len(os.listdir(tmp_path))}"
        shown = _ga_nas("export", str(moved), "--out", str(out), "--retrain", "--json", env=env, cwd=tmp_path)
        retrain = json.loads(shown.stdout)["retrain"]
        assert retrain["reproduced"] and retrain["tolerance"] == CROSS_MACHINE_RTOL
