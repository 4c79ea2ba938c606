"""``ga-nas dataset make`` and ``ga-nas dataset info`` end to end, through the CLI."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from testpaths import REPO_ROOT, TVD3_TIR

SPEC = {
    "name": "cli",
    "seed": 4,
    "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3"},
    "parts": [
        {"kind": "sweep", "alpha": [-0.2, 0.2], "n": 11, "Fz": [2000, 4000, 6000], "friction": [1.0, 0.3]},
    ],
    "split": {"kind": "by_value", "column": "Fz", "test": [4000], "val_fraction": 0.2},
    "noise": {"Fy": {"std": 20}, "Mz": {"std": 0.5}},
}


def write_spec(folder: Path, data: dict | str, name: str = "spec.yaml") -> Path:
    path = folder / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def files_in(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_make_then_info_json_round_trip(cli, tmp_path):
    spec = write_spec(tmp_path, SPEC)
    code, out, err = cli("dataset", "make", spec, "--out", tmp_path / "data" / "cli.parquet")
    assert code == 0, err
    assert "wrote" in out and "train" in out and "cli.json (sidecar)" in out
    sidecar = json.loads((tmp_path / "data" / "cli.json").read_text())

    code, out, err = cli("dataset", "info", tmp_path / "data" / "cli.parquet", "--json")
    assert code == 0, err
    info = json.loads(out)
    assert info["fingerprint"] == sidecar["fingerprint"]
    assert info["sidecar"]["fingerprint_matches"] is True
    assert info["splits"] == sidecar["splits"] == {"train": 67, "val": 17, "test": 42}
    assert info["rows"] == sidecar["rows"] == 2 * 3 * 21
    for name, column in sidecar["columns"].items():
        assert info["columns"][name]["unit"] == column["unit"]
        assert info["columns"][name]["min"] == column["min"] and info["columns"][name]["max"] == column["max"]
    assert info["columns"]["Fy"]["unit"] == "N" and info["columns"]["alpha"]["unit"] == "rad"
    assert info["columns"]["alpha"]["min"] == -0.2 and info["columns"]["alpha"]["max"] == 0.2


def test_info_text(cli, tmp_path):
    spec = write_spec(tmp_path, SPEC)
    assert cli("dataset", "make", spec, "--out", tmp_path / "d.csv")[0] == 0
    code, out, err = cli("dataset", "info", tmp_path / "d.csv")
    assert code == 0, err
    assert "(csv, 126 rows, 12 columns)" in out and "(matches the sidecar)" in out
    assert "splits       train 67, val 17, test 42" in out
    assert any(line.split()[:2] == ["Mz", "N"] for line in out.splitlines())


def test_info_reports_a_file_changed_after_it_was_made(cli, tmp_path):
    spec = write_spec(tmp_path, SPEC)
    assert cli("dataset", "make", spec, "--out", tmp_path / "d.csv")[0] == 0
    frame = pd.read_csv(tmp_path / "d.csv")
    frame.loc[0, "Fy"] += 1.0
    frame.to_csv(tmp_path / "d.csv", index=False)
    code, out, _ = cli("dataset", "info", tmp_path / "d.csv")
    assert code == 0 and "DIFFERS from the sidecar's" in out


def test_default_output_path_is_relative_to_the_current_folder(cli, tmp_path, monkeypatch):
    spec = write_spec(tmp_path, SPEC)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert cli("dataset", "make", spec)[0] == 0
    assert files_in(work) == ["datasets", "datasets/cli.json", "datasets/cli.parquet"]


def test_existing_output_needs_force_and_stays_unchanged(cli, tmp_path):
    spec = write_spec(tmp_path, SPEC)
    out_path = tmp_path / "d.parquet"
    assert cli("dataset", "make", spec, "--out", out_path)[0] == 0
    before = out_path.read_bytes(), (tmp_path / "d.json").read_bytes()
    code, out, err = cli("dataset", "make", spec, "--out", out_path, "--set", "seed=5")
    assert code != 0 and "already exist" in err and "--force" in err
    assert (out_path.read_bytes(), (tmp_path / "d.json").read_bytes()) == before
    code, _, err = cli("dataset", "make", spec, "--out", out_path, "--set", "seed=5", "--force")
    assert code == 0, err
    assert out_path.read_bytes() != before[0]
    assert json.loads((tmp_path / "d.json").read_text())["seed"] == 5


@pytest.mark.parametrize(
    ("change", "text"),
    [
        (lambda d: d.update(nosie={}), "nosie: unknown key"),
        (lambda d: d["parts"][0].update(alpha=[0.2, -0.2]), "parts.0.alpha: Value error, min 0.2 > max -0.2"),
        (lambda d: d["parts"][0].update(Fz={"linspace": [6000, 2000, 3]}), "parts.0.Fz.linspace: Value error, min 6000"),
        (lambda d: d.update(noise={"Fyy": {"std": 1}}), "noise.Fyy: the dataset has no column 'Fyy'"),
        (lambda d: d.update(tyre={"kind": "magic_formula", "tir": "missing.tir"}), "missing.tir does not exist"),
        (lambda d: d.update(tyre={"kind": "magic_formula", "tir": "builtin:nope"}), "unknown built-in tyre file"),
    ],
)
def test_bad_specs_fail_clearly_and_write_nothing(cli, tmp_path, change, text):
    data = json.loads(json.dumps(SPEC))
    change(data)
    spec = write_spec(tmp_path, data)
    code, out, err = cli("dataset", "make", spec, "--out", tmp_path / "out" / "d.parquet")
    assert code == 2
    assert err.startswith("ga-nas: error: ") and str(spec) in err and text in err
    assert "Traceback" not in err
    assert files_in(tmp_path) == ["spec.yaml"]


def test_damaged_tir_through_the_cli(cli, tmp_path):
    text = TVD3_TIR.read_text().replace("PDY1    = 0.8785", "PDY1    = oops", 1)
    (tmp_path / "bad.tir").write_text(text)
    spec = write_spec(tmp_path, {**SPEC, "tyre": {"kind": "magic_formula", "tir": "bad.tir"}})
    code, _, err = cli("dataset", "make", spec, "--out", tmp_path / "d.parquet")
    assert code == 2 and "PDY1" in err and "must be a number" in err and "bad.tir" in err
    assert files_in(tmp_path) == ["bad.tir", "spec.yaml"]


def test_bad_out_suffix(cli, tmp_path):
    spec = write_spec(tmp_path, SPEC)
    code, _, err = cli("dataset", "make", spec, "--out", tmp_path / "d.xlsx")
    assert code == 2 and "--out" in err and ".parquet, .pq or .csv" in err
    assert files_in(tmp_path) == ["spec.yaml"]


def user_csv(tmp_path: Path, **changes) -> Path:
    frame = pd.DataFrame({"Fy": [-100.0, -2000.0, -3000.0], "Mz": [2.0, 30.0, 10.0], "Fz": [4000.0] * 3})
    for name, value in changes.items():
        if value is None:
            frame = frame.drop(columns=[name])
        else:
            frame[name] = value
    path = tmp_path / "mine.csv"
    frame.to_csv(path, index=False)
    return path


def test_info_on_a_users_file_without_sidecar(cli, tmp_path):
    code, out, err = cli("dataset", "info", user_csv(tmp_path), "--json")
    assert code == 0, err
    info = json.loads(out)
    assert info["sidecar"] is None and info["splits"] is None and info["rows"] == 3
    assert info["columns"]["Fy"] == {"unit": "N", "kind": "number", "dtype": "float64", "min": -3000.0, "max": -100.0}


def test_info_refuses_a_users_csv_with_a_missing_column(cli, tmp_path):
    path = user_csv(tmp_path, Mz=None)
    code, out, err = cli("dataset", "info", path, "--columns", "Fy,Mz,Fz")
    assert code == 2 and out == ""
    assert f"{path}: missing column 'Mz'; the file has Fy, Fz" in err


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_info_refuses_non_finite_values(cli, tmp_path, bad):
    path = user_csv(tmp_path, Mz=[2.0, bad, 10.0])
    code, out, err = cli("dataset", "info", path)
    assert code == 2 and out == ""
    assert f"{path}: column 'Mz' must hold finite numbers; 1 values are NaN, inf or empty, first at row 1" in err


def test_quickstart_main_job(cli, tmp_path, monkeypatch):
    """The README's main job, from a fresh folder, twice (the second run overwrites)."""
    monkeypatch.chdir(tmp_path)
    spec = REPO_ROOT / "configs" / "datasets" / "quickstart.yaml"
    for _ in range(2):
        code, out, err = cli("dataset", "make", spec, "--force")
        assert code == 0, err
    assert files_in(tmp_path) == ["datasets", "datasets/quickstart.json", "datasets/quickstart.parquet"]
    info = json.loads(cli("dataset", "info", "datasets/quickstart.parquet", "--json")[1])
    assert 2000 <= info["rows"] <= 5000 and all(info["splits"][k] > 0 for k in ("train", "val", "test"))
    assert not any(name.startswith(".") for name in os.listdir(tmp_path / "datasets"))
    shutil.rmtree(tmp_path / "datasets")
