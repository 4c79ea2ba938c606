"""Shared fixtures."""

from __future__ import annotations

import copy
import os
from pathlib import Path
from typing import Any

import pytest

# Tests must not depend on how many threads the machine offers.
os.environ.setdefault("OMP_NUM_THREADS", "1")

REPO_ROOT = Path(__file__).resolve().parents[1]
# Copies of ../shared/reference kept in the repository, so a clean clone tests on its own.
TYRE_DIR = REPO_ROOT / "ga_nas" / "data" / "tyres"
ORACLE_DIR = REPO_ROOT / "tests" / "data" / "oracles"
TVD3_TIR = TYRE_DIR / "pacejka2012_tvd3_reference_205_60R15_MF61.tir"
PAC2002_TIR = TYRE_DIR / "chrono_mf_185_80R14_PAC2002.tir"


@pytest.fixture
def cli(capsys):
    """Run the ``ga-nas`` CLI in-process: ``code, out, err = cli("dataset", "info", path)``."""
    from ga_nas.cli import main

    def _run(*args: str) -> tuple[int, str, str]:
        try:
            main([str(a) for a in args])
            code = 0
        except SystemExit as exc:  # typer/click and our error handler exit this way
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        captured = capsys.readouterr()
        return code, captured.out, captured.err

    return _run


# ---------------------------------------------------------------------------------------------
# a small, fast GA run on generated brush-model data (runner, export and report tests)

SMALL_RUN: dict[str, Any] = {
    "name": "small",
    "seed": 11,
    "data": {
        "generate": {
            "name": "small",
            "seed": 5,
            "tyre": {"kind": "brush", "cornering_stiffness": 60000, "half_length": 0.07, "Fz_nominal": 4000},
            "parts": [{"name": "random", "kind": "random", "n": 240, "alpha": {"uniform": [-0.15, 0.15]},
                       "Fz": {"uniform": [2000, 6000]}, "friction": {"uniform": [0.3, 1.1]}}],
            "split": {"kind": "random", "fractions": [0.6, 0.2, 0.2]},
        },
        "inputs": ["Fy", "Mz", "Fz"],
        "outputs": ["alpha", "mu_u"],
    },
    "encoding": {"select_inputs": True, "hidden1": {"max": 3}, "hidden2": {"max": 1},
                 "activations": {"hidden": ["logistic", "tanh"], "output": ["linear", "tanh"]}},
    "training": {"kind": "lm", "epochs": 8, "restarts": 2},
    "fitness": {"accuracy": "inverse_nrmse", "INI": 0.05, "HNI1": 0.05, "HNI2": 0.1},
    "ga": {"population": 6, "generations": 4, "selection": {"kind": "tournament", "size": 2}, "elitism": 1,
           "crossover": {"kind": "one_point", "prob": 0.8}, "mutation": {"bit_prob": 0.1}, "immigrants": 0.2},
    "runner": {"backend": "loky", "workers": 2, "eval_timeout_s": 60, "retries": 1},
    "storage": {"keep_best": 3},
}


def small_config(**changes: Any):
    """The small run, with dotted-key changes: ``small_config(**{"runner.workers": 1})``."""
    from ga_nas.config import validate
    from ga_nas.config.run import RunConfig

    doc = copy.deepcopy(SMALL_RUN)
    for dotted, value in changes.items():
        node = doc
        *parents, last = dotted.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[last] = value
    return validate(RunConfig, doc, "small-run")


@pytest.fixture
def make_config():
    """``make_config(**{"runner.workers": 1})``: the small run config with dotted-key changes."""
    return small_config
