"""The example specs in configs/datasets/ load, make what their comments promise, and are fast."""

from __future__ import annotations

import numpy as np
import pytest
from testpaths import REPO_ROOT

from ga_nas.datasets.make import load_dataset_spec, make_dataset

SPEC_DIR = REPO_ROOT / "configs" / "datasets"
EXAMPLES = sorted(SPEC_DIR.glob("*.yaml"))
# The full manoeuvre sets simulate minutes of driving (manoeuvres_thesis about 50 s, suspension_slaloms
# about 20 s here); manoeuvres_small, the small thesis run of tests/test_thesis_runs.py and the
# suspension tests of tests/vehicle stand in for them by default (python -m pytest -m slow).
SLOW_EXAMPLES = {"manoeuvres", "manoeuvres_thesis", "suspension_slaloms"}
EXAMPLE_PARAMS = [pytest.param(p, marks=pytest.mark.slow) if p.stem in SLOW_EXAMPLES else p for p in EXAMPLES]


def make(name: str):
    path = SPEC_DIR / f"{name}.yaml"
    return make_dataset(load_dataset_spec(path), spec_path=path)


def test_the_examples_are_there():
    assert {p.stem for p in EXAMPLES} >= {"thesis_inverse_mapping", "tvd3_sweeps", "brush_random", "quickstart"}


@pytest.mark.parametrize("path", EXAMPLE_PARAMS, ids=lambda p: p.stem)
def test_every_example_makes_a_dataset_with_all_three_splits(path):
    spec = load_dataset_spec(path)
    assert spec.output.resolved(spec.name)[0].startswith("datasets/")
    frame, meta = make_dataset(spec, spec_path=path)
    assert len(frame) == spec.n_rows == meta["rows"]
    # the inverse mapping of Sec. 4.3.3 has no validation set, as in the thesis
    labels = ("train", "test") if spec.name == "thesis_inverse_mapping" else ("train", "val", "test")
    assert all(meta["splits"][label] > 0 for label in labels)
    assert np.isfinite(frame.select_dtypes("number").to_numpy()).all()


def test_thesis_inverse_mapping_is_section_4_3_3():
    """4000 N, positive alpha, mu from 0 to 1.2, 100 random training points, a regular test grid."""
    frame, meta = make("thesis_inverse_mapping")
    assert meta["tyre"]["kind"] == "magic_formula" and meta["tyre"]["fittyp"] == 61
    assert meta["tyre"]["residuals"] == "thesis"
    assert (frame["Fz"] == 4000.0).all()
    assert meta["splits"] == {"train": 100, "val": 0, "test": 240}
    train = frame[frame["split"] == "train"]
    assert train["alpha"].between(0, 0.25, inclusive="right").all()
    assert train["mu"].between(0, 1.2 + 1e-6, inclusive="right").all()
    assert train["mu"].min() < 0.02 and train["mu"].max() > 1.15  # the steep rise near mu = 0 is in the data
    np.testing.assert_allclose(frame["mu"], 0.8785 * frame["friction"], rtol=1e-12)  # PDY1 at FNOMIN = 4000 N
    test = frame[frame["split"] == "test"]
    assert len(test) == len(set(zip(test["alpha"], test["friction"], strict=True))) == 20 * 12  # a regular grid
    assert np.allclose(np.unique(test["alpha"]), np.linspace(0.0125, 0.25, 20))
    assert np.allclose(np.unique(test["mu"]), np.linspace(0.1, 1.2, 12), atol=1e-7)


def test_tvd3_sweeps_is_section_5_3_1():
    frame, meta = make("tvd3_sweeps")
    spec = meta["spec"]["parts"][0]
    per_sweep = 2 * spec["n"] - 1
    design_Fz = np.tile(np.repeat([2000.0, 4000.0, 6000.0], per_sweep), 2)
    assert np.array_equal(frame["split"] == "test", design_Fz == 4000.0)
    assert set(design_Fz[frame["split"] != "test"]) == {2000.0, 6000.0}
    # the load varies about its set value during a sweep, as on a test trailer
    variation = spec["load_variation"]
    assert variation > 0
    assert np.all(np.abs(frame["Fz"] - design_Fz) <= variation * design_Fz + 200)  # + measurement noise
    assert 0.1 < meta["splits"]["val"] / (meta["splits"]["train"] + meta["splits"]["val"]) < 0.2
    assert sorted(set(frame["friction"])) == [0.35, 1.0]
    # a sweep goes from -max to +max and back
    first = frame["alpha"].to_numpy()[:per_sweep]
    assert first[0] == first[-1] == -0.25 and first[per_sweep // 2] == 0.25


def test_brush_random_uses_the_brush_model():
    frame, meta = make("brush_random")
    assert meta["tyre"]["kind"] == "brush" and np.array_equal(frame["mu"], frame["friction"])
    assert (frame["alpha"] < 0).any() and (frame["alpha"] > 0).any()


def test_quickstart_is_small():
    frame, _ = make("quickstart")
    assert 1000 <= len(frame) <= 5000
