"""The check of issue 21 on 100,000 samples of a manoeuvre data set: the double build equals
``stream()`` to 1e-12 with the same flags on every sample; and (slow) the thesis's test set in
fixed point: the test error of the filtered mu within 0.002 of the double build."""

from __future__ import annotations

import shutil

import numpy as np
import pandas as pd
import pytest
from c_helpers import manoeuvre_frame, model_folder, trained_network

from ga_nas.estimator import FilterSettings
from ga_nas.export.c import COptions, build_c, check_generated

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler (cc)")

N_SAMPLES = 100_000


def hundred_thousand_samples(frame: pd.DataFrame, seed: int = 0) -> pd.DataFrame:
    """Copies of the drive, each with its own sensor noise on Fy, Mz and Fz, as separate series,
    cut to :data:`N_SAMPLES` rows."""
    rng = np.random.default_rng(seed)
    copies = []
    for k in range(-(-N_SAMPLES // len(frame))):
        part = frame.copy()
        for column, std in (("Fy", 40.0), ("Mz", 2.0), ("Fz", 40.0)):
            part[column] = part[column] + std * rng.normal(size=len(part))
        part["manoeuvre"] = part["manoeuvre"].astype(str) + f" #{k}"
        copies.append(part)
    return pd.concat(copies, ignore_index=True).iloc[:N_SAMPLES]


def test_double_equals_the_stream_on_100000_manoeuvre_samples(tmp_path):
    drive = manoeuvre_frame()
    net = trained_network(drive, ("Fy_Fz", "Mz_Fz", "Fz"), ("alpha", "mu_u"), hidden=6, epochs=40)
    folder = model_folder(tmp_path / "model", net)
    data = tmp_path / "drive.parquet"
    hundred_thousand_samples(drive).to_parquet(data)
    export = build_c(folder, COptions(filter=FilterSettings(length=20, threshold=0.3)), check=data)
    report = export.check
    assert report.rows == N_SAMPLES and report.series > 4 * 3 * 20
    assert max(report.max_abs.values()) <= 1e-12, report.max_abs
    assert report.flag_mismatches == {"reliable": 0, "accepted": 0}
    estimates = export.estimator.predict(pd.read_parquet(data), filter=FilterSettings(length=20, threshold=0.3))
    assert 0.1 < estimates["reliable"].mean() < 1.0 and estimates["accepted"].any()  # every path was taken
    assert report.passed


@pytest.fixture(scope="module")
def thesis_model(tmp_path_factory):
    """The network of thesis run 2's shape (steer_wheel, wishbone, kingpin_Fy, link_force -> 8 tanh -> 3
    linear), trained on the 10 Hz training rows of configs/datasets/manoeuvres_thesis.yaml, and the data."""
    from testpaths import REPO_ROOT

    from ga_nas.datasets.make import load_dataset_spec, make_dataset
    from ga_nas.encoding import Architecture
    from ga_nas.training import TrainingData, make_trainer

    folder = tmp_path_factory.mktemp("thesis")
    spec_path = REPO_ROOT / "configs" / "datasets" / "manoeuvres_thesis.yaml"
    frame, _ = make_dataset(load_dataset_spec(spec_path), spec_path=spec_path)
    inputs = ("steer_wheel", "wishbone", "kingpin_Fy", "link_force")
    rows = frame[frame["wheel"] == "FR"].iloc[::10]
    data = TrainingData.from_frame(rows[rows["split"] == "train"], list(inputs), ["alpha", "mu_u", "mu"])
    arch = Architecture(inputs, ("alpha", "mu_u", "mu"), (8,), ("tanh",), "linear")
    net = make_trainer({"kind": "lm", "epochs": 200, "restarts": 1}).train(arch, data, seed=1).network
    path = folder / "thesis.parquet"
    frame.to_parquet(path)
    return model_folder(folder / "model", net), path, frame


@pytest.mark.slow
@pytest.mark.parametrize("precision", ["q15", "q31"])
def test_fixed_point_on_the_thesis_test_set_is_within_0_002_of_double(thesis_model, precision):
    """Filter N = 100, threshold 0.3 as docs/thesis_comparison.md; the 8,804 test samples at 100 Hz."""
    folder, path, frame = thesis_model
    settings = FilterSettings(length=100, threshold=0.3)
    export = build_c(folder, COptions(precision=precision, filter=settings), check=path)
    test = export.check.filtered_error["test"]
    assert test["rows"] == 8804
    assert abs(test["c"] - test["python"]) <= 0.002, test
    assert export.check.passed
    double = build_c(folder, COptions(filter=settings))
    report = check_generated(double.generated, double.plan, double.estimator, path, filter=settings, frame=frame)
    assert report.filtered_error["test"]["c"] == pytest.approx(test["python"], abs=1e-12)
