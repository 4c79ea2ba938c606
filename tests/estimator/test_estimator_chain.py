"""Two networks in series (issue 19, point 2; Fig. 5.17): the suspension network's estimated
forces stand in for measured ones in the tyre network's inputs, derived inputs and reliability."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from estimator_helpers import write_model_dir
from test_estimator_car_signals import IN_MAX, IN_MIN, SUSPENSION, car_frame

from ga_nas.errors import ConfigError
from ga_nas.estimator import FilterSettings, FrictionEstimator, load_estimator
from ga_nas.estimator.chain import ChainedEstimator

FORCES = (("Fx", "N"), ("Fy", "N"), ("Fz", "N"), ("Mz", "N m"))
FILTER = FilterSettings(length=9, threshold=0.2)
SIX = [n for n, _ in SUSPENSION]


def suspension_net(folder, outputs=FORCES, seed=11):
    """Six suspension signals -> 6 tanh -> forces (linear); Fz in about 1-7 kN."""
    rng = np.random.default_rng(seed)
    lo = {"Fx": -800.0, "Fy": -5000.0, "Fz": 1000.0, "Mz": -120.0}
    hi = {"Fx": 800.0, "Fy": 5000.0, "Fz": 7000.0, "Mz": 120.0}
    names = [n for n, _ in outputs]
    return write_model_dir(
        folder, [rng.normal(size=(6, 6)), rng.normal(size=(len(names), 6)) * 0.6],
        [rng.normal(size=6) * 0.2, rng.normal(size=len(names)) * 0.1], ["tanh", "linear"], SUSPENSION, outputs,
        in_range=(IN_MIN, IN_MAX), out_range=([lo[n] for n in names], [hi[n] for n in names]),
    )


def tyre_net(folder, gives=("alpha", "mu_u"), seed=12):
    """Fy_Fz, Mz_Fz, Fz -> 5 tanh -> ``gives`` (linear)."""
    rng = np.random.default_rng(seed)
    units = {"alpha": "rad", "mu_u": "-", "mu": "-"}
    lo = {"alpha": -0.1, "mu_u": -1.0, "mu": 0.2}
    hi = {"alpha": 0.1, "mu_u": 1.0, "mu": 1.0}
    return write_model_dir(
        folder, [rng.normal(size=(5, 3)), rng.normal(size=(len(gives), 5)) * 0.7],
        [rng.normal(size=5) * 0.2, rng.normal(size=len(gives)) * 0.1], ["tanh", "linear"],
        [("Fy_Fz", "-"), ("Mz_Fz", "m"), ("Fz", "N")], [(g, units[g]) for g in gives],
        in_range=([-1.2, -0.05, 1000.0], [1.2, 0.05, 7000.0]),
        out_range=([lo[g] for g in gives], [hi[g] for g in gives]),
    )


def composition(first_dir, second_dir, frame):
    """The numpy forwards of the two networks, one after the other."""
    first = load_estimator_network(first_dir)
    second = FrictionEstimator.load(second_dir)
    y1 = first.forward([frame[n].to_numpy() for n in SIX])
    f = dict(zip([n for n, _ in FORCES], y1.T, strict=True))
    x2 = [f["Fy"] / f["Fz"], f["Mz"] / f["Fz"], f["Fz"]]
    return y1, second.forward_pass.forward(x2), f


def load_estimator_network(folder):
    from ga_nas.estimator.forward import LeanMLP
    from ga_nas.models import load_network_with_metadata

    return LeanMLP.from_network(load_network_with_metadata(folder)[0])


@pytest.fixture
def parts(tmp_path):
    return suspension_net(tmp_path / "susp"), tyre_net(tmp_path / "tyre")


@pytest.fixture
def chain_dir(parts, tmp_path):
    from ga_nas.export.chain import save_chain

    save_chain(*parts, tmp_path / "chain")
    return tmp_path / "chain"


def test_the_chain_is_the_composition_of_the_two_forwards(parts, chain_dir):
    frame = car_frame()
    chain = load_estimator(chain_dir)
    assert isinstance(chain, ChainedEstimator)
    assert chain.required_columns == tuple(SIX) and chain.provides == ("Fx", "Fy", "Fz")
    y1, y2, _ = composition(*parts, frame)
    raw = chain.raw_estimates([frame[n].to_numpy() for n in SIX])
    np.testing.assert_allclose(raw["alpha"], y2[:, 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(raw["mu_u"], y2[:, 1], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(raw["Fz"], y1[:, 2], rtol=1e-12, atol=1e-12)


@pytest.mark.filterwarnings("ignore::ga_nas.models.ranges.InputRangeWarning")  # random weights, random forces
def test_estimated_forces_stand_in_for_measured_ones(parts, chain_dir):
    """The chain on the six signals equals the tyre network on the suspension network's forces
    given as measured columns: inputs, derived inputs, mu = |F| / (|mu_u| Fz), reliability."""
    frame = car_frame()
    _, _, f = composition(*parts, frame)
    measured = frame.assign(**f)
    want = FrictionEstimator.load(parts[1]).predict(measured, filter=FILTER)
    got = load_estimator(chain_dir).predict(frame, filter=FILTER)
    pd.testing.assert_frame_equal(got, want)
    assert 0 < got["reliable"].sum() < len(frame)


def test_batch_and_stream_agree(chain_dir):
    frame = car_frame()
    chain = load_estimator(chain_dir)
    batch = chain.predict(frame, filter=FILTER)
    for manoeuvre in frame["manoeuvre"].unique():
        rows = frame[frame["manoeuvre"] == manoeuvre]
        stream = chain.stream(filter=FILTER)
        got = pd.DataFrame([stream.update(r) for r in rows[SIX].to_dict("records")])
        want = batch.loc[rows.index].reset_index(drop=True)
        for column in got.columns:
            np.testing.assert_array_equal(got[column].to_numpy(), want[column].to_numpy(), err_msg=column)


def test_onnx_is_one_graph_equal_to_the_composition(parts, chain_dir):
    pytest.importorskip("onnxruntime")
    from ga_nas.export.chain import run_chain_onnx

    frame = car_frame()
    doc = json.loads((chain_dir / "chain.json").read_text())
    assert doc["files"] == ["model.onnx"] and doc["inputs"] == SIX and doc["gives"] == ["alpha", "mu_u"]
    out, first = run_chain_onnx((chain_dir / "model.onnx").read_bytes(), frame[SIX].to_numpy())
    y1, y2, _ = composition(*parts, frame)
    np.testing.assert_allclose(first, y1, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out, y2, rtol=1e-12, atol=1e-12)


def test_a_first_network_lacking_what_the_second_needs_is_refused(tmp_path):
    from ga_nas.export.chain import save_chain

    first = suspension_net(tmp_path / "no_fz", outputs=(("Fy", "N"), ("Mz", "N m")))
    second = tyre_net(tmp_path / "tyre")
    with pytest.raises(ConfigError, match=r"the second needs 'Fz', which the first network neither gives \(it gives Fy, Mz\)"):
        save_chain(first, second, tmp_path / "chain")
    assert not (tmp_path / "chain").exists()


def test_cli_export_chain_then_estimate_and_evaluate(cli, parts, tmp_path):
    out = tmp_path / "chained"
    code, stdout, err = cli("export", "--chain", *parts, "--out", out)
    assert code == 0, err
    assert f"wrote {out}" in stdout and sorted(p.name for p in out.iterdir()) == ["chain.json", "first", "model.onnx", "second"]
    code, _, err = cli("export", "--chain", *parts, "--out", out)
    assert code == 2 and "ga-nas: error:" in err  # no overwrite without --force
    data = tmp_path / "car.parquet"
    car_frame().to_parquet(data, index=False)
    code, _, err = cli("estimate", out, data, "--out", tmp_path / "est.csv", "--filter", "9,0.2")
    assert code == 0, err
    want = load_estimator(out).predict(car_frame(), filter=FILTER)
    np.testing.assert_allclose(pd.read_csv(tmp_path / "est.csv")["mu_filtered"], want["mu_filtered"], rtol=1e-15)
    code, stdout, err = cli("evaluate", out, data, "--json", "--filter", "9,0.2")
    assert code == 0, err
    assert json.loads(stdout)["estimator"]["kind"] == "ChainedEstimator"


def test_cli_refuses_a_chain_that_cannot_be_made_and_writes_nothing(cli, tmp_path):
    first = suspension_net(tmp_path / "no_fz", outputs=(("Fy", "N"), ("Mz", "N m")))
    second = tyre_net(tmp_path / "tyre")
    code, stdout, err = cli("export", "--chain", first, second, "--out", tmp_path / "chain")
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("ga-nas: error:") and "'Fz'" in lines[0]
    assert not (tmp_path / "chain").exists()


def test_a_chain_folder_is_not_taken_for_one_network(cli, chain_dir, tmp_path):
    data = tmp_path / "car.parquet"
    car_frame().to_parquet(data, index=False)
    code, _, err = cli("predict", chain_dir, data, "--out", tmp_path / "p.csv")
    assert code == 2 and "a chain of two networks" in err and not (tmp_path / "p.csv").exists()
    code, _, err = cli("export", chain_dir, "--out", tmp_path / "c", "--format", "c")
    assert code == 2 and "the C export of a chain is not available" in err and not (tmp_path / "c").exists()
