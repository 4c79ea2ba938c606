"""Repeated column names are refused with the names, in every reader (CSV and Parquet) and so in
every command that reads data; pandas' silent ``Fy`` -> ``Fy.1`` renaming never reaches a network."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml

from ga_nas.datasets.io import read_dataset
from ga_nas.errors import DataError

COLUMNS = ["Fy", "Mz", "Fz", "alpha", "mu", "Fy"]


def _values(n=40):
    rng = np.random.default_rng(0)
    fz = rng.uniform(2000, 6000, n)
    alpha = rng.uniform(-0.1, 0.1, n)
    return [-fz * np.tanh(10 * alpha), 1e-2 * fz * alpha, fz, alpha, np.full(n, 0.9), rng.uniform(-1, 1, n)]


def _csv(path):
    values = _values()
    lines = [",".join(COLUMNS)] + [",".join(repr(float(v[i])) for v in values) for i in range(len(values[0]))]
    path.write_text("\n".join(lines) + "\n")
    return path


def _parquet(path):
    pq.write_table(pa.table([pa.array(v) for v in _values()], names=COLUMNS), path)
    return path


def _one_error_line(code, err):
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert code == 2 and "Traceback" not in err, err
    assert len(lines) == 1 and lines[0].startswith("ga-nas: error: "), err
    return lines[0]


@pytest.mark.parametrize("write", [_csv, _parquet], ids=["csv", "parquet"])
def test_the_reader_names_the_repeated_column_and_where(tmp_path, write):
    path = write(tmp_path / ("d.csv" if write is _csv else "d.parquet"))
    with pytest.raises(DataError) as info:
        read_dataset(path, columns=["Fy", "Mz", "Fz"])
    assert str(info.value) == (f"{path}: column names must be unique; repeated: 'Fy' (columns 1, 6); "
                               "rename or remove the copies")


def test_a_name_that_only_looks_like_pandas_renaming_is_a_name_of_its_own(tmp_path):
    path = tmp_path / "d.csv"
    pd.DataFrame({"Fy": [1.0, 2.0], "Fy.1": [3.0, 4.0]}).to_csv(path, index=False)
    assert list(read_dataset(path).frame.columns) == ["Fy", "Fy.1"]


def test_every_command_that_reads_data_refuses_it_and_writes_nothing(tmp_path, cli):
    from ga_nas.models import save_network

    data = _csv(tmp_path / "dup.csv")
    out = tmp_path / "out"
    out.mkdir()
    model = tmp_path / "model"
    from ga_nas.encoding import Architecture
    from ga_nas.models import Network
    from ga_nas.models.scaling import Scaler

    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu"), (), (), "linear")
    x = np.array([[-4000.0, -40.0, 2000.0], [4000.0, 40.0, 6000.0]])
    y = np.array([[-0.1, 0.2], [0.1, 1.2]])
    save_network(Network.from_parameters(arch, Scaler.fit("minmax", x), Scaler.fit("minmax", y),
                                         np.zeros(arch.n_params)), model)
    config = tmp_path / "run.yaml"
    config.write_text(yaml.safe_dump({
        "name": "dup", "seed": 1,
        "data": {"path": str(data), "inputs": ["Fy", "Mz", "Fz"], "outputs": ["alpha"],
                 "split": {"fractions": [0.6, 0.2, 0.2]}},
        "encoding": {"hidden1": {"max": 1}, "hidden2": {"max": 0}},
        "ga": {"population": 2, "generations": 1}, "runner": {"backend": "inline", "workers": 1},
    }))
    commands = {
        "run": ("run", config, "--run-dir", out / "run"),
        "train": ("train", "--data", data, "--inputs", "Fy,Mz,Fz", "--outputs", "alpha", "--hidden", "2",
                  "--epochs", "2", "--save", out / "net"),
        "predict": ("predict", model, data, "--out", out / "p.csv"),
        "evaluate": ("evaluate", model, data, "--split", "all", "--out", out / "ev"),
        "estimate": ("estimate", model, data, "--out", out / "e.csv"),
        "config init": ("config", "init", "--data", data, "--inputs", "Fy,Mz,Fz", "--outputs", "alpha",
                        "--out", out / "c.yaml"),
        "dataset info": ("dataset", "info", data),
    }
    for name, args in commands.items():
        line = _one_error_line(*cli(*args)[::2])
        assert f"{data}: column names must be unique; repeated: 'Fy' (columns 1, 6)" in line, (name, line)
    assert list(out.iterdir()) == []
