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


def test_lm_peers_without_the_bench_extra_fails_cleanly(tmp_path):
    (tmp_path / "sitecustomize.py").write_text(BLOCK)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(REPO_ROOT)])}
    proc = subprocess.run([sys.executable, str(REPO_ROOT / "bench" / "lm_peers.py")], capture_output=True,
                          text=True, env=env, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "pip install -e '.[bench]'" in proc.stderr and "torch_levenberg_marquardt" in proc.stderr
    assert "Traceback" not in proc.stderr
