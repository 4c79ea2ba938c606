"""A bench script whose peers are not installed says how to install them, without a traceback."""

from __future__ import annotations

import os
import subprocess
import sys

from testpaths import REPO_ROOT

BLOCK = '''
import sys
class _Block:
    @staticmethod
    def find_spec(name, path=None, target=None):
        if name.split(".")[0] == "torch_levenberg_marquardt":
            raise ModuleNotFoundError(f"No module named {name!r}")
        return None
sys.meta_path.insert(0, _Block)
'''


def _without_the_peer(tmp_path, script):
    """Run ``bench/<script>`` with torch_levenberg_marquardt made unimportable."""
    (tmp_path / "sitecustomize.py").write_text(BLOCK)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(REPO_ROOT)])}
    return subprocess.run([sys.executable, str(REPO_ROOT / "bench" / script)], capture_output=True,
                          text=True, env=env, timeout=120)


def test_lm_peers_without_the_bench_extra_fails_cleanly(tmp_path):
    proc = _without_the_peer(tmp_path, "lm_peers.py")
    assert proc.returncode == 2, proc.stderr
    assert "pip install -e '.[bench]'" in proc.stderr and "torch_levenberg_marquardt" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_lm_cli_without_the_bench_extra_fails_cleanly(tmp_path):
    proc = _without_the_peer(tmp_path, "lm_cli.py")
    assert proc.returncode == 2, proc.stderr
    assert "pip install -e '.[bench]'" in proc.stderr and "Traceback" not in proc.stderr


def test_lm_cli_runs_both_contenders_for_the_same_epochs_on_the_same_rows():
    import json

    import pytest

    pytest.importorskip("torch_levenberg_marquardt", reason="the bench extra (pip install -e '.[bench]')")
    proc = subprocess.run([sys.executable, str(REPO_ROOT / "bench" / "lm_cli.py"), "--rounds", "1"],
                          capture_output=True, text=True, timeout=300, cwd=REPO_ROOT)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout.strip().splitlines()[-1])
    (round_,) = doc["rounds"]
    ours, peer = round_["ga_nas"], round_["torch_lm"]
    assert ours["epochs"] == peer["epochs"] > 0 and peer["rows"] == 2400 and peer["torch_threads"] == 1
    assert doc["torch_lm_over_ga_nas"] == doc["best_torch_lm_per_epoch_s"] / doc["best_ga_nas_per_epoch_s"]
    assert 0 < peer["train_mse"] < 0.1 and 0 < ours["train_mse"] < 0.1  # both trained the network


def test_lm_peers_stages_times_the_steps_of_the_epochs_it_ran_and_the_fixed_kernels():
    import json

    import pytest

    pytest.importorskip("torch_levenberg_marquardt", reason="the bench extra (pip install -e '.[bench]')")
    proc = subprocess.run([sys.executable, str(REPO_ROOT / "bench" / "lm_peers.py"), "--stages", "--epochs", "3"],
                          capture_output=True, text=True, timeout=300, cwd=REPO_ROOT)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout.strip().splitlines()[-1])["stages"]
    assert doc["epochs"] == 3 and doc["trial_steps_per_epoch"] >= 1
    steps = doc["steps_s"]
    assert 0 < steps["of which the syrk"] < steps["the system and the checks (LMBatch.checks)"] < doc["per_epoch_s"]
    assert 0 < steps["of which the trial forward passes"] < steps["the damped steps (LMBatch.epoch)"]
    assert len(doc["kernels_s"]) == 6 and all(t > 0 for t in doc["kernels_s"].values())
    assert 0 < doc["fixed_kernels_s"] and 0 < doc["floor_s"]


def test_lm_peers_turns_only_names_the_package_it_measured_and_its_ratio():
    import json

    import pytest

    pytest.importorskip("torch_levenberg_marquardt", reason="the bench extra (pip install -e '.[bench]')")
    proc = subprocess.run([sys.executable, str(REPO_ROOT / "bench" / "lm_peers.py"), "--turns-only", "--epochs", "3",
                           "--floor-rounds", "2"], capture_output=True, text=True, timeout=300, cwd=REPO_ROOT)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout.strip().splitlines()[-1])
    assert doc["rounds"] == 2 and len(doc["ours"]) == len(doc["gemm"]) == len(doc["syrk"]) == 2
    assert doc["ours_s"] == min(doc["ours"]) > 0
    faster = min(doc["torch_gemm_s"], doc["numpy_syrk_s"])
    assert doc["ours_over_faster_floor"] == doc["ours_s"] / faster
    assert doc["ga_nas"].endswith("ga_nas")


def test_lm_bits_compares_fingerprints_and_fails_on_a_difference(tmp_path):
    import json

    import pytest

    pytest.importorskip("torch_levenberg_marquardt", reason="the bench extra (pip install -e '.[bench]')")
    script = str(REPO_ROOT / "bench" / "lm_bits.py")
    first = tmp_path / "a.json"
    proc = subprocess.run([sys.executable, script, str(first)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(first.read_text())
    assert len(doc) == 23 and all(len(v) == 16 for v in doc.values())
    again = subprocess.run([sys.executable, script, str(tmp_path / "b.json"), "--against", str(first)],
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and "23 of 23 cases equal" in again.stdout  # training is deterministic
    doc["adam"] = "0" * 16
    first.write_text(json.dumps(doc))
    changed = subprocess.run([sys.executable, script, str(tmp_path / "c.json"), "--against", str(first)],
                             capture_output=True, text=True, timeout=300)
    assert changed.returncode == 1 and "differ: adam" in changed.stdout
