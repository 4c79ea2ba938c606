"""A run that makes its split writes it (split.csv: every row of its data); one that takes the
data's split column writes none; a resume of a run without it writes it, the same."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from ga_nas.datasets.splits import RowSplit

CONFIG = {
    "name": "split", "seed": 5,
    "data": {"path": "d.csv", "inputs": ["x1", "x2"], "outputs": ["y"], "split": {"fractions": [0.5, 0.25, 0.25]},
             "every": 2},
    "encoding": {"select_inputs": True, "hidden1": {"max": 1}, "hidden2": {"max": 0},
                 "activations": {"hidden": ["tanh"], "output": ["linear"]}},
    "training": {"kind": "lm", "epochs": 5, "restarts": 1},
    "ga": {"population": 2, "generations": 1},
    "runner": {"backend": "inline", "workers": 1},
}


def _config(tmp_path, **data):
    from ga_nas.config import validate
    from ga_nas.config.run import RunConfig

    rng = np.random.default_rng(1)
    n = 40
    frame = pd.DataFrame({"x1": rng.uniform(-1, 1, n), "x2": rng.uniform(-1, 1, n), "y": rng.uniform(-1, 1, n),
                          "split": ["train", "val", "test", "train"] * (n // 4)})
    frame.to_csv(tmp_path / "d.csv", index=False)
    doc = json.loads(json.dumps(CONFIG))
    doc["data"].update(path=str(tmp_path / "d.csv"), **data)
    return validate(RunConfig, doc, "split-test")


def test_the_split_made_is_the_split_recorded(tmp_path):
    from ga_nas.runner.data import load_run_data

    config = _config(tmp_path)
    data = load_run_data(config.data, seed=config.seed)
    split = data.row_split
    assert split.n_rows == 40 and (split.labels[1::2] == "").all()  # data.every: 2 keeps the even rows
    assert split.counts() == data.n_rows == {"train": 10, "val": 5, "test": 5}
    # the same labels as the training data's splits, row by row
    x1 = pd.read_csv(tmp_path / "d.csv")["x1"].to_numpy()
    train = data.training.select_inputs(["x1"]).train.X[:, 0]
    np.testing.assert_array_equal(np.sort(train), np.sort(x1[split.labels == "train"]))
    # the data's own column: nothing to record
    assert load_run_data(_config(tmp_path, split={"column": "split"}, every=1).data, seed=5).row_split is None


def test_a_run_writes_it_and_a_resume_writes_it_back(tmp_path):
    from ga_nas.runner import resume_run, start_run

    config = _config(tmp_path)
    start_run(config, tmp_path / "run", handle_signals=False)
    table = (tmp_path / "run" / "split.csv").read_text()
    assert RowSplit.from_csv(table).counts() == {"train": 10, "val": 5, "test": 5}
    (tmp_path / "run" / "split.csv").unlink()  # as a run of an earlier version
    resume_run(tmp_path / "run", generations=2, handle_signals=False)
    assert (tmp_path / "run" / "split.csv").read_text() == table
    start_run(_config(tmp_path, split={"column": "split"}, every=1), tmp_path / "column", handle_signals=False)
    assert not (tmp_path / "column" / "split.csv").exists()
