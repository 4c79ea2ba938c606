"""The search benchmark runs end to end on a tiny problem (its contenders drive the real trainer)."""

from __future__ import annotations

import copy
import importlib.util
import sys

import pytest
import yaml
from run_helpers import SMALL_RUN
from testpaths import REPO_ROOT

pytest.importorskip("scipy")
_spec = importlib.util.spec_from_file_location("search_peers", REPO_ROOT / "bench" / "search_peers.py")
search_peers = sys.modules.get("search_peers") or importlib.util.module_from_spec(_spec)
if "search_peers" not in sys.modules:
    sys.modules["search_peers"] = search_peers
    _spec.loader.exec_module(search_peers)


@pytest.mark.parametrize("method", ["ga", "random"])
def test_a_contender_spends_its_budget_and_reports_its_best(tmp_path, method):
    doc = copy.deepcopy(SMALL_RUN)
    doc["training"] = {"kind": "lm", "epochs": 4, "restarts": 1}
    doc["runner"] = {"backend": "inline", "workers": 1}
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(doc))
    problem = search_peers.load_problem(path)
    result = search_peers.run_one(problem, method, seed=1, budget_n=4)
    assert result["trainings"] == 4 and result["asked"] >= 4
    assert 0 < result["best_fitness"] == max(result["best_curve"])
    assert all(isinstance(v, float) for v in result["hv_curve"])
    # a second contender on the same seed reuses the trained networks (deterministic per seed and key)
    trained = dict(problem.trained)
    again = search_peers.run_one(problem, method, seed=1, budget_n=4)
    assert again["best_fitness"] == result["best_fitness"] and problem.trained.keys() == trained.keys()
