"""The network estimator: the lean forward pass, loading (and refusing) model folders, batch ==
stream, a trained network's derived mu."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest
from estimator_helpers import edit_model_json, sweeps, train_network, write_model_dir

from ga_nas.errors import DataError, ModelFileError
from ga_nas.estimator import FilterSettings, FrictionEstimator, LeanMLP, ModelVersionWarning

# ----------------------------------------------------------------------------- forward pass


def _network(kind: str, acts: tuple[str, ...], seed: int = 0, constant_input: bool = False):
    from ga_nas.encoding import Architecture
    from ga_nas.models import Network, Scaler

    rng = np.random.default_rng(seed)
    arch = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu_u"), (7, 5), acts[:2], acts[2])
    x = rng.normal(size=(50, 3)) * [2000, 30, 1000] + [0, 0, 4000]
    if constant_input:
        x[:, 2] = 4000.0
    y = rng.normal(size=(50, 2))
    theta = rng.normal(size=arch.n_params)
    return Network.from_parameters(arch, Scaler.fit(kind, x), Scaler.fit(kind, y), theta), x


@pytest.mark.parametrize("kind", ["minmax", "standard"])
@pytest.mark.parametrize("acts", [("tanh", "logistic", "linear"), ("logistic", "tanh", "tanh"), ("linear", "tanh", "linear")])
def test_lean_forward_matches_the_network_and_is_row_independent(kind, acts):
    net, x = _network(kind, acts, constant_input=acts[0] == "linear")
    lean = LeanMLP.from_network(net, chunk_rows=16)  # several chunks and a short last one
    got = lean.forward(x)
    np.testing.assert_allclose(got, net.predict(x), rtol=1e-12, atol=1e-12)
    for i in range(len(x)):  # one sample alone: the same bits as in the batch
        assert lean.forward_one(x[i].tolist()) == got[i].tolist()
    columns = [x[:, k].copy() for k in range(3)]
    np.testing.assert_array_equal(lean.forward(columns), got)
    assert lean.forward(np.zeros((0, 3))).shape == (0, 2)
    with pytest.raises(ValueError, match="expected shape"):
        lean.forward(np.zeros((4, 2)))


# ----------------------------------------------------------------------------- hand-written model


def hand_model(folder, **changes):
    """A 3-1-2 network with known weights: h = tanh(s_Fy), alpha = -0.5 h, mu_u = 0.5 + 0.3 h
    (scaled outputs in [-1, 1] mapped to alpha in [-0.2, 0.2] and mu_u in [-1, 1])."""
    kw = dict(
        weights=[np.array([[1.0, 0.0, 0.0]]), np.array([[-0.5], [0.3]])],
        biases=[np.zeros(1), np.array([0.0, 0.5])],
        activations=["tanh", "linear"],
        inputs=[("Fy", "N"), ("Mz", "N m"), ("Fz", "N")],
        outputs=[("alpha", "rad"), ("mu_u", "-")],
        in_range=([-4000.0, -50.0, 2000.0], [4000.0, 50.0, 6000.0]),
        out_range=([-0.2, -1.0], [0.2, 1.0]),
    )
    kw.update(changes)
    return write_model_dir(folder, **kw)


def test_hand_written_model_gives_the_hand_computed_numbers(tmp_path):
    est = FrictionEstimator.load(hand_model(tmp_path / "m"))
    frame = pd.DataFrame({"Fy": [-2000.0, 1000.0], "Mz": [10.0, -5.0], "Fz": [4000.0, 5000.0]})
    out = est.predict(frame)
    h = np.tanh(np.array([-2000.0, 1000.0]) / 4000.0)
    alpha = -0.5 * h * 0.2
    mu_u = 0.5 + 0.3 * h
    np.testing.assert_allclose(out["alpha_hat"], alpha, rtol=1e-14)
    np.testing.assert_allclose(out["mu_u_hat"], mu_u, rtol=1e-14)
    np.testing.assert_allclose(out["mu_hat"], [2000.0 / 4000.0 / abs(mu_u[0]), 1000.0 / 5000.0 / abs(mu_u[1])], rtol=1e-14)
    assert list(out.columns) == ["alpha_hat", "mu_u_hat", "mu_hat", "reliable"]
    assert out["reliable"].all()
    assert est.required_columns == ("Fy", "Mz", "Fz")
    assert est.describe()["architecture"] == "3-1(tanh)-2(linear)"


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["inputs"][0].update(unit="kN"), r"inputs\[0\] 'Fy' has unit 'kN'.*'N'"),
        (lambda d: d["outputs"][1].update(unit="rad"), r"outputs\[1\] 'mu_u' has unit 'rad'"),
        (lambda d: d["outputs"][1].update(name="Fx", unit="N"), r"outputs\[1\] 'Fx' is not a quantity"),
        (lambda d: d["outputs"][0].update(name="mu", unit="-"), r"lack 'alpha'"),
        (lambda d: d["outputs"][1].update(name="trail", unit="m"), r"outputs\[1\] 'trail'"),
        (lambda d: d["inputs"][2].update(name="mu", unit="-"), r"inputs\[2\] 'mu' cannot be an input"),
        (lambda d: d["inputs"][1].update(name="Mz_measured"), r"inputs\[1\] 'Mz_measured' is not a known signal"),
        (lambda d: d.update(schema_version=2), r"schema_version 2 is not supported"),
        (lambda d: d["layers"][0].update(weight="nope"), r"tensor 'nope' is not in model.safetensors"),
    ],
)
def test_model_folders_with_bad_signals_are_refused(tmp_path, edit, message):
    folder = hand_model(tmp_path / "m")
    edit_model_json(folder, edit)
    with pytest.raises(ModelFileError, match=message) as info:
        FrictionEstimator.load(folder)
    assert "model.json" in str(info.value)


def test_missing_model_files_are_refused(tmp_path):
    with pytest.raises(ModelFileError, match="no such model folder"):
        FrictionEstimator.load(tmp_path / "absent")
    folder = hand_model(tmp_path / "m")
    (folder / "model.safetensors").unlink()
    with pytest.raises(ModelFileError, match="model.safetensors: missing"):
        FrictionEstimator.load(folder)


def test_data_lacking_an_input_is_refused_naming_the_column_and_model(tmp_path):
    est = FrictionEstimator.load(hand_model(tmp_path / "m"))
    with pytest.raises(DataError, match=r"run.csv: missing column 'Mz' that the estimator .*model.json needs"):
        est.predict(pd.DataFrame({"Fy": [1.0], "Fz": [4000.0]}), data_name="run.csv")
    with pytest.raises(DataError, match="missing signal 'Mz'"):
        est.stream().update({"Fy": 1.0, "Fz": 4000.0})
    with pytest.raises(DataError, match="'Fz' must be finite"):
        est.stream().update({"Fy": 1.0, "Mz": 0.0, "Fz": math.nan})


def test_versions(tmp_path):
    folder = hand_model(tmp_path / "m", versions={"ga_nas": "99.0.0"})
    import ga_nas

    if "+unknown" in ga_nas.__version__:
        pytest.skip("ga-nas is not installed; its version is unknown")
    with pytest.warns(ModelVersionWarning, match="later release series"):
        FrictionEstimator.load(folder)
    edit_model_json(folder, lambda d: d.update(versions={"ga_nas": ga_nas.__version__}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        FrictionEstimator.load(folder)


# ----------------------------------------------------------------------------- trained network


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A small LM-trained network (alpha, mu_u), saved and loaded back."""
    from ga_nas.models import save_network

    data = sweeps(n=81, load_variation=0.25, noise=(50.0, 1.5, 20.0), seed=2)
    net = train_network(data, ("alpha", "mu_u"), hidden=8, epochs=150, seed=3)
    folder = save_network(net, tmp_path_factory.mktemp("model") / "m", extra={"utilisation": "lateral"})
    return net, FrictionEstimator.load(folder), data


def test_loaded_network_predicts_as_the_trained_one(trained):
    net, est, data = trained
    y = net.predict(data[["Fy", "Mz", "Fz"]].to_numpy())
    out = est.predict(data)
    np.testing.assert_allclose(out["alpha_hat"], y[:, 0], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out["mu_u_hat"], y[:, 1], rtol=1e-12, atol=1e-14)


def test_stream_reproduces_the_batch_exactly(trained):
    _, est, data = trained
    data = data.sample(frac=1.0, random_state=5).reset_index(drop=True)  # series interleave
    cfg = FilterSettings(length=12, threshold=0.3)
    batch = est.predict(data, filter=cfg)  # series: the manoeuvre column
    streams = {}
    records = data.to_dict("records")
    for i, sample in enumerate(records):
        stream = streams.setdefault(sample["manoeuvre"], est.stream(filter=cfg))
        got = stream.update(sample)
        row = batch.iloc[i]
        assert got.alpha_hat == row["alpha_hat"] and got.mu_u_hat == row["mu_u_hat"]
        assert got.mu_hat == row["mu_hat"] and got.reliable == row["reliable"]
        assert got.mu_filtered == row["mu_filtered"] and got.accepted == row["accepted"]
    assert batch["accepted"].sum() > 100
    # one series for everything differs, so the restart per series did something
    single = est.predict(data, filter=cfg, series=())
    assert not np.array_equal(single["mu_filtered"], batch["mu_filtered"])


def test_derived_mu_agrees_with_the_labels_within_the_network_accuracy(trained):
    _, est, data = trained
    clean = sweeps(n=81, load_variation=0.25, seed=2)  # the same operating points, no noise
    out = est.predict(clean)
    train = (clean["split"] == "train").to_numpy()
    mu_u_err = np.abs(out["mu_u_hat"] - clean["mu_u"]).to_numpy()[train]
    mu_err = np.abs(out["mu_hat"] - clean["mu"]).to_numpy()[train]
    high = (np.abs(clean["mu_u"]) >= 0.7).to_numpy()[train]
    rel = out["reliable"].to_numpy()[train]
    # on noise-free data |F| / Fz is the true one, so mu_hat / mu = |mu_u| / |mu_u_hat| exactly:
    # the derived mu is as accurate as the network's mu_u, relatively
    ratio = np.abs(clean["mu_u"].to_numpy()) / np.abs(out["mu_u_hat"].to_numpy())
    np.testing.assert_allclose(out["mu_hat"].to_numpy()[train][rel], (clean["mu"].to_numpy() * ratio)[train][rel],
                               rtol=1e-12)
    rel_err_mu_u = mu_u_err / np.abs(clean["mu_u"].to_numpy()[train])
    assert np.mean(mu_err[high]) < 1.1 * np.mean(clean["mu"].to_numpy()[train][high] * rel_err_mu_u[high]) + 1e-3
    assert np.mean(mu_err[high]) < 0.05


def test_networks_giving_mu_or_all_three_in_any_order(tmp_path):
    frame = pd.DataFrame({"Fy": [-2000.0, 1500.0], "Mz": [10.0, -5.0], "Fz": [4000.0, 5000.0]})
    # outputs (mu, alpha): mu = 0.8 + 0.1 h; mu_u is derived with the sign of Fy
    two = FrictionEstimator.load(hand_model(
        tmp_path / "two", weights=[np.array([[1.0, 0.0, 0.0]]), np.array([[0.1], [-0.5]])],
        biases=[np.zeros(1), np.array([0.8, 0.0])], outputs=[("mu", "-"), ("alpha", "rad")],
        out_range=([-1.0, -0.2], [1.0, 0.2])))
    out = two.predict(frame)
    h = np.tanh(frame["Fy"].to_numpy() / 4000.0)
    np.testing.assert_allclose(out["mu_hat"], 0.8 + 0.1 * h, rtol=1e-14)
    np.testing.assert_allclose(out["alpha_hat"], -0.1 * h, rtol=1e-14)
    np.testing.assert_allclose(out["mu_u_hat"], [-0.5 / (0.8 + 0.1 * h[0]), 0.3 / (0.8 + 0.1 * h[1])], rtol=1e-14)
    # all three: both friction outputs are the network's own
    three = FrictionEstimator.load(hand_model(
        tmp_path / "three", weights=[np.array([[1.0, 0.0, 0.0]]), np.array([[-0.5], [0.3], [0.1]])],
        biases=[np.zeros(1), np.array([0.0, 0.5, 0.8])],
        outputs=[("alpha", "rad"), ("mu_u", "-"), ("mu", "-")], out_range=([-0.2, -1.0, -1.0], [0.2, 1.0, 1.0])))
    out = three.predict(frame)
    np.testing.assert_allclose(out["mu_u_hat"], 0.5 + 0.3 * h, rtol=1e-14)
    np.testing.assert_allclose(out["mu_hat"], 0.8 + 0.1 * h, rtol=1e-14)
    assert three.gives == ("alpha", "mu_u", "mu")
