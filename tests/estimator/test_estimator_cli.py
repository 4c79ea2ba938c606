"""``ga-nas estimate``, ``ga-nas evaluate`` and ``ga-nas lookup build`` end to end."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml
from estimator_helpers import edit_model_json, sweeps, train_network

from ga_nas.estimator import FilterSettings, FrictionEstimator


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A trained model folder and a data file (Sec. 5.3.1 sweeps, small)."""
    from ga_nas.models import save_network

    folder = tmp_path_factory.mktemp("cli")
    data = sweeps(n=61, load_variation=0.25, noise=(50.0, 1.5, 20.0), seed=4)
    net = train_network(data, ("alpha", "mu_u"), hidden=6, epochs=80, seed=2)
    model = save_network(net, folder / "model")
    path = folder / "sweeps.parquet"
    data.to_parquet(path, index=False)
    return model, path, data


def listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_estimate_writes_the_data_and_the_estimates(cli, files, tmp_path):
    model, data_path, data = files
    out = tmp_path / "est.csv"
    code, stdout, err = cli("estimate", model, data_path, "--out", out)
    assert code == 0, err
    assert f"wrote {out}" in stdout and "reliable" in stdout
    written = pd.read_csv(out)
    assert list(written.columns) == [*data.columns, "alpha_hat", "mu_u_hat", "mu_hat", "reliable", "mu_filtered", "accepted"]
    want = FrictionEstimator.load(model).predict(data, filter=FilterSettings())
    np.testing.assert_allclose(written["mu_filtered"], want["mu_filtered"], rtol=1e-15)
    np.testing.assert_array_equal(written["reliable"], want["reliable"])
    # refuses to overwrite, leaves the file alone
    before = out.read_bytes()
    code, _, err = cli("estimate", model, data_path, "--out", out)
    assert code == 2 and "use --force" in err
    assert out.read_bytes() == before
    code, _, err = cli("estimate", model, data_path, "--out", out, "--force", "--no-filter")
    assert code == 0, err
    assert "mu_filtered" not in pd.read_csv(out).columns


def test_estimate_filter_options_and_parquet(cli, files, tmp_path):
    model, data_path, data = files
    out = tmp_path / "est.parquet"
    code, _, err = cli("estimate", model, data_path, "--out", out, "--filter", "5,0.5", "--series", "none")
    assert code == 0, err
    written = pd.read_parquet(out)
    want = FrictionEstimator.load(model).predict(data, filter=FilterSettings(length=5, threshold=0.5), series=None)
    np.testing.assert_array_equal(written["mu_filtered"], want["mu_filtered"])
    for args, message in (
        (["--filter", "five"], "--filter 'five'"),
        (["--filter", "5,0.3", "--no-filter"], "exclude each other"),
        (["--series", "driver"], "series column 'driver' not in the data"),
    ):
        code, _, err = cli("estimate", model, data_path, "--out", tmp_path / "bad.csv", *args)
        assert code == 2 and message in err, err
    assert listing(tmp_path) == ["est.parquet"]


def test_bad_models_and_data_are_refused_and_nothing_is_written(cli, files, tmp_path):
    import shutil

    model, data_path, data = files
    broken = tmp_path / "broken"
    shutil.copytree(model, broken)
    edit_model_json(broken, lambda d: d["inputs"][1].update(unit="kN m"))
    out = tmp_path / "out.csv"
    code, _, err = cli("estimate", broken, data_path, "--out", out)
    assert code == 2
    assert "model.json" in err and "'Mz' has unit 'kN m'" in err
    code, _, err = cli("evaluate", broken, data_path)
    assert code == 2 and "'Mz' has unit 'kN m'" in err
    edit_model_json(broken, lambda d: (d["inputs"][1].update(unit="N m"), d["outputs"][0].update(name="speed", unit="m/s"),
                                       d.pop("architecture")))
    code, _, err = cli("estimate", broken, data_path, "--out", out)
    assert code == 2 and "'speed' is not a quantity" in err
    # evaluate takes any outputs: here the data lacks the true speed
    code, _, err = cli("evaluate", broken, data_path)
    assert code == 2 and "missing column 'speed'" in err
    # data without an input the network reads
    lacking = tmp_path / "lacking.csv"
    data.drop(columns="Mz").to_csv(lacking, index=False)
    code, _, err = cli("estimate", model, lacking, "--out", out)
    assert code == 2 and "missing column 'Mz'" in err and str(lacking) in err
    code, _, err = cli("estimate", tmp_path / "nothing", data_path, "--out", out)
    assert code == 2 and "no such model folder" in err
    assert listing(tmp_path) == ["broken", "lacking.csv"]


def test_evaluate_json(cli, files):
    model, data_path, data = files
    code, stdout, err = cli("evaluate", model, data_path, "--json")
    assert code == 0, err
    report = json.loads(stdout)
    assert report["split"] == "test" and report["rows"] == int((data["split"] == "test").sum())
    bins = report["bins"]
    assert [b["lo"] for b in bins] == pytest.approx([k / 10 for k in range(10)])
    assert sum(b["count"] for b in bins) == report["rows"]
    first = next(b for b in bins if b["count"])
    assert set(first) >= {"lo", "hi", "count", "alpha", "mu_u", "mu", "filtered"}
    assert set(first["alpha"]) == {"mean", "std"} and set(first["filtered"]) == {"mu"}
    assert bins[-1]["includes_above"] is True
    assert report["estimator"]["architecture"] == "3-6(tanh)-2(linear)"
    assert report["filter"] == {"length": 20, "threshold": 0.3, "initial": 1.0}
    assert "baseline" not in report
    code, stdout, _ = cli("evaluate", model, data_path, "--json", "--no-filter", "--split", "all", "--bins", "5")
    report = json.loads(stdout)
    assert report["rows"] == len(data) and len(report["bins"]) == 5 and "filtered" not in report["bins"][0]


def test_evaluate_with_the_lookup_baseline_and_files(cli, files, tmp_path):
    model, data_path, _ = files
    out = tmp_path / "acc"
    code, stdout, err = cli("evaluate", model, data_path, "--baseline", "lookup", "--tyre", "builtin:tvd3",
                            "--json", "--out", out)
    assert code == 0, err
    report = json.loads(stdout)
    base = report["baseline"]
    assert base["kind"] == "lookup" and len(base["bins"]) == 10
    assert base["estimator"]["kind"] == "LookupTableEstimator"
    assert listing(out) == ["accuracy.csv", "accuracy.png", "metrics.csv"]
    csv = pd.read_csv(out / "accuracy.csv")
    assert len(csv) == 20 and csv["estimator"].str.startswith("baseline").sum() == 10
    code, _, err = cli("evaluate", model, data_path, "--out", out)
    assert code == 2 and "already exist" in err
    code, stdout, err = cli("evaluate", model, data_path, "--out", out, "--force")
    assert code == 0 and "wrote" in stdout and "|mu_u|" in stdout
    # the look-up baseline needs to know the tyre
    code, _, err = cli("evaluate", model, data_path, "--baseline", "lookup")
    assert code == 2 and "--tyre" in err
    code, _, err = cli("evaluate", model, data_path, "--split", "bogus")
    assert code == 2 and "--split 'bogus'" in err


def test_lookup_table_file_as_the_model(cli, files, tmp_path):
    _, data_path, data = files
    table = tmp_path / "tvd3.npz"
    code, stdout, err = cli("lookup", "build", "builtin:tvd3", "--out", table)
    assert code == 0, err
    assert "Fz0 = 4000 N" in stdout
    code, _, err = cli("lookup", "build", "builtin:tvd3", "--out", table)
    assert code == 2 and "--force" in err
    code, stdout, err = cli("evaluate", table, data_path, "--json", "--baseline", str(table))
    assert code == 0, err
    report = json.loads(stdout)
    assert report["baseline"]["kind"] == "file"
    assert report["bins"] == report["baseline"]["bins"]  # the same table twice
    out = tmp_path / "est.csv"
    code, _, err = cli("estimate", table, data_path, "--out", out)
    assert code == 0, err
    assert len(pd.read_csv(out)) == len(data)


def test_evaluate_builds_the_baseline_from_the_datasets_sidecar(cli, files, tmp_path):
    model, _, _ = files
    spec = {
        "name": "tiny", "seed": 3,
        "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3"},
        "parts": [{"kind": "sweep", "alpha": [-0.2, 0.2], "n": 21, "Fz": [2000, 4000, 6000], "friction": [1.0, 0.4]}],
        "split": {"kind": "by_value", "column": "Fz", "test": [4000], "val_fraction": 0.2},
    }
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump(spec))
    made = tmp_path / "tiny.parquet"
    code, _, err = cli("dataset", "make", tmp_path / "spec.yaml", "--out", made)
    assert code == 0, err
    code, stdout, err = cli("evaluate", model, made, "--baseline", "lookup", "--json")
    assert code == 0, err
    report = json.loads(stdout)
    assert "builtin:tvd3" in report["baseline"]["estimator"]["source"]


def test_the_baseline_tyre_of_a_manoeuvre_datasets_sidecar():
    # manoeuvre datasets record the vehicle's tyre as a description rather than a tyre spec
    from types import SimpleNamespace

    from ga_nas.errors import ConfigError
    from ga_nas.estimator.evaluation import sidecar_tyre
    from ga_nas.tyres import MagicFormula

    meta = {"spec": {"kind": "manoeuvres"}, "tyre": {"kind": "magic_formula", "tir": "builtin:tvd3", "scale_lmux": True}}
    tyre = sidecar_tyre(SimpleNamespace(meta=meta, path="man.parquet"))
    assert isinstance(tyre, MagicFormula) and tyre.scale_lmux and tyre.limit_checks
    with pytest.raises(ConfigError, match="man.parquet has no sidecar naming its tyre"):
        sidecar_tyre(SimpleNamespace(meta={}, path="man.parquet"))
