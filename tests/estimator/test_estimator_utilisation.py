"""A network estimator derives mu with the mu_u definition it was trained on (from model.json)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ga_nas.encoding import Architecture
from ga_nas.errors import ModelFileError
from ga_nas.estimator import FrictionEstimator
from ga_nas.models import Network, ParameterLayout, Scaler, save_network

ARCH = Architecture(("Fy", "Mz", "Fz"), ("alpha", "mu_u"), (3,), ("tanh",), "linear")


def _network() -> Network:
    rng = np.random.default_rng(2)
    x = rng.normal(size=(30, 3)) * [2000.0, 30.0, 500.0] + [0.0, 0.0, 4000.0]
    y = np.column_stack([rng.uniform(-0.2, 0.2, 30), rng.uniform(0.5, 0.7, 30)])
    theta = 0.01 * rng.normal(size=ParameterLayout.of(ARCH).n_params)  # |mu_u| about 0.6: mu 0.8 to 1.3
    return Network.from_parameters(ARCH, Scaler.fit("minmax", x), Scaler.fit("minmax", y), theta)


FRAME = pd.DataFrame({"Fx": [800.0, -600.0, 300.0], "Fy": [-2000.0, 1500.0, -2500.0], "Mz": [20.0, -15.0, 5.0],
                      "Fz": [4000.0, 4200.0, 3800.0]})


@pytest.mark.parametrize("utilisation", ["lateral", "resultant"])
def test_mu_follows_the_recorded_definition(tmp_path, utilisation):
    save_network(_network(), tmp_path, extra={"utilisation": utilisation})
    est = FrictionEstimator.load(tmp_path)
    assert est.utilisation == utilisation and est.describe()["utilisation"] == utilisation
    out = est.predict(FRAME)
    raw = est.raw_estimates([FRAME[c].to_numpy() for c in ("Fy", "Mz", "Fz")])
    force = np.abs(FRAME["Fy"]) if utilisation == "lateral" else np.hypot(FRAME["Fx"], FRAME["Fy"])
    expected = force / (np.abs(raw["mu_u"]) * FRAME["Fz"])
    ok = out["reliable"].to_numpy()
    assert ok.all()
    np.testing.assert_allclose(out["mu_hat"].to_numpy()[ok], expected.to_numpy()[ok], rtol=1e-13)
    stream = est.stream()
    for i, row in FRAME.iterrows():
        assert stream.update(row.to_dict()).mu_hat == out["mu_hat"].iloc[i]


def test_definition_defaults_and_bad_values(tmp_path):
    save_network(_network(), tmp_path)  # a model.json without the key: written before it existed
    assert FrictionEstimator.load(tmp_path).utilisation == "resultant"
    assert FrictionEstimator(_network()).utilisation == "lateral"
    with pytest.raises(ModelFileError, match="utilisation 'planar' is not one of lateral, resultant"):
        FrictionEstimator(_network(), utilisation="planar")
