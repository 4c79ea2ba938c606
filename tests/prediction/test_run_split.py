"""The split a run makes is recorded and followed: the run folder's split.csv, the export's copy,
predict's and evaluate's split of the same data (found by its fingerprint); a split the data
lacks is refused naming the splits it has, and nothing is written."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from ga_nas.datasets.splits import RowSplit

TINY = {
    "name": "own", "seed": 3,
    "data": {"path": "own.csv", "inputs": ["x1", "x2"], "outputs": ["y"],
             "split": {"fractions": [0.6, 0.2, 0.2]}, "where": {"keep": [1]}},
    "encoding": {"select_inputs": True, "hidden1": {"max": 1}, "hidden2": {"max": 0},
                 "activations": {"hidden": ["tanh"], "output": ["linear"]}},
    "training": {"kind": "lm", "epochs": 20, "restarts": 1},
    "ga": {"population": 4, "generations": 1},
    "runner": {"backend": "inline", "workers": 1},
}


def _one_error_line(code, err):
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert code == 2 and "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("ga-nas: error: "), err
    return lines[0]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A finished run on a CSV without a split column (a random split; every 10th row left out
    by data.where), and its export."""
    from ga_nas.config import validate
    from ga_nas.config.run import RunConfig
    from ga_nas.export import export_member
    from ga_nas.runner import start_run

    root = tmp_path_factory.mktemp("own-split")
    rng = np.random.default_rng(0)
    n = 120
    x1, x2 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    frame = pd.DataFrame({"x1": x1, "x2": x2, "keep": (np.arange(n) % 10 != 0).astype(int),
                          "y": x1 - 0.5 * x2 + rng.normal(0, 0.05, n)})
    frame.to_csv(root / "own.csv", index=False)
    doc = json.loads(json.dumps(TINY))
    doc["data"]["path"] = str(root / "own.csv")
    start_run(validate(RunConfig, doc, "tiny"), root / "run", handle_signals=False)
    export_member(root / "run", root / "model")
    return root, frame


def test_the_run_records_the_split_of_every_row(exported):
    from ga_nas.report import read_run

    root, frame = exported
    split = RowSplit.from_csv((root / "run" / "split.csv").read_text())
    assert split.n_rows == len(frame)
    left_out = frame["keep"].to_numpy() == 0
    assert (split.labels[left_out] == "").all() and (split.labels[~left_out] != "").all()
    info = read_run(root / "run").info
    assert split.counts() == dict(info.data_rows)
    # the export carries it, covered by model.json's digests
    model = json.loads((root / "model" / "model.json").read_text())
    assert (root / "model" / "split.csv").read_text() == split.to_csv()
    assert "split.csv" in model["files"]
    assert model["data_split"]["data_fingerprint"] == info.data_fingerprint
    assert model["data_split"]["counts"] == split.counts() and model["data_split"]["rows"] == len(frame)


def test_evaluate_and_predict_on_the_runs_data_use_the_runs_split(exported, cli, tmp_path):
    root, frame = exported
    model = json.loads((root / "model" / "model.json").read_text())
    split = RowSplit.from_csv((root / "run" / "split.csv").read_text())
    code, out, err = cli("evaluate", root / "model", root / "own.csv", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["splits"] == {"source": "run", "rows": split.counts()}
    metrics = report["outputs"]["metrics"]
    for name in ("train", "val", "test"):
        assert metrics[name]["y"]["n"] == split.counts()[name]
        # the run's own figures: the test rows are the run's test rows
        np.testing.assert_allclose(metrics[name]["y"]["rmse"], model["errors"][name]["y"], rtol=1e-9)
    code, out, err = cli("evaluate", root / "model", root / "own.csv")
    assert code == 0 and "the model's run split this data" in out, err

    code, out, err = cli("predict", root / "model", root / "own.csv", "--out", tmp_path / "p.csv")
    assert code == 0 and "split (the model's run split of this data)" in out, err
    written = pd.read_csv(tmp_path / "p.csv", keep_default_na=False)
    assert list(written.columns) == [*frame.columns, "split", "y_hat"]
    assert list(written["split"]) == list(split.labels)


def test_other_data_without_a_split_column_is_refused_naming_why(exported, cli, tmp_path):
    root, frame = exported
    other = tmp_path / "other.csv"
    frame.iloc[:50].to_csv(other, index=False)
    out = tmp_path / "out"
    line = _one_error_line(*cli("evaluate", root / "model", other, "--out", out)[::2])
    assert line.startswith(f"ga-nas: error: {other}: has no rows of split 'test' to evaluate (it has no 'split' "
                           "column, and it is not the data the model's run split (fingerprint ")
    assert line.endswith("); to evaluate every row, choose 'all' for --split")
    assert not out.exists()
    code, text, err = cli("evaluate", root / "model", other, "--split", "all", "--json")
    assert code == 0, err
    assert json.loads(text)["splits"] == {"source": None, "rows": None}
    # predict takes any data: no split column is added to data that is not the run's
    assert cli("predict", root / "model", other, "--out", tmp_path / "p.csv")[0] == 0
    assert "split" not in pd.read_csv(tmp_path / "p.csv").columns


def test_a_split_column_without_the_asked_split_names_those_it_has(exported, cli, tmp_path):
    root, frame = exported
    labelled = tmp_path / "labelled.csv"
    frame.assign(split=["train"] * 100 + ["val"] * 20).to_csv(labelled, index=False)
    line = _one_error_line(*cli("evaluate", root / "model", labelled, "--out", tmp_path / "out")[::2])
    assert "no rows labelled 'test' in its 'split' column (rows per split: train 100, val 20)" in line
    assert line.endswith("choose 'train', 'val' or 'all' for --split")
    assert not (tmp_path / "out").exists()
    code, out, err = cli("evaluate", root / "model", labelled, "--split", "val", "--json")
    assert code == 0 and json.loads(out)["splits"]["source"] == "data", err


def test_the_data_with_its_own_split_column_uses_its_own(exported, cli, tmp_path):
    from ga_nas.models.data_split import SplitMismatchWarning, with_run_split

    root, frame = exported
    # the same rows with a split column: another fingerprint, so not the run's data, and no warning
    frame.assign(split="test").to_csv(tmp_path / "mine.csv", index=False)
    code, out, err = cli("evaluate", root / "model", tmp_path / "mine.csv", "--json")
    assert code == 0 and err == "" and json.loads(out)["splits"]["source"] == "data", err
    # the run's data with a split column of its own that the run did not follow: said, and the column wins
    doc = json.loads((root / "model" / "model.json").read_text())
    with pytest.warns(SplitMismatchWarning, match=r"mine: its split column differs from the split the model's run "
                                                  r"made of this data in \d+ of 108 rows; the data's own column is used"):
        got = with_run_split(frame.assign(split="test"), doc["data_split"]["data_fingerprint"], root / "model", doc,
                             "mine")
    assert got.source == "data" and (got.frame["split"] == "test").all()


def test_a_changed_split_table_in_the_model_is_refused(exported, cli, tmp_path):
    import shutil

    root, _ = exported
    model = tmp_path / "model"
    shutil.copytree(root / "model", model)
    split = RowSplit.from_csv((model / "split.csv").read_text())
    labels = split.labels.copy()
    labels[1] = "test" if labels[1] != "test" else "train"
    (model / "split.csv").write_text(RowSplit(labels).to_csv())
    line = _one_error_line(*cli("evaluate", model, root / "own.csv")[::2])
    assert f"{model / 'split.csv'}: its SHA-256 is" in line
