"""A network on load-normalised inputs (Fy/Fz, Mz/Fz): the estimator computes them from the
measured signals, in batch and on-line alike, and it generalises from 2 and 6 kN to 4 kN."""

from __future__ import annotations

import numpy as np
from estimator_helpers import sweeps, train_network

from ga_nas.estimator import FilterSettings, FrictionEstimator


def test_derived_inputs_batch_equals_stream_and_interpolate_in_load():
    frame = sweeps(n=61, noise=(20.0, 0.5, 20.0), load_variation=0.1, seed=3)
    frame = frame.assign(Fy_Fz=frame["Fy"] / frame["Fz"], Mz_Fz=frame["Mz"] / frame["Fz"])
    net = train_network(frame, ["alpha", "mu_u"], inputs=("Fy_Fz", "Mz_Fz"), hidden=6, epochs=200, restarts=3)
    est = FrictionEstimator(net)
    assert est.required_columns == ("Fy", "Fz", "Mz")
    signals = frame.drop(columns=["Fy_Fz", "Mz_Fz"])  # the estimator derives them itself
    settings = FilterSettings(length=10, threshold=0.3)
    batch = est.predict(signals, filter=settings, series=None)
    stream = est.stream(filter=settings)
    online = [stream.update(row) for row in signals[["Fx", "Fy", "Mz", "Fz"]].to_dict("records")]
    assert np.array_equal(batch["alpha_hat"].to_numpy(), [o.alpha_hat for o in online])
    assert np.array_equal(batch["mu_filtered"].to_numpy(), [o.mu_filtered for o in online])
    test = signals["split"] == "test"
    err_test = np.sqrt(np.mean((batch["alpha_hat"][test] - signals["alpha"][test]) ** 2))
    err_train = np.sqrt(np.mean((batch["alpha_hat"][~test] - signals["alpha"][~test]) ** 2))
    assert err_test < 1.5 * err_train, (err_test, err_train)  # 4 kN is as good as 2 and 6 kN
