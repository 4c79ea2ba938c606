"""The straight study every study test compares with: three seeds of the small config and a
3-node baseline, run once per test session in this process."""

from __future__ import annotations

import pytest
from run_helpers import small_config

INLINE = {"runner.backend": "inline", "runner.workers": 1}


@pytest.fixture(scope="session")
def straight(tmp_path_factory):
    from ga_nas.study import Baseline, run_study

    out = tmp_path_factory.mktemp("straight") / "study"
    result = run_study(small_config(**INLINE), 3, out=out, workers=1, baselines=[Baseline((3,))])
    return out, result
