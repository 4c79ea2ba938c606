"""A small, fast GA run on generated brush-model data, shared by the runner, export and
report tests: ``from run_helpers import small_config`` or the ``make_config`` fixture."""

from __future__ import annotations

import copy
from typing import Any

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


def history_rows_without_timing(text: str) -> list[dict[str, str]]:
    """The rows of a history.csv's text without the columns that measure the machine
    (``storage.history.TIMING_COLUMNS``: wall and CPU seconds), which two equal runs do not share."""
    import csv
    import io

    from ga_nas.storage.history import TIMING_COLUMNS

    return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(io.StringIO(text))]
