"""The reader for users' data: what it refuses and how it says so; the fingerprint."""

from __future__ import annotations

import hashlib
import json
import struct

import numpy as np
import pandas as pd
import pytest

from ga_nas.datasets.io import SIDECAR_SCHEMA, column_summary, describe_dataset, fingerprint, read_dataset
from ga_nas.errors import DataError


def frame(n: int = 6) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "alpha": np.linspace(0.01, 0.2, n),
            "Fz": np.full(n, 4000.0),
            "Fy": np.linspace(-100.0, -4000.0, n) / 3,
            "Mz": np.linspace(5.0, 40.0, n) / 7,
            "mu": np.full(n, 0.9),
            "split": ["train", "train", "val", "test", "train", "test"][:n],
        }
    )


# --------------------------------------------------------------------------- fingerprint


def test_fingerprint_is_the_documented_canonical_form():
    # built by hand from the docstring: a change of the form must be deliberate
    small = pd.DataFrame({"a": [1.0, -0.0, np.nan], "n": [3, 4, 5], "s": ["x", "y", "x"]})

    def text(t: str) -> bytes:
        return struct.pack("<Q", len(t.encode())) + t.encode()

    expected = hashlib.sha256(b"ga-nas fingerprint v1\n")
    expected.update(struct.pack("<QQ", 3, 3))
    expected.update(text("a") + text("number") + np.array([1.0, 0.0, np.nan], "<f8").tobytes())
    expected.update(text("n") + text("number") + np.array([3.0, 4.0, 5.0], "<f8").tobytes())
    expected.update(text("s") + text("text") + struct.pack("<Q", 2) + text("x") + text("y"))
    expected.update(np.array([0, 1, 0], "<i8").tobytes())
    assert fingerprint(small) == expected.hexdigest()
    assert fingerprint(small.copy()) == expected.hexdigest()


def test_fingerprint_changes_with_the_data_and_not_otherwise():
    f = frame()
    base = fingerprint(f)
    assert fingerprint(f.set_axis(range(10, 16))) == base  # the index is not data
    assert fingerprint(f.assign(Fz=f["Fz"].astype("int64"))) == base  # same numbers, other dtype
    assert fingerprint(f.assign(split=f["split"].astype("category"))) == base
    assert fingerprint(f.assign(mu=np.where(f["mu"] == 0.9, 0.9, 0.9) * 1.0)) == base
    assert fingerprint(f.assign(Fz=np.where(True, -0.0, 0.0) + f["Fz"])) == base

    changed = f.copy()
    changed.loc[3, "Fy"] = np.nextafter(changed.loc[3, "Fy"], 0)  # one ulp
    assert fingerprint(changed) != base
    assert fingerprint(f.rename(columns={"Fy": "fy"})) != base
    assert fingerprint(f[list(reversed(f.columns))]) != base
    assert fingerprint(f.iloc[::-1]) != base
    assert fingerprint(f.iloc[:-1]) != base
    assert fingerprint(f.assign(split=["train"] * 6)) != base
    assert fingerprint(f.assign(extra=0.0)) != base


def test_fingerprint_survives_csv_and_parquet_round_trips(tmp_path):
    f = frame()
    f["Fy"] = f["Fy"] + np.random.default_rng(0).normal(0, 1, len(f)) * 1e-7  # full-precision floats
    f.to_csv(tmp_path / "d.csv", index=False)
    f.to_parquet(tmp_path / "d.parquet", index=False)
    from_csv = read_dataset(tmp_path / "d.csv")
    from_parquet = read_dataset(tmp_path / "d.parquet")
    assert from_csv.fingerprint == from_parquet.fingerprint == fingerprint(f)
    assert np.array_equal(from_csv.frame["Fy"], f["Fy"])


# --------------------------------------------------------------------------- reading


def test_read_csv_and_metadata(tmp_path):
    path = tmp_path / "mine.csv"
    frame().to_csv(path, index=False)
    ds = read_dataset(path, columns=["Fy", "Mz", "Fz", "alpha", "mu"])
    assert ds.path == path and ds.meta == {} and ds.format == "csv"
    assert ds.split_sizes == {"train": 3, "val": 1, "test": 2}
    assert len(ds.rows("test")) == 2
    (tmp_path / "mine.json").write_text(json.dumps({"schema": SIDECAR_SCHEMA, "name": "mine", "fingerprint": ds.fingerprint}))
    assert read_dataset(path).meta["name"] == "mine"
    (tmp_path / "mine.json").write_text(json.dumps({"something": "else"}))
    assert read_dataset(path).meta == {}  # someone else's JSON file
    (tmp_path / "mine.json").write_text("{not json")
    with pytest.raises(DataError, match="mine.json: the sidecar of mine.csv is not valid JSON"):
        read_dataset(path)


def test_missing_column_names_file_column_and_what_there_is(tmp_path):
    path = tmp_path / "mine.csv"
    frame().drop(columns=["Mz"]).to_csv(path, index=False)
    with pytest.raises(DataError) as info:
        read_dataset(path, columns=["Fy", "Mz", "Fz"])
    assert str(info.value) == f"{path}: missing column 'Mz'; the file has alpha, Fz, Fy, mu, split"
    with pytest.raises(DataError, match="missing columns 'Mz', 'kappa'"):
        read_dataset(path, columns=["Mz", "kappa"])


# a CSV cell is named as the file writes it (pandas writes NaN as an empty cell), a Parquet value as the number
@pytest.mark.parametrize(("bad", "shown", "written"), [(np.nan, "nan", "''"), (np.inf, "inf", "'inf'"),
                                                       (-np.inf, "-inf", "'-inf'")])
def test_non_finite_values_are_named_with_count_and_first_row(tmp_path, bad, shown, written):
    f = frame()
    f.loc[[2, 4], "Fy"] = bad
    for suffix in (".csv", ".parquet"):
        path = tmp_path / f"mine{suffix}"
        f.to_csv(path, index=False) if suffix == ".csv" else f.to_parquet(path, index=False)
        with pytest.raises(DataError) as info:
            read_dataset(path, columns=["Fy", "Mz"])
        message = str(info.value)
        assert message.startswith(f"{path}: column 'Fy' must hold finite numbers; 2 values are NaN, inf or empty")
        where = "first at row 2 (line 4 of the file)" if suffix == ".csv" else "first at row 2"
        assert message.endswith(f"{where}: {written if suffix == '.csv' else shown}")


@pytest.mark.parametrize("text", ["n/a", "NA", "null", "NaN", "#N/A"])
def test_a_text_read_as_missing_is_named_as_the_file_writes_it(tmp_path, cli, text):
    """pandas reads n/a, NA, null ... as a missing number: the message quotes the text, not nan."""
    path = tmp_path / "mine.csv"
    lines = frame().to_csv(index=False).splitlines()
    header = lines[0].split(",")
    cells = lines[3].split(",")
    cells[header.index("Mz")] = text
    lines[3] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError) as info:
        read_dataset(path, columns=["Fy", "Mz"])
    assert str(info.value) == (f"{path}: column 'Mz' must hold finite numbers; 1 values are NaN, inf or empty, "
                               f"first at row 2 (line 4 of the file): {text!r}")
    code, out, err = cli("train", "--data", path, "--inputs", "Fy", "--outputs", "Mz", "--hidden", "2",
                         "--save", tmp_path / "net")
    assert code == 2 and out == ""
    assert err == f"ga-nas: error: {info.value}\n"
    assert not (tmp_path / "net").exists()


def test_unused_columns_may_hold_anything(tmp_path):
    f = frame().assign(note=["a", "b", None, "d", "e", "f"], Fx=np.nan)
    path = tmp_path / "mine.csv"
    f.to_csv(path, index=False)
    ds = read_dataset(path, columns=["Fy", "Mz"])
    assert list(ds.frame.columns) == list(f.columns)
    with pytest.raises(DataError, match="column 'Fx' must hold finite numbers"):
        read_dataset(path)  # without a column list every numeric column counts


def test_text_in_a_numeric_column(tmp_path):
    path = tmp_path / "mine.csv"
    path.write_text("alpha,Fy\n0.1,-100\n0.2,oops\n0.3,-300\n")
    with pytest.raises(DataError) as info:
        read_dataset(path, columns=["Fy"])
    assert str(info.value) == (
        f"{path}: column 'Fy' must be numeric; 1 values are not numbers, first at row 1 (line 3 of the file): 'oops'"
    )


def test_split_labels_are_checked(tmp_path):
    path = tmp_path / "mine.csv"
    frame().assign(split=["train", "training", "val", "test", "", "test"]).to_csv(path, index=False)
    with pytest.raises(DataError, match=r"column 'split' may hold only train, val, test; 2 rows hold something else"):
        read_dataset(path)


@pytest.mark.parametrize(
    ("name", "content", "text"),
    [
        ("empty.csv", "", "the file is empty"),
        ("header.csv", "alpha,Fy\n", "holds no rows"),
        ("blank.csv", "\n\n", "holds no data"),
        ("data.txt", "alpha\n1\n", "unsupported file type '.txt'"),
        ("broken.parquet", "not parquet at all", "not a readable Parquet file"),
        ("ragged.csv", 'a,b\n1,2\n3,4,5,6\n"x', "not a readable CSV file"),
    ],
)
def test_unreadable_files(tmp_path, name, content, text):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(DataError) as info:
        read_dataset(path)
    assert str(info.value).startswith(str(path)) and text in str(info.value)


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(DataError, match="no such dataset file"):
        read_dataset(tmp_path / "nope.csv")
    (tmp_path / "dir.csv").mkdir()
    with pytest.raises(DataError, match="is not a file"):
        read_dataset(tmp_path / "dir.csv")


def test_summary(tmp_path):
    path = tmp_path / "mine.parquet"
    frame().to_parquet(path, index=False)
    summary = describe_dataset(read_dataset(path))
    assert summary["rows"] == 6 and summary["format"] == "parquet" and summary["sidecar"] is None
    assert summary["columns"]["Fy"]["unit"] == "N" and summary["columns"]["Mz"]["unit"] == "N m"
    assert summary["columns"]["alpha"]["min"] == 0.01 and summary["columns"]["alpha"]["max"] == 0.2
    assert summary["columns"]["split"]["min"] is None
    assert summary["splits"] == {"train": 3, "val": 1, "test": 2}
    assert column_summary(pd.DataFrame({"x": [1, 2]}))["x"]["unit"] == ""


def test_spreadsheet_exports(tmp_path):
    path = tmp_path / "excel.csv"
    path.write_bytes(b"\xef\xbb\xbfalpha,Fy\r\n0.1,-100\r\n0.2,-200\r\n")
    ds = read_dataset(path, columns=["alpha", "Fy"])
    assert list(ds.frame.columns) == ["alpha", "Fy"]
    path.write_text("alpha;Fy\n0,1;-100\n")
    with pytest.raises(DataError, match="separate its columns by ';'"):
        read_dataset(path, columns=["alpha", "Fy"])
