"""The kernel pins and the machine record (ga_nas/machine.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from ga_nas import machine
from ga_nas.machine import PINS, describe, machine_differences, machine_record, unpinned_warnings, wanted_pins

AVX2 = {"sse4_2", "avx", "avx2", "fma"}


def test_pins_for_an_avx2_cpu_an_older_one_and_another_architecture(monkeypatch):
    monkeypatch.setattr(machine.platform, "machine", lambda: "x86_64")
    assert wanted_pins(AVX2) == PINS
    assert wanted_pins({"sse4_2", "avx"}) == {"MKL_CBWR": "AVX2"}  # no AVX2: torch and OpenBLAS choose
    monkeypatch.setattr(machine.platform, "machine", lambda: "aarch64")
    assert wanted_pins(AVX2) == {}


def test_apply_keeps_the_users_values_and_lists_its_own(monkeypatch):
    monkeypatch.setattr(machine, "wanted_pins", lambda flags=None: dict(PINS))
    for var in (*PINS, machine.SET_BY_GA_NAS):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setenv("MKL_CBWR", "COMPATIBLE")
    machine.apply_to_environ()
    assert os.environ["MKL_CBWR"] == "COMPATIBLE"
    assert os.environ["ATEN_CPU_CAPABILITY"] == "avx2" and os.environ["OPENBLAS_CORETYPE"] == "Haswell"
    assert os.environ[machine.SET_BY_GA_NAS].split(",") == ["ATEN_CPU_CAPABILITY", "OPENBLAS_CORETYPE"]


@pytest.mark.skipif(machine.start_environment() is None, reason="no /proc/self/environ on this system")
def test_this_test_process_started_with_the_pins():
    # the pytest plugin ga_nas.testing.pinned_kernels started pytest again with them
    assert machine.missing_at_start() == []
    record = machine.kernel_record()
    assert record["pinned"] and record["missing"] == []


def _bare_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in (*PINS, machine.SET_BY_GA_NAS, "GA_NAS_REEXEC")}
    env["PYTHONPATH"] = os.pathsep.join(sys.path)
    return env


@pytest.mark.skipif(machine.start_environment() is None, reason="no /proc/self/environ on this system")
def test_the_command_starts_itself_again_with_the_pins():
    code = "import sys; from ga_nas.cli import main; sys.argv = ['ga-nas', 'machine', '--json']; main()"
    out = subprocess.run([sys.executable, "-c", code], env=_bare_env(), capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    kernels = json.loads(out.stdout)["kernels"]
    assert kernels["pinned"] and kernels["missing"] == []
    assert {k: kernels["variables"][k] for k in wanted_pins()} == wanted_pins()
    assert kernels["set_by_ga_nas"] == sorted(wanted_pins())
    if "mkl_cnr_branch" in kernels:
        assert kernels["mkl_cnr_branch"] != "OFF"


@pytest.mark.skipif(machine.start_environment() is None, reason="no /proc/self/environ on this system")
def test_python_without_the_pins_says_it_is_not_pinned_and_a_run_inline_warns():
    code = ("import json, ga_nas; from ga_nas.machine import kernel_record; "
            "import torch; print(json.dumps(kernel_record()))")
    out = subprocess.run([sys.executable, "-c", code], env=_bare_env(), capture_output=True, text=True, timeout=120)
    kernels = json.loads(out.stdout)
    assert not kernels["pinned"] and "MKL_CBWR" in kernels["missing"]
    assert os.environ.get("MKL_CBWR") is not None  # (this process is pinned)
    (warning,) = unpinned_warnings("inline", kernels)
    assert "MKL_CBWR=AVX2" in warning and "inline" in warning
    assert unpinned_warnings("loky", kernels) == []  # loky's workers start with the pins


def test_the_record_names_cpu_isa_blas_and_kernels():
    record = machine_record()
    assert set(record) >= {"cpu", "vendor", "isa", "cores", "libc", "python", "blas", "kernels"}
    assert "torch" in record["blas"] and "numpy" in record["blas"]
    assert json.loads(json.dumps(record)) == record  # JSON as it is
    assert machine_differences(record, machine_record()) == []
    assert record["cpu"] in describe(record)


def test_differences_name_what_changed():
    here = machine_record()
    other = {**here, "vendor": "GenuineIntel", "isa": [*here["isa"], "avx512f"],
             "kernels": {**here["kernels"], "variables": {"MKL_CBWR": "COMPATIBLE"}}}
    found = machine_differences(here, other)
    assert any(d.startswith("vendor ") for d in found) and any(d.startswith("isa ") for d in found)
    assert any(d.startswith("kernels.variables") for d in found)
    assert machine_differences(None, here) == ["the run does not record its machine (written before ga-nas recorded it)"]
    assert "avx512f" in describe(other)


def test_a_run_goes_on_with_the_gram_kernel_it_started_with(monkeypatch):
    """A resume and a retraining compute with the Gauss-Newton kernel the run recorded (a run
    recorded before the kernel was chosen: torch's); a GA_NAS_GRAM_KERNEL the user set wins."""
    from ga_nas.machine import gram_kernel, gram_kernel_of, recorded_gram_kernel

    monkeypatch.delenv("GA_NAS_GRAM_KERNEL", raising=False)
    assert recorded_gram_kernel(None) == "torch" and recorded_gram_kernel({"kernels": {}}) == "torch"
    assert recorded_gram_kernel({"kernels": {"gram_kernel": "syrk"}}) == "syrk"
    default = gram_kernel()
    with gram_kernel_of(None) as kernel:
        assert kernel == "torch" == gram_kernel() and os.environ["GA_NAS_GRAM_KERNEL"] == "torch"
        with gram_kernel_of({"kernels": {"gram_kernel": "syrk"}}):
            assert gram_kernel() == "syrk"
        assert gram_kernel() == "torch"
    assert "GA_NAS_GRAM_KERNEL" not in os.environ and gram_kernel() == default
    monkeypatch.setenv("GA_NAS_GRAM_KERNEL", "syrk")
    with gram_kernel_of(None) as kernel:
        assert kernel == "syrk" == gram_kernel()
    assert os.environ["GA_NAS_GRAM_KERNEL"] == "syrk"
