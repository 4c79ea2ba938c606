"""Estimation from what the estimator's inputs are (issue 19, point 1): a network on the six
suspension signals that gives mu needs no force; one that gives only mu_u needs Fy and Fz and
says so."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from estimator_helpers import write_model_dir

from ga_nas.errors import DataError
from ga_nas.estimator import FilterSettings, FrictionEstimator, ReliabilitySettings

SUSPENSION = (("steer_wheel", "rad"), ("wishbone", "rad"), ("wishbone_other", "rad"),
              ("kingpin_Fx", "N"), ("kingpin_Fy", "N"), ("link_force", "N"))
IN_MIN = [-3.0, -0.2, -0.2, -3000.0, -8000.0, -2000.0]
IN_MAX = [3.0, 0.2, 0.2, 3000.0, 8000.0, 2000.0]
FILTER = FilterSettings(length=7, threshold=0.2)


def car_model(folder, outputs=("alpha", "mu_u", "mu"), seed=3):
    """A hand-written network: six suspension signals -> 5 tanh -> ``outputs`` (linear)."""
    rng = np.random.default_rng(seed)
    units = {"alpha": "rad", "mu_u": "-", "mu": "-"}
    lo = {"alpha": -0.1, "mu_u": -1.0, "mu": 0.2}
    hi = {"alpha": 0.1, "mu_u": 1.0, "mu": 1.0}
    return write_model_dir(
        folder, [rng.normal(size=(5, 6)), rng.normal(size=(len(outputs), 5)) * 0.7],
        [rng.normal(size=5) * 0.3, rng.normal(size=len(outputs)) * 0.2], ["tanh", "linear"],
        SUSPENSION, [(o, units[o]) for o in outputs],
        in_range=(IN_MIN, IN_MAX), out_range=([lo[o] for o in outputs], [hi[o] for o in outputs]),
    )


def car_frame(n=400, seed=5) -> pd.DataFrame:
    """The six suspension signals and the labels, two manoeuvres; no Fx, Fy, Fz or Mz."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    cols = {name: lo + (hi - lo) * (0.5 + 0.45 * np.sin(2 * np.pi * (0.3 + 0.2 * k) * t + k))
            + rng.normal(scale=0.01 * (hi - lo), size=n)
            for k, ((name, _), lo, hi) in enumerate(zip(SUSPENSION, IN_MIN, IN_MAX, strict=True))}
    frame = pd.DataFrame(cols)
    frame["t"] = t
    frame["manoeuvre"] = np.where(np.arange(n) < n // 2, "slalom", "lane_change")
    frame["split"] = "test"
    frame["alpha"] = 0.02 * np.sin(t)
    frame["mu"] = np.where(t % 1.0 < 0.5, 0.4, 0.8)
    frame["mu_u"] = 0.5 * np.sin(3 * t)
    return frame


@pytest.fixture
def direct(tmp_path):
    return FrictionEstimator.load(car_model(tmp_path / "direct"))


@pytest.fixture
def utilised(tmp_path):
    return FrictionEstimator.load(car_model(tmp_path / "mu_u", outputs=("alpha", "mu_u")))


def test_a_network_giving_mu_needs_only_its_inputs(direct):
    assert direct.required_columns == tuple(name for name, _ in SUSPENSION)
    assert direct.force_signals == ()


def test_batch_and_stream_agree_without_forces_and_reliability_reads_only_estimates(direct):
    frame = car_frame()
    for column in ("Fx", "Fy", "Fz", "Mz"):
        assert column not in frame.columns
    batch = direct.predict(frame, filter=FILTER)
    assert np.all(np.isfinite(batch[["alpha_hat", "mu_u_hat", "mu_hat", "mu_filtered"]].to_numpy()))
    # the reliability test: |mu_u_hat|, the range of mu_hat, finiteness -- nothing else
    y = direct.forward_pass.forward([frame[name].to_numpy() for name, _ in SUSPENSION])
    raw = dict(zip(direct.gives, y.T, strict=True))
    limits = ReliabilitySettings()
    expect = (np.abs(raw["mu_u"]) >= limits.min_abs_mu_u) & (raw["mu"] >= limits.min_mu) & (raw["mu"] <= limits.max_mu)
    np.testing.assert_array_equal(batch["reliable"], expect)
    assert 0 < expect.sum() < len(frame)
    np.testing.assert_array_equal(batch["mu_u_hat"], raw["mu_u"])
    for manoeuvre in ("slalom", "lane_change"):
        rows = frame[frame["manoeuvre"] == manoeuvre]
        stream = direct.stream(filter=FILTER)
        got = pd.DataFrame([stream.update(r) for r in rows[[n for n, _ in SUSPENSION]].to_dict("records")])
        want = batch.loc[rows.index].reset_index(drop=True)
        for column in ("alpha_hat", "mu_u_hat", "mu_hat", "reliable", "mu_filtered", "accepted"):
            np.testing.assert_array_equal(got[column].to_numpy(), want[column].to_numpy(), err_msg=column)


def test_measured_forces_do_not_change_a_network_giving_mu(direct):
    frame = car_frame()
    with_forces = frame.assign(Fy=np.full(len(frame), 1.0), Fz=np.full(len(frame), 10.0))  # a lifted wheel
    pd.testing.assert_frame_equal(direct.predict(with_forces, filter=FILTER), direct.predict(frame, filter=FILTER))


def test_a_network_giving_only_mu_u_names_the_forces_it_needs(utilised):
    frame = car_frame()
    assert utilised.required_columns == (*(n for n, _ in SUSPENSION), "Fy", "Fz")
    with pytest.raises(DataError, match=r"missing columns 'Fy', 'Fz'.*derives mu = \|F\| / \(\|mu_u\| Fz\)"):
        utilised.predict(frame)
    sample = frame[[n for n, _ in SUSPENSION]].iloc[0].to_dict()
    with pytest.raises(DataError, match=r"sample: missing signals 'Fy', 'Fz'.*derives mu"):
        utilised.stream().update(sample)
    # given the forces (measured or estimated), it estimates
    est = utilised.predict(frame.assign(Fy=-1500.0, Fz=4000.0))
    assert np.all(np.isfinite(est["mu_hat"]))


def _files(tmp_path, outputs):
    model = car_model(tmp_path / "model", outputs=outputs)
    data = tmp_path / "car.parquet"
    car_frame().to_parquet(data, index=False)
    return model, data


def test_cli_estimate_and_evaluate_on_the_six_suspension_signals(cli, tmp_path):
    model, data = _files(tmp_path, ("alpha", "mu_u", "mu"))
    out = tmp_path / "est.csv"
    code, _, err = cli("estimate", model, data, "--out", out, "--filter", "7,0.2")
    assert code == 0, err
    written = pd.read_csv(out)
    want = FrictionEstimator.load(model).predict(car_frame(), filter=FILTER)
    np.testing.assert_allclose(written["mu_filtered"], want["mu_filtered"], rtol=1e-15)
    np.testing.assert_array_equal(written["reliable"], want["reliable"])
    code, stdout, err = cli("evaluate", model, data, "--filter", "7,0.2", "--json")
    assert code == 0, err
    report = json.loads(stdout)
    assert report["kind"] == "friction" and report["rows"] == len(car_frame())
    assert np.isfinite(report["overall"]["mu_mean"]) and np.isfinite(report["overall"]["mu_filtered_mean"])


@pytest.mark.parametrize("command", ["estimate", "evaluate"])
def test_cli_refuses_a_mu_u_network_without_forces_and_writes_nothing(cli, tmp_path, command):
    model, data = _files(tmp_path, ("alpha", "mu_u"))
    out = tmp_path / ("est.csv" if command == "estimate" else "evaluation")
    code, stdout, err = cli(command, model, data, "--out", out)
    assert code == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("ga-nas: error:"), err
    assert "missing columns 'Fy', 'Fz'" in lines[0] and "derives mu" in lines[0]
    assert not out.exists() and stdout == ""
