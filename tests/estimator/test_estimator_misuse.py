"""Misuse of the estimator: a non-friction model says so and points to ga-nas predict; a frame
that is not a DataFrame is a TypeError naming the argument."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ga_nas.encoding import Architecture
from ga_nas.errors import ModelFileError
from ga_nas.estimator import FrictionEstimator
from ga_nas.models import Network, save_network
from ga_nas.models.scaling import Scaler


def _save(folder, inputs, outputs):
    arch = Architecture(inputs, outputs, (2,), ("tanh",), "linear")
    rng = np.random.default_rng(0)
    x, y = rng.uniform(1, 2, (20, len(inputs))), rng.uniform(0, 1, (20, len(outputs)))
    return save_network(Network.from_parameters(arch, Scaler.fit("minmax", x), Scaler.fit("minmax", y),
                                                rng.normal(size=arch.n_params)), folder)


def test_estimate_with_a_network_of_other_signals_says_it_is_not_a_friction_model(tmp_path, cli):
    folder = _save(tmp_path / "bmi", ("bmi", "age"), ("risk",))
    with pytest.raises(ModelFileError) as info:
        FrictionEstimator.load(folder)
    message = str(info.value)
    assert message.startswith(f"{folder / 'model.json'}: not a friction model: it gives risk from bmi, age; ")
    assert "`ga-nas predict`" in message
    data = tmp_path / "d.csv"
    pd.DataFrame({"bmi": [20.0], "age": [40.0], "Fy": [0.0], "Fz": [1.0]}).to_csv(data, index=False)
    code, _, err = cli("estimate", folder, data, "--out", tmp_path / "e.csv")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "not a friction model" in lines[0] and "ga-nas predict" in lines[0]
    assert not (tmp_path / "e.csv").exists()
    # friction outputs from signals that are not tyre signals: the same pointer
    other = _save(tmp_path / "other", ("x1",), ("alpha", "mu"))
    with pytest.raises(ModelFileError, match=r"not a network the friction estimator can use: .*'x1' is not a known "
                                             r"signal.*`ga-nas predict`"):
        FrictionEstimator.load(other)


def test_predict_of_something_else_than_a_frame_is_a_type_error(tmp_path):
    estimator = FrictionEstimator.load(_save(tmp_path / "m", ("Fy", "Mz", "Fz"), ("alpha", "mu_u")))
    with pytest.raises(TypeError, match=r"FrictionEstimator.predict: frame must be a pandas DataFrame with the "
                                        r"columns Fy, Mz, Fz .*got list"):
        estimator.predict([[1.0, 2.0, 4000.0]])
    from ga_nas.prediction import predict_frame

    with pytest.raises(TypeError, match="predict_frame: frame must be a pandas DataFrame"):
        predict_frame(estimator.network, np.zeros((2, 3)))
