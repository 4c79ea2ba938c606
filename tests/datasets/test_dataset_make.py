"""make_dataset / write_dataset: reproducible data, clean labels, splits on the design values,
provenance in the sidecar, and nothing written when anything is wrong."""

from __future__ import annotations

import copy
import hashlib
import os
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml
from testpaths import TVD3_TIR

from ga_nas.columns import TYRE_COLUMNS
from ga_nas.config import validate
from ga_nas.config.dataset import DatasetSpec
from ga_nas.datasets.io import fingerprint, read_dataset, write_atomic
from ga_nas.datasets.make import make_dataset, make_dataset_file, write_dataset
from ga_nas.errors import ConfigError, DataError, OutputExistsError, TyreFileError
from ga_nas.tyres import BrushTyre, MagicFormula

SPEC = {
    "name": "small",
    "seed": 21,
    "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3"},
    "parts": [
        {
            "name": "train",
            "kind": "random",
            "n": 60,
            "alpha": {"uniform": [0.0, 0.25]},
            "Fz": {"uniform": [2000, 6000]},
            "friction": {"uniform": [0.2, 1.2]},
            "split": {"kind": "random", "fractions": [0.8, 0.2, 0.0]},
        },
        {
            "name": "test",
            "kind": "grid",
            "alpha": {"linspace": [0.02, 0.25, 6]},
            "Fz": [2000, 4000],
            "friction": [0.3, 1.0],
            "split": "test",
        },
    ],
    "noise": {"Fy": {"std": 20}, "Mz": {"std": 0.01, "relative": True}},
}

SWEEPS = {
    "name": "sweeps",
    "seed": 5,
    "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3"},
    "parts": [
        {"kind": "sweep", "alpha": [-0.2, 0.2], "n": 21, "Fz": [2000, 4000, 6000], "friction": [1.0, 0.35]}
    ],
    "split": {"kind": "by_value", "column": "Fz", "train": [2000, 6000], "test": [4000], "val_fraction": 0.15},
    "noise": {"Fy": {"std": 20}, "Fz": {"std": 20}},
}


def spec_of(data: dict, **changes) -> DatasetSpec:
    return validate(DatasetSpec, {**copy.deepcopy(data), **changes})


def test_same_seed_same_dataset_other_seed_other_dataset():
    a, meta_a = make_dataset(spec_of(SPEC))
    b, meta_b = make_dataset(spec_of(SPEC))
    c, meta_c = make_dataset(spec_of(SPEC, seed=22))
    pd.testing.assert_frame_equal(a, b)
    assert meta_a["fingerprint"] == meta_b["fingerprint"] == fingerprint(a)
    assert meta_c["fingerprint"] != meta_a["fingerprint"]
    assert not np.array_equal(a["alpha"], c["alpha"])
    # the grid is deterministic, its noise is not
    grid_a, grid_c = a.iloc[60:], c.iloc[60:]
    assert np.array_equal(grid_a["alpha"], grid_c["alpha"]) and not np.array_equal(grid_a["Fy"], grid_c["Fy"])


def test_columns_rows_and_clean_labels():
    frame, meta = make_dataset(spec_of(SPEC))
    assert list(frame.columns) == [*TYRE_COLUMNS, "split"]
    assert len(frame) == meta["rows"] == 60 + 24
    assert all(frame[c].dtype == np.float64 for c in TYRE_COLUMNS)
    # labels and inputs equal the tyre model at the design points; only Fy and Mz carry noise
    model = MagicFormula.from_tir("builtin:tvd3")
    truth = model.evaluate(frame["alpha"], frame["Fz"], gamma=frame["gamma"], kappa=frame["kappa"],
                           friction=frame["friction"])
    for name in ("mu", "mu_u", "trail", "Fx"):
        assert np.array_equal(frame[name], truth[name]), name
    d_fy = frame["Fy"] - truth["Fy"]
    assert 10 < d_fy.std() < 30 and np.all(d_fy != 0)
    span = truth["Mz"].max() - truth["Mz"].min()
    assert meta["measurement_errors"]["Mz"]["std"] == pytest.approx(0.01 * span)
    # the grid part holds exactly the requested points
    grid = frame.iloc[60:]
    assert set(zip(grid["alpha"], grid["Fz"], grid["friction"], strict=True)) == {
        (a, f, m) for m in (0.3, 1.0) for f in (2000.0, 4000.0) for a in np.linspace(0.02, 0.25, 6)
    }
    # random part within its ranges
    train = frame.iloc[:60]
    assert train["alpha"].between(0, 0.25, inclusive="right").all()
    assert train["Fz"].between(2000, 6000, inclusive="right").all()


def test_splits_per_part_and_in_the_sidecar():
    frame, meta = make_dataset(spec_of(SPEC))
    assert meta["splits"] == {"train": 48, "val": 12, "test": 24}
    assert meta["parts"] == [
        {"name": "train", "kind": "random", "first_row": 0, "rows": 60, "splits": {"train": 48, "val": 12, "test": 0}},
        {"name": "test", "kind": "grid", "first_row": 60, "rows": 24, "splits": {"train": 0, "val": 0, "test": 24}},
    ]
    assert (frame["split"].iloc[60:] == "test").all()


def test_by_value_split_sees_the_design_load_not_the_noisy_one():
    frame, meta = make_dataset(spec_of(SWEEPS))
    per_sweep = 2 * 21 - 1
    design_Fz = np.tile(np.repeat([2000.0, 4000.0, 6000.0], per_sweep), 2)
    assert not np.array_equal(frame["Fz"], design_Fz)  # Fz is measured with noise
    test = frame["split"].to_numpy() == "test"
    assert np.array_equal(test, design_Fz == 4000.0)
    assert meta["splits"] == {"train": 4 * per_sweep - 25, "val": 25, "test": 2 * per_sweep}
    assert set(design_Fz[frame["split"] == "val"]) == {2000.0, 6000.0}


def test_adding_a_part_leaves_the_other_parts_alone():
    one = spec_of(SPEC, noise={}, parts=[SPEC["parts"][0]])
    two = spec_of(SPEC, noise={}, parts=[{**SPEC["parts"][0], "n": 5, "name": "extra"}, SPEC["parts"][0]])
    a, _ = make_dataset(one)
    b, _ = make_dataset(two)
    pd.testing.assert_frame_equal(a, b.iloc[5:].reset_index(drop=True))


def test_brush_tyre_dataset():
    spec = spec_of(
        SPEC,
        tyre={"kind": "brush", "cornering_stiffness": 60000, "half_length": 0.07, "Fz_nominal": 4000},
        noise={},
    )
    frame, meta = make_dataset(spec)
    assert np.array_equal(frame["mu"], frame["friction"])
    model = BrushTyre.from_stiffness(cornering_stiffness=60000, half_length=0.07, Fz_nominal=4000)
    assert np.array_equal(frame["Fy"], model.evaluate(frame["alpha"], frame["Fz"], friction=frame["friction"])["Fy"])
    assert meta["tyre"]["kind"] == "brush" and meta["tyre"]["c_p"] == pytest.approx(60000 / (2 * 0.07**2))
    assert meta["tir_sha256"] is None


def test_sidecar_provenance(tmp_path):
    spec_path = tmp_path / "small.yaml"
    spec_path.write_text(yaml.safe_dump(SPEC))
    frame, meta = make_dataset(spec_of(SPEC), spec_path=spec_path)
    assert meta["schema"] == "ga-nas.dataset/1" and meta["seed"] == 21 and meta["spec_file"] == str(spec_path)
    assert meta["tir_sha256"] == hashlib.sha256(TVD3_TIR.read_bytes()).hexdigest()
    assert meta["tyre"]["fittyp"] == 61
    assert meta["columns"]["Mz"]["unit"] == "N m" and meta["columns"]["alpha"]["max"] == frame["alpha"].max()
    assert validate(DatasetSpec, meta["spec"]) == spec_of(SPEC)  # the resolved spec makes the same data
    _, sweeps_meta = make_dataset(spec_of(SWEEPS))
    assert sweeps_meta["spec"]["parts"][0]["name"] == "sweep"  # an unnamed part is called by its kind
    assert sweeps_meta["measurement_errors"]["Fz"] == {"std": 20.0, "bias": 0.0, "unit": "N"}


def test_relative_tir_path_resolves_against_the_spec_folder(tmp_path, monkeypatch):
    (tmp_path / "tyres").mkdir()
    (tmp_path / "specs").mkdir()
    shutil.copy(TVD3_TIR, tmp_path / "tyres" / "mine.tir")
    spec_path = tmp_path / "specs" / "s.yaml"
    spec_path.write_text(yaml.safe_dump({**SPEC, "tyre": {"kind": "magic_formula", "tir": "../tyres/mine.tir"}}))
    monkeypatch.chdir(tmp_path / "tyres")  # anywhere but the spec's folder
    made = make_dataset_file(spec_path, out=tmp_path / "out" / "d.parquet")
    assert made.sidecar["spec"]["tyre"]["tir"] == str((tmp_path / "tyres" / "mine.tir").resolve())
    assert made.sidecar["tir_sha256"] == hashlib.sha256(TVD3_TIR.read_bytes()).hexdigest()


def damaged_tir(tmp_path, old: str, new: str):
    text = TVD3_TIR.read_text()
    assert old in text
    path = tmp_path / "damaged.tir"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "text"),
    [
        ("PDY1    = 0.8785", "$ PDY1 removed", "PDY1 (section [LATERAL_COEFFICIENTS]) is missing"),
        ("PKY1    = -15.324", "PKY1    = -15.3x4", "PKY1 (section [LATERAL_COEFFICIENTS]) must be a number"),
    ],
)
def test_damaged_tir_file_is_named_and_nothing_is_written(tmp_path, old, new, text):
    tir = damaged_tir(tmp_path, old, new)
    spec_path = tmp_path / "s.yaml"
    spec_path.write_text(yaml.safe_dump({**SPEC, "tyre": {"kind": "magic_formula", "tir": tir.name}}))
    out = tmp_path / "out" / "d.parquet"
    with pytest.raises(TyreFileError) as info:
        make_dataset_file(spec_path, out=out)
    assert str(info.value).startswith(f"{spec_path}: tyre: ") and text in str(info.value) and "damaged.tir" in str(info.value)
    assert not (tmp_path / "out").exists()


def test_existing_output_is_refused_and_left_unchanged(tmp_path):
    frame, meta = make_dataset(spec_of(SPEC))
    path = tmp_path / "d.parquet"
    path.write_bytes(b"old data")
    with pytest.raises(OutputExistsError, match="d.parquet already exists; use 'force' to overwrite"):
        write_dataset(frame, meta, path)
    assert path.read_bytes() == b"old data" and not (tmp_path / "d.json").exists()
    # an existing sidecar alone is refused too
    path.unlink()
    (tmp_path / "d.json").write_text("{}")
    with pytest.raises(OutputExistsError, match="d.json already exists"):
        write_dataset(frame, meta, path)
    assert not path.exists() and (tmp_path / "d.json").read_text() == "{}"
    write_dataset(frame, meta, path, force=True)
    assert read_dataset(path).fingerprint == meta["fingerprint"]
    assert sorted(os.listdir(tmp_path)) == ["d.json", "d.parquet"]


def test_csv_output_reads_back_to_the_same_fingerprint(tmp_path):
    frame, meta = make_dataset(spec_of(SPEC))
    path, meta_path = write_dataset(frame, meta, tmp_path / "d.csv")
    ds = read_dataset(path)
    assert ds.fingerprint == meta["fingerprint"] == ds.meta["fingerprint"]
    assert ds.meta["format"] == "csv" and ds.meta["file"] == "d.csv" and meta_path == tmp_path / "d.json"
    with pytest.raises(ConfigError, match="suffix of csv, but the format is parquet"):
        write_dataset(frame, meta, tmp_path / "e.csv", format="parquet")


def test_a_failing_write_leaves_nothing_behind(tmp_path):
    def good(tmp):
        tmp.write_text("a")

    def bad(tmp):
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomic({tmp_path / "a.parquet": good, tmp_path / "a.json": bad})
    assert os.listdir(tmp_path) == []


def test_noise_on_a_column_the_data_lacks(tmp_path):
    spec_path = tmp_path / "s.yaml"
    spec_path.write_text(yaml.safe_dump({**SPEC, "noise": {"Fyy": {"std": 1}}}))
    with pytest.raises(ConfigError, match=r"s.yaml: noise.Fyy: the dataset has no column 'Fyy'"):
        make_dataset_file(spec_path, out=tmp_path / "d.parquet")
    assert sorted(os.listdir(tmp_path)) == ["s.yaml"]


def test_split_by_a_column_the_data_lacks():
    spec = spec_of(SWEEPS, split={"kind": "by_value", "column": "load", "test": [4000]})
    with pytest.raises(ConfigError, match="split.column: the data has no column 'load'"):
        make_dataset(spec)
    spec = spec_of(SWEEPS, split={"kind": "by_value", "column": "Fz", "train": [2000], "test": [4000]})
    with pytest.raises(DataError, match=r"in none of train, val, test \(6000\)"):
        make_dataset(spec)


def test_operating_points_outside_the_tir_ranges_are_refused():
    # TVD3: FZMAX = 10000 N, camber within +-0.105 rad; the model would clip silently
    spec = spec_of(SWEEPS, parts=[{**SWEEPS["parts"][0], "Fz": [4000, 12000]}])
    with pytest.raises(ConfigError, match=r"parts.sweep: Fz = 12000 \(82 points\) lies outside the range of builtin:tvd3, \[0, 10000\]"):
        make_dataset(spec)
    spec = spec_of(SWEEPS, parts=[{**SWEEPS["parts"][0], "gamma": 0.2}])
    with pytest.raises(ConfigError, match=r"gamma = 0.2 .* \[-0.105, 0.105\]"):
        make_dataset(spec)
    unchecked = spec_of(
        SWEEPS, tyre={**SWEEPS["tyre"], "limit_checks": False}, parts=[{**SWEEPS["parts"][0], "gamma": 0.2}]
    )
    frame, _ = make_dataset(unchecked)
    assert (frame["gamma"] == 0.2).all()
    with pytest.raises(ConfigError, match=r"tyre: pressure = 400000 .* \[186000, 255000\]"):
        make_dataset(spec_of(SWEEPS, tyre={**SWEEPS["tyre"], "pressure": 4e5}))


def test_pressure_changes_the_forces():
    a, meta = make_dataset(spec_of(SWEEPS, noise={}, tyre={**SWEEPS["tyre"], "pressure": 2.0e5}))
    b, _ = make_dataset(spec_of(SWEEPS, noise={}))
    assert meta["tyre"]["pressure"] == 2.0e5
    assert not np.allclose(a["Fy"], b["Fy"]) and np.array_equal(a["alpha"], b["alpha"])


def test_unwritable_output_is_a_clear_error(tmp_path):
    frame, meta = make_dataset(spec_of(SPEC))
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="cannot write the dataset there"):
        write_dataset(frame, meta, tmp_path / "file" / "d.parquet")
    assert sorted(os.listdir(tmp_path)) == ["file"]


def test_written_files_get_the_usual_permissions(tmp_path):
    frame, meta = make_dataset(spec_of(SPEC))
    old = os.umask(0o022)
    try:
        path, meta_path = write_dataset(frame, meta, tmp_path / "d.csv")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644 and meta_path.stat().st_mode & 0o777 == 0o644


def test_scale_lmux_lets_friction_lower_the_longitudinal_peak_too():
    parts = [{"kind": "grid", "alpha": 0.05, "kappa": [0.1, 0.2], "Fz": 4000, "friction": 0.3}]
    plain, _ = make_dataset(spec_of(SWEEPS, noise={}, split="train", parts=parts))
    scaled, meta = make_dataset(
        spec_of(SWEEPS, noise={}, split="train", parts=parts, tyre={**SWEEPS["tyre"], "scale_lmux": True})
    )
    assert meta["tyre"]["scale_lmux"] is True
    assert np.all(np.abs(scaled["Fx"]) < np.abs(plain["Fx"]))


def test_thesis_residuals_from_the_spec_reach_the_data_and_the_sidecar():
    """``tyre.residuals: thesis``: at zero slip Fy, Mz equal for every friction level; recorded."""
    spec = {
        "name": "residuals",
        "seed": 3,
        "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3", "residuals": "thesis"},
        "parts": [{"kind": "grid", "alpha": [0.0], "Fz": [4000], "friction": [0.3, 0.6, 1.0, 1.2], "split": "test"}],
    }
    frame, meta = make_dataset(spec_of(spec))
    assert meta["tyre"]["residuals"] == "thesis" and meta["spec"]["tyre"]["residuals"] == "thesis"
    assert np.ptp(frame["Fy"]) < 1e-9 and np.ptp(frame["Mz"]) < 1e-9
    frame, meta = make_dataset(spec_of(spec, tyre={"kind": "magic_formula", "tir": "builtin:tvd3"}))
    assert meta["tyre"]["residuals"] == "mfeval" and np.ptp(frame["Fy"]) > 10.0
    with pytest.raises(ConfigError, match="residuals"):
        spec_of(spec, tyre={"kind": "magic_formula", "residuals": "dtm97"})


@pytest.mark.parametrize("utilisation", ["lateral", "resultant"])
def test_utilisation_from_the_spec_defines_the_labels_and_is_recorded(utilisation):
    spec = {
        "name": "combined",
        "seed": 3,
        "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3", "scale_lmux": True, "utilisation": utilisation},
        "parts": [{"kind": "grid", "alpha": [0.02, 0.1], "kappa": [-0.05, 0.05], "Fz": [4000],
                   "friction": [0.5, 1.0], "split": "test"}],
    }
    frame, meta = make_dataset(spec_of(spec))
    assert meta["tyre"]["utilisation"] == utilisation
    force = frame["Fy"].abs() if utilisation == "lateral" else np.hypot(frame["Fx"], frame["Fy"])
    np.testing.assert_allclose(frame["mu_u"].abs(), force / (frame["mu"] * frame["Fz"]), rtol=1e-14)
